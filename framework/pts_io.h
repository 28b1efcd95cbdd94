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

#include <string>

#include "framework/landmarks.h"

namespace hemiface {

// Throws Error(kInput) if unreadable; Error(kData) naming the line for a malformed file,
// a non-number, NaN or infinity, or (expected_points > 0) a wrong point count.
Points ReadPts(const std::string& path, int expected_points = -1);

// Throws Error(kOutput) on failure.
void WritePts(const std::string& path, const Points& points);

}  // namespace hemiface
