// `hemiface report DIR`: plots, thumbnails and report.html of a measure folder, rebuilt from
// its frames.csv and summary.json.

#include <iostream>

#include "cli/commands.h"
#include "cli/option_parsing.h"
#include "cli/report.h"
#include "framework/errors.h"

namespace hemiface::cli {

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
              << options << "\n";
    return 0;
  }
  if (folder.empty()) throw Error(ErrorKind::kUsage, "missing DIR (see 'hemiface report --help')");
  const ReportResult report = WriteReport(folder);
  std::cout << "report:  " << report.html << " (" << report.plots.size() << " plots, " << report.thumbnails.size()
            << " thumbnails)\n";
  if (!report.note.empty()) std::cerr << "hemiface: report: " << report.note << "\n";
  return 0;
}

}  // namespace hemiface::cli
