#pragma once
// Two trackers' landmarks and values on the same input, compared (`hemiface compare`).

#include <nlohmann/json.hpp>

#include "framework/geometry/landmark_scheme.h"
#include "framework/io/frames_table.h"

namespace hemiface::cli {

// Two trackers' frames.csv of the same input, compared on the frames both tracked (rows
// matched by frame index):
//   {"frames": {"both", "only_a", "only_b", "neither"},
//    "landmarks": {"mean_nme", "median_nme", "regions": {region: mean_nme}},
//    "measures": {column: ToJson(Agreement)}}   (columns both tables have; pairs where both
//                                                 values are finite)
// NME of a frame = mean distance between the two trackers' points (of all points, or of a
// region's) / the mean of their two normalisation distances (iBUG 68: outer eye corners).
// requires: both tables of `scheme`'s point count.
nlohmann::json CompareTrackers(const FramesTable& a, const FramesTable& b, const LandmarkScheme& scheme);

}  // namespace hemiface::cli
