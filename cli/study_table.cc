#include "cli/study_table.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "cli/json_file.h"
#include "framework/util/csv.h"
#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

const std::vector<std::string> kStatistics = {"mean", "median", "p95", "sd"};

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

std::string JsonCell(const nlohmann::json& value) {
  if (value.is_number_integer()) return std::to_string(value.get<int64_t>());
  if (value.is_number()) return Number(value.get<double>());
  if (value.is_string()) return value.get<std::string>();
  return "";
}

// "no face detected: 3; lost: 1"
std::string Reasons(const nlohmann::json& reasons) {
  std::string text;
  for (const auto& [reason, count] : reasons.items()) text += (text.empty() ? "" : "; ") + reason + ": " + JsonCell(count);
  return text;
}

bool IsLandmarkColumn(const std::string& name) {
  return name.size() > 2 && name[1] == '_' && std::string("xyXYZ").find(name[0]) != std::string::npos &&
         name.find_first_not_of("0123456789", 2) == std::string::npos;
}

// Written beside its place and renamed into it when complete, so a batch killed while
// writing leaves the previous table (or none), never half of one.
class CsvOut {
 public:
  explicit CsvOut(const std::string& path) : path_(path), partial_(path + ".partial"), out_(partial_) {
    if (!out_) throw Error(ErrorKind::kOutput, "cannot write '" + partial_ + "'");
  }
  ~CsvOut() {
    if (!closed_) std::remove(partial_.c_str());
  }
  void Row(const std::vector<std::string>& fields) {
    for (size_t i = 0; i < fields.size(); ++i) out_ << (i ? "," : "") << CsvField(fields[i]);
    out_ << '\n';
  }
  void Close() {
    out_.close();
    if (!out_ || std::rename(partial_.c_str(), path_.c_str()) != 0)
      throw Error(ErrorKind::kOutput, "cannot write '" + path_ + "'");
    closed_ = true;
  }

 private:
  std::string path_, partial_;
  std::ofstream out_;
  bool closed_ = false;
};

}  // namespace

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

void WriteStudyTable(const Manifest& manifest, const std::vector<RowOutcome>& outcomes, const std::string& dir) {
  std::vector<nlohmann::json> summaries;
  std::vector<std::string> value_columns, relations;
  std::set<std::string> seen_columns, seen_relations;
  for (const ManifestRow& row : manifest.rows) {
    const std::string path = (fs::path(dir) / row.folder() / "summary.json").string();
    nlohmann::json summary;
    if (fs::exists(path)) {
      try {
        summary = ReadJsonFile(path);
      } catch (const Error&) {
        summary = nlohmann::json();
      }
    }
    if (summary.is_object()) {
      const nlohmann::json measures = summary.value("measures", nlohmann::json::array());
      for (const auto& measure : measures)
        for (const auto& column : measure.value("columns", nlohmann::json::array()))
          if (seen_columns.insert(column.get<std::string>()).second) value_columns.push_back(column.get<std::string>());
      const nlohmann::json summary_relations = summary.value("relations", nlohmann::json::object());
      for (const auto& [name, unused] : summary_relations.items())
        if (seen_relations.insert(name).second) relations.push_back(name);
    }
    summaries.push_back(summary);
  }
  std::vector<std::string> header = manifest.columns;
  for (const char* name : {"state", "reason", "frames", "frames_tracked", "frames_without_face", "face_failure_reasons",
                           "pose_excluded", "pose_failed"})
    header.push_back(name);
  for (const std::string& column : value_columns) {
    for (const std::string& statistic : kStatistics) header.push_back(column + "_" + statistic);
    header.push_back(column + "_frames");
  }
  for (const std::string& relation : relations) header.push_back(relation);

  CsvOut out((fs::path(dir) / "study.csv").string());
  out.Row(header);
  for (size_t r = 0; r < manifest.rows.size(); ++r) {
    const ManifestRow& row = manifest.rows[r];
    const nlohmann::json& summary = summaries[r];
    std::vector<std::string> fields;
    for (const std::string& column : manifest.columns) fields.push_back(row.cells.at(column));
    fields.push_back(outcomes[r].state);
    fields.push_back(outcomes[r].reason);
    const nlohmann::json frames = summary.is_object() ? summary.value("frames", nlohmann::json::object()) : nlohmann::json::object();
    const nlohmann::json pose =
        summary.is_object() ? summary.value("pose", nlohmann::json::object()).value("run_counts", nlohmann::json::object())
                            : nlohmann::json::object();
    fields.push_back(JsonCell(frames.value("total", nlohmann::json())));
    fields.push_back(JsonCell(frames.value("success", nlohmann::json())));
    fields.push_back(JsonCell(frames.value("failed", nlohmann::json())));
    fields.push_back(Reasons(frames.value("failure_reasons", nlohmann::json::object())));
    fields.push_back(JsonCell(pose.value("excluded", nlohmann::json())));
    fields.push_back(JsonCell(pose.value("failed", nlohmann::json())));
    const nlohmann::json statistics =
        summary.is_object() ? summary.value("statistics", nlohmann::json::object()) : nlohmann::json::object();
    for (const std::string& column : value_columns) {
      const nlohmann::json stats = statistics.value(column, nlohmann::json::object());
      for (const std::string& statistic : kStatistics) fields.push_back(JsonCell(stats.value(statistic, nlohmann::json())));
      fields.push_back(JsonCell(stats.value("count", nlohmann::json())));
    }
    const nlohmann::json relation_values =
        summary.is_object() ? summary.value("relations", nlohmann::json::object()) : nlohmann::json::object();
    for (const std::string& relation : relations)
      fields.push_back(JsonCell(relation_values.value(relation, nlohmann::json::object()).value("value", nlohmann::json())));
    out.Row(fields);
  }
  out.Close();
}

int64_t WriteStudyFrames(const Manifest& manifest, const std::vector<RowOutcome>& outcomes, const std::string& dir) {
  // First the headers, for the union of the columns; then the rows.
  std::vector<std::string> columns;
  std::set<std::string> seen;
  for (size_t r = 0; r < manifest.rows.size(); ++r) {
    if (outcomes[r].state != "complete") continue;
    const CsvReader reader((fs::path(dir) / manifest.rows[r].folder() / "frames.csv").string());
    for (const std::string& column : reader.header())
      if (!IsLandmarkColumn(column) && seen.insert(column).second) columns.push_back(column);
  }
  CsvOut out((fs::path(dir) / "study_frames.csv").string());
  std::vector<std::string> header = {"subject", "session", "condition"};
  header.insert(header.end(), columns.begin(), columns.end());
  out.Row(header);
  int64_t written = 0;
  std::vector<std::string> fields, line;
  for (size_t r = 0; r < manifest.rows.size(); ++r) {
    if (outcomes[r].state != "complete") continue;
    const ManifestRow& row = manifest.rows[r];
    CsvReader reader((fs::path(dir) / row.folder() / "frames.csv").string());
    std::vector<int> source;  // for each output column, its index in this file or -1
    for (const std::string& column : columns) source.push_back(reader.Column(column));
    while (reader.Next(&fields)) {
      line = {row.subject, row.session, row.condition};
      for (int index : source) line.push_back(index >= 0 && index < static_cast<int>(fields.size()) ? fields[index] : "");
      out.Row(line);
      ++written;
    }
  }
  out.Close();
  return written;
}

}  // namespace hemiface::cli
