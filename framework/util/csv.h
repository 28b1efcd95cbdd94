#pragma once
// A small streaming CSV reader for the files hemiface reads (its own frames.csv, OpenFace
// CSVs): comma-separated, no quoted fields, surrounding spaces trimmed (OpenFace writes ", ").

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace hemiface {

class CsvReader {
 public:
  // Reads the header line. Throws Error(kInput) if unreadable, Error(kData) if empty.
  explicit CsvReader(const std::string& path);

  const std::vector<std::string>& header() const { return header_; }
  // Index of a header column, or -1.
  int Column(const std::string& name) const;

  // Reads the next non-empty line into *fields; false at the end of the file.
  bool Next(std::vector<std::string>* fields);

  // 1-based line number of the line last read (header = 1).
  int64_t line_number() const { return line_number_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::vector<std::string> header_;
  int64_t line_number_ = 0;
};

void SplitCsvLine(const std::string& line, std::vector<std::string>* fields);

// Strict number parsing: the whole field must be a finite decimal number.
bool ParseFiniteDouble(const std::string& text, double* value);

}  // namespace hemiface
