#pragma once
// Boost.Program_options glue shared by the subcommands: strict parsing (no abbreviations,
// unknown options are errors with a "did you mean" hint), and a JSON dump of every option.

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hemiface::cli {

namespace po = boost::program_options;

// Parses args into *vm and notifies. Throws Error(kUsage) with one line naming the command.
void ParseStrict(const std::string& command, const std::vector<std::string>& args, const po::options_description& options,
                 const po::positional_options_description& positional, po::variables_map* vm);

// Every option of `options` with its value (defaults included), for summary.json.
nlohmann::json OptionsToJson(const po::options_description& options, const po::variables_map& vm);

// Whether the user gave option `name`: present, not defaulted, and for a switch, on.
bool Given(const po::variables_map& vm, const std::string& name);

// Splits "a,b,c" (and repeated options) into names.
std::vector<std::string> SplitList(const std::vector<std::string>& values);

}  // namespace hemiface::cli
