#pragma once
// LandmarkScheme: what the points of a markup mean.
//
// Left and right are always the SUBJECT's left and right, never the image's. In an
// unmirrored camera image the subject's right side appears on the image's left.
// In the built-in iBUG 68 scheme (0-based indices), points 36-41 are the subject's RIGHT
// eye and 42-47 the subject's LEFT eye; jaw point 0 is on the subject's right, 16 on the left.

#include <istream>
#include <map>

#include "framework/geometry/landmarks.h"
#include <string>
#include <vector>

namespace hemiface {

struct MirrorPair {
  int left = -1;   // point on the subject's left side
  int right = -1;  // its mirror partner on the subject's right side
};

class LandmarkScheme {
 public:
  std::string name;
  int num_points = 0;
  std::vector<MirrorPair> pairs;
  std::vector<int> midline;                        // points that mirror onto themselves
  std::map<std::string, std::vector<int>> regions;  // named point sets, e.g. "mouth"
  // Two points whose distance normalises lengths (iBUG 68: outer eye corners 36 and 45).
  int normalisation_a = -1;
  int normalisation_b = -1;
  // A mirror-symmetric mean face (midline on x = 0, unit normalisation distance, centroid
  // height 0), the canonical frontal frame of texture measures. Empty when the scheme has none.
  Points reference_shape;

  // True when num_points is in [1, 100000], every point index is in range, every point is in
  // at most one pair or the midline, and the normalisation points are set. Otherwise names
  // the problem in *error.
  bool Check(std::string* error) const;

  // Mirror partner of every point (itself for midline points, -1 when unpaired).
  std::vector<int> MirrorPartners() const;

  // Region names in a fixed (alphabetical) order.
  std::vector<std::string> RegionNames() const;

  // The iBUG/300-W 68-point markup: 29 mirror pairs, 10 midline points; regions jaw,
  // brows, nose, eyes, mouth; reference shape = generalised Procrustes mean of the 1,675
  // 300-W faces in ../shared/data/faces68, made symmetric.
  static LandmarkScheme IBug68();
};

// Loads a scheme from a JSON file:
//   {"format": "hemiface-scheme", "version": 1, "name": "...", "num_points": N,
//    "pairs": [[left, right], ...], "midline": [...], "regions": {"mouth": [...], ...},
//    "normalisation": [a, b], "reference_shape": [[x, y], ...] (optional)}
// Indices are 0-based. Throws Error(kData) naming the problem; Error(kInput) if unreadable.
LandmarkScheme LoadLandmarkScheme(const std::string& path);
// The same from a stream; `name` stands for the file in messages.
LandmarkScheme LoadLandmarkScheme(std::istream& in, const std::string& name);
void SaveLandmarkScheme(const LandmarkScheme& scheme, const std::string& path);

// "ibug68" gives the built-in scheme; anything else is read as a scheme file.
LandmarkScheme ResolveLandmarkScheme(const std::string& name_or_path);

// The landmarks of the mirror image of an image `width` pixels wide, renumbered so that every
// index keeps its meaning: point i is the reflection (x -> width - 1 - x) of point partner(i)
// (36-41 stay the subject's right eye). Its own inverse, so it also takes points found on a
// mirrored image back to the image. Throws Error(kData) when `landmarks` are not the scheme's
// points or a point has no partner.
Points MirroredLandmarks(const Points& landmarks, int width, const LandmarkScheme& scheme);

}  // namespace hemiface
