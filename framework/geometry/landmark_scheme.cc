#include "framework/geometry/landmark_scheme.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr const char* kSchemeMagic = "hemiface-scheme";
constexpr int kSchemeVersion = 1;
constexpr int kMaxSchemePoints = 100000;

std::vector<int> Range(int first, int last) {
  std::vector<int> v(static_cast<size_t>(last - first + 1));
  std::iota(v.begin(), v.end(), first);
  return v;
}

}  // namespace

bool LandmarkScheme::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "scheme '" + name + "': " + what;
    return false;
  };
  // The bound keeps a corrupt count from allocating gigabytes below; shape models allow as many.
  if (num_points <= 0 || num_points > kMaxSchemePoints)
    return fail("num_points must be in [1, " + std::to_string(kMaxSchemePoints) + "], got " + std::to_string(num_points));
  auto in_range = [&](int i) { return i >= 0 && i < num_points; };
  std::vector<int> uses(static_cast<size_t>(num_points), 0);
  for (const MirrorPair& p : pairs) {
    if (!in_range(p.left) || !in_range(p.right))
      return fail("pair (" + std::to_string(p.left) + ", " + std::to_string(p.right) +
                  ") out of range [0, " + std::to_string(num_points) + ")");
    if (p.left == p.right) return fail("pair of point " + std::to_string(p.left) + " with itself; use midline");
    ++uses[static_cast<size_t>(p.left)];
    ++uses[static_cast<size_t>(p.right)];
  }
  for (int m : midline) {
    if (!in_range(m)) return fail("midline point " + std::to_string(m) + " out of range");
    ++uses[static_cast<size_t>(m)];
  }
  for (int i = 0; i < num_points; ++i)
    if (uses[static_cast<size_t>(i)] > 1)
      return fail("point " + std::to_string(i) + " is in more than one pair or the midline");
  for (const auto& [region, points] : regions) {
    if (points.empty()) return fail("region '" + region + "' is empty");
    for (int i : points)
      if (!in_range(i)) return fail("region '" + region + "' point " + std::to_string(i) + " out of range");
  }
  if (!in_range(normalisation_a) || !in_range(normalisation_b) || normalisation_a == normalisation_b)
    return fail("normalisation must name two distinct points in range");
  if (reference_shape.rows() != 0 && reference_shape.rows() != num_points)
    return fail("reference_shape has " + std::to_string(reference_shape.rows()) + " points, not " + std::to_string(num_points));
  if (reference_shape.rows() != 0 && !reference_shape.allFinite()) return fail("reference_shape holds a non-finite value");
  return true;
}

std::vector<int> LandmarkScheme::MirrorPartners() const {
  std::vector<int> partner(static_cast<size_t>(num_points), -1);
  for (const MirrorPair& p : pairs) {
    partner[static_cast<size_t>(p.left)] = p.right;
    partner[static_cast<size_t>(p.right)] = p.left;
  }
  for (int m : midline) partner[static_cast<size_t>(m)] = m;
  return partner;
}

std::vector<std::string> LandmarkScheme::RegionNames() const {
  std::vector<std::string> names;
  for (const auto& entry : regions) names.push_back(entry.first);
  return names;
}

LandmarkScheme LandmarkScheme::IBug68() {
  LandmarkScheme s;
  s.name = "ibug68";
  s.num_points = 68;
  s.pairs = {
      // jaw: 0 is on the subject's right, 16 on the left
      {16, 0}, {15, 1}, {14, 2}, {13, 3}, {12, 4}, {11, 5}, {10, 6}, {9, 7},
      // brows: 17-21 subject's right brow (outer to inner), 22-26 left brow (inner to outer)
      {26, 17}, {25, 18}, {24, 19}, {23, 20}, {22, 21},
      // lower nose
      {35, 31}, {34, 32},
      // eyes: 36-41 subject's right eye (36 outer corner), 42-47 left eye (45 outer corner)
      {45, 36}, {44, 37}, {43, 38}, {42, 39}, {47, 40}, {46, 41},
      // outer lips: 48 subject's right mouth corner, 54 left corner
      {54, 48}, {53, 49}, {52, 50}, {55, 59}, {56, 58},
      // inner lips
      {64, 60}, {63, 61}, {65, 67},
  };
  s.midline = {8, 27, 28, 29, 30, 33, 51, 57, 62, 66};
  s.regions = {
      {"jaw", Range(0, 16)},
      {"brows", Range(17, 26)},
      {"nose", Range(27, 35)},
      {"eyes", Range(36, 47)},
      {"mouth", Range(48, 67)},
  };
  s.normalisation_a = 36;
  s.normalisation_b = 45;
  // Generalised Procrustes mean (similarity, 10 iterations) of the 1,675 ground-truth shapes
  // of ../shared/data/faces68/train, eyes levelled, each pair averaged with its mirror image,
  // scaled to unit inter-ocular distance (36-45).
  static const double kReference[68][2] = {
      {-0.8185, -0.4187}, {-0.8122, -0.2040}, {-0.7874, 0.0102}, {-0.7425, 0.2204}, {-0.6585, 0.4156}, {-0.5291, 0.5858},
      {-0.3718, 0.7286}, {-0.1977, 0.8439}, {0.0000, 0.8764}, {0.1977, 0.8439}, {0.3718, 0.7286}, {0.5291, 0.5858},
      {0.6585, 0.4156}, {0.7425, 0.2204}, {0.7874, 0.0102}, {0.8122, -0.2040}, {0.8185, -0.4187}, {-0.6658, -0.5941},
      {-0.5632, -0.6816}, {-0.4223, -0.7071}, {-0.2770, -0.6868}, {-0.1374, -0.6341}, {0.1374, -0.6341}, {0.2770, -0.6868},
      {0.4223, -0.7071}, {0.5632, -0.6816}, {0.6658, -0.5941}, {0.0000, -0.4584}, {0.0000, -0.3161}, {0.0000, -0.1751},
      {0.0000, -0.0303}, {-0.1631, 0.0632}, {-0.0844, 0.0917}, {0.0000, 0.1179}, {0.0844, 0.0917}, {0.1631, 0.0632},
      {-0.5000, -0.4397}, {-0.4137, -0.4928}, {-0.3056, -0.4911}, {-0.2175, -0.4203}, {-0.3153, -0.3983}, {-0.4209, -0.4002},
      {0.2175, -0.4203}, {0.3056, -0.4911}, {0.4137, -0.4928}, {0.5000, -0.4397}, {0.4209, -0.4002}, {0.3153, -0.3983},
      {-0.3143, 0.3303}, {-0.2005, 0.2815}, {-0.0814, 0.2558}, {0.0000, 0.2765}, {0.0814, 0.2558}, {0.2005, 0.2815},
      {0.3143, 0.3303}, {0.2043, 0.4425}, {0.0885, 0.4914}, {0.0000, 0.5003}, {-0.0885, 0.4914}, {-0.2043, 0.4425},
      {-0.2666, 0.3367}, {-0.0826, 0.3275}, {0.0000, 0.3362}, {0.0826, 0.3275}, {0.2666, 0.3367}, {0.0841, 0.3835},
      {0.0000, 0.3934}, {-0.0841, 0.3835}
  };
  s.reference_shape.resize(68, 2);
  for (int i = 0; i < 68; ++i) s.reference_shape.row(i) << kReference[i][0], kReference[i][1];
  return s;
}

LandmarkScheme LoadLandmarkScheme(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kInput, "cannot read scheme file '" + path + "'");
  return LoadLandmarkScheme(in, path);
}

LandmarkScheme LoadLandmarkScheme(std::istream& in, const std::string& path) {
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw Error(ErrorKind::kData, "scheme file '" + path + "' is not valid JSON");
  }
  LandmarkScheme s;
  try {
    if (j.value("format", std::string()) != kSchemeMagic)
      throw Error(ErrorKind::kData, "scheme file '" + path + "' lacks \"format\": \"" + kSchemeMagic + "\"");
    const int version = j.at("version").get<int>();
    if (version != kSchemeVersion)
      throw Error(ErrorKind::kData, "scheme file '" + path + "' has version " + std::to_string(version) +
                                        "; this build reads version " + std::to_string(kSchemeVersion));
    s.name = j.at("name").get<std::string>();
    s.num_points = j.at("num_points").get<int>();
    for (const auto& p : j.at("pairs")) {
      if (!p.is_array() || p.size() != 2) throw Error(ErrorKind::kData, "scheme file '" + path + "': each pair must be [left, right]");
      s.pairs.push_back({p[0].get<int>(), p[1].get<int>()});
    }
    s.midline = j.value("midline", std::vector<int>());
    s.regions = j.value("regions", std::map<std::string, std::vector<int>>());
    const auto norm = j.at("normalisation").get<std::vector<int>>();
    if (norm.size() != 2) throw Error(ErrorKind::kData, "scheme file '" + path + "': normalisation must be [a, b]");
    s.normalisation_a = norm[0];
    s.normalisation_b = norm[1];
    if (j.contains("reference_shape")) {
      const auto rows = j.at("reference_shape").get<std::vector<std::vector<double>>>();
      s.reference_shape.resize(static_cast<Eigen::Index>(rows.size()), 2);
      for (size_t i = 0; i < rows.size(); ++i) {
        if (rows[i].size() != 2) throw Error(ErrorKind::kData, "scheme file '" + path + "': reference_shape rows must be [x, y]");
        s.reference_shape.row(static_cast<Eigen::Index>(i)) << rows[i][0], rows[i][1];
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorKind::kData, "scheme file '" + path + "': " + e.what());
  }
  std::string error;
  if (!s.Check(&error)) throw Error(ErrorKind::kData, "scheme file '" + path + "': " + error);
  return s;
}

void SaveLandmarkScheme(const LandmarkScheme& s, const std::string& path) {
  nlohmann::json j;
  j["format"] = kSchemeMagic;
  j["version"] = kSchemeVersion;
  j["name"] = s.name;
  j["num_points"] = s.num_points;
  j["pairs"] = nlohmann::json::array();
  for (const MirrorPair& p : s.pairs) j["pairs"].push_back({p.left, p.right});
  j["midline"] = s.midline;
  j["regions"] = s.regions;
  j["normalisation"] = {s.normalisation_a, s.normalisation_b};
  if (s.reference_shape.rows() > 0) {
    j["reference_shape"] = nlohmann::json::array();
    for (Eigen::Index i = 0; i < s.reference_shape.rows(); ++i)
      j["reference_shape"].push_back({s.reference_shape(i, 0), s.reference_shape(i, 1)});
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw Error(ErrorKind::kOutput, "cannot write scheme file '" + path + "'");
}

LandmarkScheme ResolveLandmarkScheme(const std::string& name_or_path) {
  if (name_or_path == "ibug68") return LandmarkScheme::IBug68();
  return LoadLandmarkScheme(name_or_path);
}

Points MirroredLandmarks(const Points& landmarks, int width, const LandmarkScheme& scheme) {
  if (landmarks.rows() != scheme.num_points)
    throw Error(ErrorKind::kData, "mirroring: " + std::to_string(landmarks.rows()) + " landmarks for the " +
                                      std::to_string(scheme.num_points) + " points of scheme '" + scheme.name + "'");
  const std::vector<int> partner = scheme.MirrorPartners();
  Points mirrored(landmarks.rows(), 2);
  for (int i = 0; i < scheme.num_points; ++i) {
    if (partner[i] < 0) throw Error(ErrorKind::kData, "mirroring: point " + std::to_string(i) + " of scheme '" + scheme.name + "' has no mirror partner");
    mirrored(i, 0) = width - 1 - landmarks(partner[i], 0);
    mirrored(i, 1) = landmarks(partner[i], 1);
  }
  return mirrored;
}

}  // namespace hemiface
