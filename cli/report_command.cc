// `hemiface report DIR`: plots, thumbnails and report.html of a measure folder, rebuilt from
// its frames.csv and summary.json; of a compare folder (agreement.json), every tracker's and
// the comparison's.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/json_file.h"
#include "cli/option_parsing.h"
#include "cli/report.h"
#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;

int RunReport(const std::vector<std::string>& args) {
  std::string folder;
  po::options_description options("Options");
  options.add_options()("help,h", "show this help")("folder", po::value(&folder), "a folder written by 'hemiface measure'");
  po::positional_options_description positional;
  positional.add("folder", 1);
  po::variables_map vm;
  ParseStrict("report", args, options, positional, &vm);
  if (vm.count("help")) {
    std::cout << "usage: hemiface report DIR\n\n"
                 "Rebuilds DIR/plots (gnuplot: PNG and SVG), DIR/thumbnails (the frames at the highest asymmetry\n"
                 "peaks, from the input decoded again) and DIR/report.html from DIR/frames.csv and summary.json.\n"
                 "For a folder written by 'compare', rebuilds every tracker's report and the comparison's.\n"
              << options << "\n";
    return 0;
  }
  if (folder.empty()) throw Error(ErrorKind::kUsage, "missing DIR (see 'hemiface report --help')");
  const std::string agreement_path = (fs::path(folder) / "agreement.json").string();
  if (!fs::exists(agreement_path)) {
    const ReportResult report = WriteReport(folder);
    PrintReport(report, std::to_string(report.plots.size()) + " plots, " + std::to_string(report.thumbnails.size()) + " thumbnails");
    return 0;
  }
  // A compare folder: every tracker's report, then the comparison's.
  const nlohmann::json agreement = ReadJsonFile(agreement_path);
  if (!agreement.contains("tracker_order") || !agreement["tracker_order"].is_array())
    throw Error(ErrorKind::kData, "'" + agreement_path + "' has no tracker_order (written by an older hemiface?)");
  std::vector<std::string> names;
  std::vector<FramesTable> tables;
  for (const auto& name : agreement["tracker_order"]) {
    names.push_back(name.get<std::string>());
    tables.push_back(ReadFramesCsv((fs::path(folder) / names.back() / "frames.csv").string()));
  }
  const ReportResult compared = WriteCompareReport(folder, agreement, names, tables);
  PrintReport(compared, std::to_string(compared.plots.size()) + " plots; each tracker's report in its folder");
  return 0;
}

}  // namespace hemiface::cli
