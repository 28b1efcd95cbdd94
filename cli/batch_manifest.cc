#include "cli/batch_manifest.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

const std::vector<std::string> kRequired = {"subject", "session", "condition", "video"};

std::string Trim(const std::string& s) {
  const size_t first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// A subject, session or condition becomes part of a folder name.
bool UsableInFolderName(const std::string& s) {
  return !s.empty() && s.front() != '.' && s.find_first_of("/\\") == std::string::npos &&
         s.find('\0') == std::string::npos;
}

}  // namespace

bool SplitQuotedCsvLine(const std::string& line, std::vector<std::string>* fields) {
  fields->clear();
  std::string field;
  bool quoted = false, was_quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"' && Trim(field).empty()) {
      quoted = was_quoted = true;
      field.clear();
    } else if (c == ',') {
      fields->push_back(was_quoted ? field : Trim(field));
      field.clear();
      was_quoted = false;
    } else if (!(was_quoted && (c == ' ' || c == '\t' || c == '\r'))) {
      field += c;
    }
  }
  if (quoted) return false;
  fields->push_back(was_quoted ? field : Trim(field));
  return true;
}

Manifest ReadManifest(const std::string& path, const std::map<std::string, ManifestOption>& options) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kUsage, "cannot read manifest '" + path + "'");
  Manifest manifest;
  manifest.path = path;
  const fs::path folder = fs::absolute(path).parent_path();
  auto fail = [&](int line, const std::string& what) {
    return Error(ErrorKind::kUsage, "manifest '" + path + "' line " + std::to_string(line) + ": " + what);
  };
  auto resolve = [&](const std::string& file) { return fs::path(file).is_absolute() ? file : (folder / file).string(); };

  std::string text;
  int line = 0;
  std::vector<std::string> fields;
  std::vector<std::string> option_of_column;  // the option a column sets, "" for the required ones
  std::map<std::string, int> first_line_of_key, first_line_of_folder;
  while (std::getline(in, text)) {
    ++line;
    if (Trim(text).empty() || Trim(text).front() == '#') continue;
    if (!SplitQuotedCsvLine(text, &fields)) throw fail(line, "a quote is not closed");
    if (manifest.columns.empty()) {
      std::set<std::string> seen;
      for (const std::string& column : fields) {
        if (!seen.insert(column).second) throw fail(line, "column '" + column + "' appears twice");
        std::string option = column;
        std::replace(option.begin(), option.end(), '_', '-');
        if (std::find(kRequired.begin(), kRequired.end(), column) != kRequired.end()) {
          option_of_column.push_back("");
        } else if (options.count(option)) {
          option_of_column.push_back(option);
        } else {
          std::string known = "subject, session, condition, video";
          for (const auto& [name, unused] : options) known += ", " + name;
          throw fail(line, "unknown column '" + column + "'; known: " + known);
        }
      }
      for (const std::string& required : kRequired)
        if (!seen.count(required)) throw fail(line, "no column '" + required + "' (the header needs subject, session, condition, video)");
      manifest.columns = fields;
      continue;
    }
    if (fields.size() != manifest.columns.size())
      throw fail(line, std::to_string(fields.size()) + " fields where the header has " + std::to_string(manifest.columns.size()));
    ManifestRow row;
    row.line = line;
    for (size_t c = 0; c < fields.size(); ++c) row.cells[manifest.columns[c]] = fields[c];
    row.subject = row.cells["subject"];
    row.session = row.cells["session"];
    row.condition = row.cells["condition"];
    for (const char* name : {"subject", "session", "condition", "video"})
      if (row.cells[name].empty()) throw fail(line, std::string("empty ") + name);
    for (const auto& [name, value] : {std::pair{"subject", row.subject}, {"session", row.session}, {"condition", row.condition}})
      if (!UsableInFolderName(value))
        throw fail(line, std::string(name) + " '" + value + "' cannot name a folder (no '/', '\\' or leading '.')");
    row.video = resolve(row.cells["video"]);
    if (!fs::exists(row.video)) throw fail(line, "video '" + row.cells["video"] + "' does not exist");
    for (size_t c = 0; c < fields.size(); ++c) {
      const std::string& option = option_of_column[c];
      if (option.empty() || fields[c].empty()) continue;
      const ManifestOption& kind = options.at(option);
      if (kind.is_switch) {
        const std::string value = Lower(fields[c]);
        if (value == "1" || value == "true" || value == "yes" || value == "on") {
          row.option_args.push_back("--" + option);
        } else if (!(value == "0" || value == "false" || value == "no" || value == "off")) {
          throw fail(line, manifest.columns[c] + " '" + fields[c] + "' is neither yes (1, true, on) nor no (0, false, off)");
        }
        continue;
      }
      std::string value = fields[c];
      if (kind.is_path) {
        value = resolve(value);
        if (!fs::exists(value)) throw fail(line, manifest.columns[c] + " '" + fields[c] + "' does not exist");
      }
      row.option_args.push_back("--" + option);
      row.option_args.push_back(value);
    }
    const std::string key = row.subject + "\n" + row.session + "\n" + row.condition;
    if (auto it = first_line_of_key.find(key); it != first_line_of_key.end())
      throw fail(line, "subject '" + row.subject + "', session '" + row.session + "', condition '" + row.condition +
                           "' again (line " + std::to_string(it->second) + ")");
    if (auto it = first_line_of_folder.find(row.folder()); it != first_line_of_folder.end())
      throw fail(line, "its results folder '" + row.folder() + "' is line " + std::to_string(it->second) + "'s too");
    first_line_of_key[key] = line;
    first_line_of_folder[row.folder()] = line;
    manifest.rows.push_back(std::move(row));
  }
  if (manifest.columns.empty()) throw Error(ErrorKind::kUsage, "manifest '" + path + "' is empty (no header)");
  if (manifest.rows.empty()) throw Error(ErrorKind::kUsage, "manifest '" + path + "' has no rows");
  return manifest;
}

}  // namespace hemiface::cli
