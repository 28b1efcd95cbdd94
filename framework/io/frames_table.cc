#include "framework/io/frames_table.h"

#include <algorithm>
#include <limits>

#include "framework/util/csv.h"
#include "framework/util/errors.h"

namespace hemiface {

std::vector<std::string> FramesCsvHeader(int num_points, const std::vector<std::string>& measure_columns) {
  std::vector<std::string> header = {"frame", "timestamp", "success", "confidence"};
  for (int i = 0; i < num_points; ++i) header.push_back("x_" + std::to_string(i));
  for (int i = 0; i < num_points; ++i) header.push_back("y_" + std::to_string(i));
  header.insert(header.end(), measure_columns.begin(), measure_columns.end());
  return header;
}

FramesTable ReadFramesCsv(const std::string& path) {
  CsvReader reader(path);
  auto fail = [&](const std::string& what) {
    return Error(ErrorKind::kData, "frames.csv '" + path + "' line " + std::to_string(reader.line_number()) + ": " + what);
  };
  const int frame_column = reader.Column("frame"), success_column = reader.Column("success");
  if (frame_column < 0 || success_column < 0) throw fail("no 'frame' or 'success' column; not a hemiface frames.csv");
  FramesTable table;
  while (reader.Column("x_" + std::to_string(table.num_points)) >= 0) ++table.num_points;
  std::vector<int> x(static_cast<size_t>(table.num_points)), y(x.size());
  int last = success_column;
  for (int i = 0; i < table.num_points; ++i) {
    x[static_cast<size_t>(i)] = reader.Column("x_" + std::to_string(i));
    y[static_cast<size_t>(i)] = reader.Column("y_" + std::to_string(i));
    if (y[static_cast<size_t>(i)] < 0) throw fail("column y_" + std::to_string(i) + " is missing");
    last = std::max({last, x[static_cast<size_t>(i)], y[static_cast<size_t>(i)]});
  }
  const std::vector<std::string>& header = reader.header();
  for (size_t c = static_cast<size_t>(last) + 1; c < header.size(); ++c) table.value_columns.push_back(header[c]);
  table.values.resize(table.value_columns.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> f;
  while (reader.Next(&f)) {
    if (f.size() != header.size())
      throw fail("has " + std::to_string(f.size()) + " fields; the header has " + std::to_string(header.size()));
    double number = 0;
    if (!ParseFiniteDouble(f[static_cast<size_t>(frame_column)], &number)) throw fail("frame is not a number");
    table.frame.push_back(static_cast<int64_t>(number));
    const bool success = f[static_cast<size_t>(success_column)] == "1";
    table.success.push_back(success);
    Points points;
    if (success) {
      points.resize(table.num_points, 2);
      for (int i = 0; i < table.num_points; ++i)
        if (!ParseFiniteDouble(f[static_cast<size_t>(x[static_cast<size_t>(i)])], &points(i, 0)) ||
            !ParseFiniteDouble(f[static_cast<size_t>(y[static_cast<size_t>(i)])], &points(i, 1)))
          throw fail("a successful frame without landmark " + std::to_string(i));
    }
    table.landmarks.push_back(std::move(points));
    for (size_t c = 0; c < table.value_columns.size(); ++c) {
      const std::string& field = f[static_cast<size_t>(last) + 1 + c];
      if (field.empty()) {
        table.values[c].push_back(nan);
      } else if (ParseFiniteDouble(field, &number)) {
        table.values[c].push_back(number);
      } else {
        throw fail("'" + field + "' in column " + table.value_columns[c] + " is not a number");
      }
    }
  }
  return table;
}

}  // namespace hemiface
