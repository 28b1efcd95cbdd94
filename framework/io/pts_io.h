#pragma once
// iBUG .pts landmark files.
//
//   version: 1
//   n_points:  68
//   {
//   x y        (n_points lines)
//   }
//
// Coordinates in .pts files follow the 300-W convention: 1-BASED pixel coordinates. hemiface
// works in 0-based coordinates, so ReadPts subtracts 1 and WritePts adds 1. A headerless
// file of bare "x y" lines is accepted too.

#include <istream>
#include <string>
#include <vector>

#include "framework/geometry/landmarks.h"

namespace hemiface {

// Throws Error(kInput) if unreadable; Error(kData) naming the line for a malformed file,
// a non-number, NaN or infinity, or (expected_points > 0) a wrong point count.
Points ReadPts(const std::string& path, int expected_points = -1);
// The same from a stream; `name` stands for the file in messages.
Points ReadPts(std::istream& in, const std::string& name, int expected_points = -1);

// Throws Error(kOutput) on failure.
void WritePts(const std::string& path, const Points& points);
// The text WritePts writes.
std::string PtsText(const Points& points);

// An image and its ground truth beside it (NAME.jpg and NAME.pts).
struct AnnotatedImage {
  std::string image, pts;
};

// The images of `directory` (ListImageFiles, in name order) that have a same-named .pts file
// beside them; *without_pts (if given) counts those that have none.
std::vector<AnnotatedImage> ListAnnotatedImages(const std::string& directory, int* without_pts = nullptr);

}  // namespace hemiface
