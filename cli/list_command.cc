// `hemiface list`: the registered trackers and measures.

#include <iomanip>
#include <iostream>

#include "backends/builtin_trackers.h"
#include "cli/commands.h"
#include "cli/option_parsing.h"
#include "measures/builtin_measures.h"

namespace hemiface::cli {

int RunList(const std::vector<std::string>& args) {
  po::options_description options("Options");
  options.add_options()("help,h", "show this help");
  po::variables_map vm;
  ParseStrict("list", args, options, po::positional_options_description(), &vm);
  if (vm.count("help")) {
    std::cout << "usage: hemiface list\n\nPrints the available trackers and measures.\n" << options << "\n";
    return 0;
  }
  TrackerRegistry trackers("tracker");
  RegisterBuiltinTrackers(&trackers);
  MeasureRegistry measures("measure");
  RegisterBuiltinMeasures(&measures);
  std::cout << "trackers:\n";
  for (const auto& e : trackers.entries()) std::cout << "  " << std::left << std::setw(12) << e.name << e.description << "\n";
  std::cout << "measures:\n";
  for (const auto& e : measures.entries()) std::cout << "  " << std::left << std::setw(12) << e.name << e.description << "\n";
  return 0;
}

}  // namespace hemiface::cli
