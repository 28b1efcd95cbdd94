#include "cli/option_parsing.h"

#include <algorithm>
#include <sstream>

#include "framework/util/errors.h"

namespace hemiface::cli {
namespace {

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string Suggestion(const std::string& unknown, const po::options_description& options) {
  std::string name = unknown;
  name.erase(0, name.find_first_not_of('-'));
  name = name.substr(0, name.find('='));
  std::string best;
  size_t best_distance = 3;
  for (const auto& option : options.options()) {
    const size_t d = EditDistance(name, option->long_name());
    if (d < best_distance) {
      best_distance = d;
      best = option->long_name();
    }
  }
  return best.empty() ? "" : "; did you mean '--" + best + "'?";
}

}  // namespace

void ParseStrict(const std::string& command, const std::vector<std::string>& args, const po::options_description& options,
                 const po::positional_options_description& positional, po::variables_map* vm) {
  const int style = po::command_line_style::default_style & ~po::command_line_style::allow_guessing;
  const std::string help = " (see 'hemiface " + command + " --help')";
  try {
    po::store(po::command_line_parser(args).options(options).positional(positional).style(style).run(), *vm);
    po::notify(*vm);
  } catch (const po::unknown_option& e) {
    throw Error(ErrorKind::kUsage, "unknown option '" + e.get_option_name() + "'" + Suggestion(e.get_option_name(), options) + help);
  } catch (const po::too_many_positional_options_error&) {
    throw Error(ErrorKind::kUsage, "too many arguments" + help);
  } catch (const po::error& e) {
    throw Error(ErrorKind::kUsage, std::string(e.what()) + help);
  }
}

nlohmann::json OptionsToJson(const po::options_description& options, const po::variables_map& vm) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& option : options.options()) {
    const std::string& name = option->long_name();
    auto it = vm.find(name);
    if (it == vm.end() || it->second.empty()) {
      j[name] = nullptr;
      continue;
    }
    const boost::any& value = it->second.value();
    if (const auto* s = boost::any_cast<std::string>(&value)) j[name] = *s;
    else if (const auto* i = boost::any_cast<int>(&value)) j[name] = *i;
    else if (const auto* d = boost::any_cast<double>(&value)) j[name] = *d;
    else if (const auto* b = boost::any_cast<bool>(&value)) j[name] = *b;
    else if (const auto* v = boost::any_cast<std::vector<std::string>>(&value)) j[name] = *v;
    else j[name] = "(set)";
  }
  return j;
}

std::vector<std::string> SplitList(const std::vector<std::string>& values) {
  std::vector<std::string> names;
  for (const std::string& value : values) {
    std::stringstream stream(value);
    std::string item;
    while (std::getline(stream, item, ','))
      if (!item.empty()) names.push_back(item);
  }
  return names;
}

bool Given(const po::variables_map& vm, const std::string& name) {
  auto it = vm.find(name);
  return it != vm.end() && !it->second.defaulted() && !(it->second.value().type() == typeid(bool) && !it->second.as<bool>());
}

}  // namespace hemiface::cli
