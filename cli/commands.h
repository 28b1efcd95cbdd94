#pragma once
// Subcommands of the `hemiface` executable. Each returns the process exit code; errors are
// thrown as hemiface::Error and printed by main as one line.

#include <string>
#include <vector>

#include "cli/measure_video.h"

namespace hemiface::cli {

int RunBatch(const std::vector<std::string>& args);

int RunAnnotate(const std::vector<std::string>& args);
int RunCompare(const std::vector<std::string>& args);
int RunEval(const std::vector<std::string>& args);
int RunMeasure(const std::vector<std::string>& args);
int RunList(const std::vector<std::string>& args);
int RunPhantom(const std::vector<std::string>& args);
int RunReport(const std::vector<std::string>& args);
int RunSelectFrames(const std::vector<std::string>& args);
int RunTrain(const std::vector<std::string>& args);

}  // namespace hemiface::cli
