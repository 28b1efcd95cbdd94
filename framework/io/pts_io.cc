#include "framework/io/pts_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "framework/io/video_source.h"
#include "framework/util/csv.h"
#include "framework/util/errors.h"

namespace hemiface {

Points ReadPts(const std::string& path, int expected_points) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kInput, "cannot read landmark file '" + path + "'");
  return ReadPts(in, path, expected_points);
}

Points ReadPts(std::istream& in, const std::string& path, int expected_points) {
  auto fail = [&](int line, const std::string& what) {
    return Error(ErrorKind::kData, "'" + path + "' line " + std::to_string(line) + ": " + what);
  };
  std::vector<std::pair<double, double>> xy;
  int declared = -1;
  bool in_braces = false, saw_braces = false, closed = false;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream tokens(line);
    std::string first;
    if (!(tokens >> first)) continue;
    if (first == "version:") continue;
    if (first == "n_points:") {
      std::string count;
      tokens >> count;
      double n = 0;
      // Range first: casting a double beyond int's range is undefined.
      if (!ParseFiniteDouble(count, &n) || !(n > 0 && n <= std::numeric_limits<int>::max()) || n != std::floor(n))
        throw fail(line_number, "bad n_points '" + count + "'");
      declared = static_cast<int>(n);
      continue;
    }
    if (first == "{") {
      in_braces = saw_braces = true;
      continue;
    }
    if (first == "}") {
      in_braces = false;
      closed = true;
      continue;
    }
    if (closed) throw fail(line_number, "text after the closing '}'");
    if (saw_braces && !in_braces) throw fail(line_number, "point outside '{ }'");
    std::string second, extra;
    tokens >> second;
    double x = 0, y = 0;
    if (!ParseFiniteDouble(first, &x) || !ParseFiniteDouble(second, &y) || (tokens >> extra))
      throw fail(line_number, "expected two finite numbers 'x y', got '" + line + "'");
    xy.emplace_back(x, y);
  }
  if (in_braces) throw Error(ErrorKind::kData, "'" + path + "': missing closing '}'");
  if (xy.empty()) throw Error(ErrorKind::kData, "'" + path + "': no points");
  if (declared >= 0 && static_cast<int>(xy.size()) != declared)
    throw Error(ErrorKind::kData, "'" + path + "': n_points is " + std::to_string(declared) + " but " +
                                      std::to_string(xy.size()) + " points follow");
  if (expected_points > 0 && static_cast<int>(xy.size()) != expected_points)
    throw Error(ErrorKind::kData, "'" + path + "': " + std::to_string(xy.size()) + " points; the scheme has " +
                                      std::to_string(expected_points));
  Points points(static_cast<Eigen::Index>(xy.size()), 2);
  for (size_t i = 0; i < xy.size(); ++i) {
    points(static_cast<Eigen::Index>(i), 0) = xy[i].first - 1.0;
    points(static_cast<Eigen::Index>(i), 1) = xy[i].second - 1.0;
  }
  return points;
}

void WritePts(const std::string& path, const Points& points) {
  std::ofstream out(path);
  out << PtsText(points);
  out.close();
  if (!out) throw Error(ErrorKind::kOutput, "cannot write landmark file '" + path + "'");
}

std::string PtsText(const Points& points) {
  std::ostringstream out;
  out << "version: 1\nn_points:  " << points.rows() << "\n{\n";
  out.precision(10);
  for (Eigen::Index i = 0; i < points.rows(); ++i) out << points(i, 0) + 1.0 << ' ' << points(i, 1) + 1.0 << '\n';
  out << "}\n";
  return out.str();
}

std::vector<AnnotatedImage> ListAnnotatedImages(const std::string& directory, int* without_pts) {
  std::vector<AnnotatedImage> out;
  int missing = 0;
  for (const std::string& path : ListImageFiles(directory)) {
    const std::string pts = (std::filesystem::path(path).parent_path() / std::filesystem::path(path).stem()).string() + ".pts";
    if (std::filesystem::exists(pts)) {
      out.push_back({path, pts});
    } else {
      ++missing;
    }
  }
  if (without_pts) *without_pts = missing;
  return out;
}

}  // namespace hemiface
