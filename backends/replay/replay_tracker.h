#pragma once
// Replay "tracker": reads landmarks that were produced elsewhere instead of tracking them.
//
// Accepted inputs (detected from the path):
//   * a CSV with columns x_0..x_{N-1}, y_0..y_{N-1} and success: hemiface's own frames.csv
//     or an OpenFace CSV (OpenFace's ", " separators are fine; rows with face_id != 0 are
//     skipped; confidence is read when present, else 1). The frame column, when present,
//     must rise by exactly 1 from row to row; row k is the input's k-th frame whatever the
//     first frame number (OpenFace counts from 1, hemiface from 0). When the CSV has the
//     six pose columns pose_Tx..pose_Rz (OpenFace's and hemiface's), each row's pose is
//     passed on as TrackResult::reported_pose (not where pose_success is 0 or the values are
//     empty; a value that is not a number is an error, as for landmarks).
//   * a folder of iBUG .pts files (1-based coordinates): for image folders, NAME.pts belongs
//     to NAME.jpg; otherwise the k-th file in name order is the k-th frame.
// A frame with no row (the file is shorter than the video) gives success = 0 with a message.

#include <memory>
#include <string>
#include <vector>

#include "framework/core/tracker.h"
#include "framework/geometry/landmark_scheme.h"

namespace hemiface {

struct ReplayTrackerOptions {
  std::string landmarks_path;  // CSV file or folder of .pts files
  std::string scheme = "ibug68";  // built-in scheme name or scheme file

  bool Check(std::string* error) const;
};

// Opens and validates the header. Throws Error(kInput) if unreadable, Error(kData) if
// columns are missing or do not match the scheme. Rows are read as frames arrive.
std::unique_ptr<Tracker> CreateReplayTracker(const ReplayTrackerOptions& options);

// The timestamps of every frame in a replay file (for landmark-only runs without a video):
// the CSV's timestamp column (else row / 25 fps), or k / 25 for a .pts folder.
std::vector<double> ReadReplayTimestamps(const std::string& landmarks_path);

}  // namespace hemiface
