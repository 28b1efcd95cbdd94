#pragma once
// A folder of images with .pts landmarks (the `select-frames` output) as `hemiface annotate`
// reviews it: which files may be read or written (only files inside the folder), saving a
// corrected .pts so that a kill at any moment leaves the old or the new file, never a partial
// one, and the record of which images were reviewed (DIR/annotations.json), which `train`
// reads to report how many of its images were corrected.
//
// annotations.json:
//   {"format": "hemiface-annotations", "version": 1,
//    "images": {"frame_000012.png": {"pts": "frame_000012.pts", "saves": 2,
//                                    "first_saved": "2026-...Z", "last_saved": "2026-...Z",
//                                    "moved_points": 3, "moved_last_save": 1}}}
// moved_points counts the points that differ from the original (NAME.pts.orig, the file as it
// was before its first save) by more than kMovedTolerancePx; moved_last_save those the last
// save changed. An image saved with moved_points 0 was reviewed and left as it was.

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "framework/geometry/landmarks.h"
#include "framework/io/pts_io.h"
#include "framework/util/atomic_file.h"

namespace hemiface {

// The file `relative` names inside `root` (a canonical folder), canonical. Refuses with
// Error(kInput, "refused: ...") an empty name, an absolute path, a ".." component, and a
// path that leads outside `root` through a symlink. The file need not exist.
std::string ResolveInside(const std::string& root, const std::string& relative);

// What annotations.json says about one image.
struct ReviewRecord {
  std::string pts;
  int saves = 0;
  std::string first_saved, last_saved;
  int moved_points = 0;
  int moved_last_save = 0;
};

// The records of DIR/annotations.json by image file name; empty when the file is absent.
// Throws Error(kData) naming the problem when it is not a valid record.
std::map<std::string, ReviewRecord> ReadReviewRecords(const std::string& directory);

constexpr double kMovedTolerancePx = 1e-6;

// The result of a save.
struct SaveResult {
  int moved_last_save = 0;  // points this save changed
  int moved_points = 0;     // points that differ from the original
  bool original_kept = false;  // this save wrote NAME.pts.orig
};

class AnnotationFolder {
 public:
  // Throws Error(kInput) when `directory` is not a folder, Error(kData) when it has no image
  // with a .pts beside it or its annotations.json is invalid.
  explicit AnnotationFolder(const std::string& directory, int num_points = 68);

  const std::string& root() const { return root_; }
  // Image file names (no folder), in name order.
  std::vector<std::string> ImageNames() const;
  int images_without_pts() const { return without_pts_; }

  // The canonical path of image `name` or of its .pts; Error(kInput, "refused: ...") for a
  // path outside the folder (see ResolveInside), Error(kInput, "no annotated image ...") for a
  // name that is not one of ImageNames().
  std::string ImagePath(const std::string& name) const;
  std::string PtsPath(const std::string& name) const;

  // The image's landmarks, 0-based.
  Points ReadPoints(const std::string& name) const;
  ReviewRecord Record(const std::string& name) const;

  // Parses `pts_text` (300-W .pts, 1-based, num_points points) and, only if it is valid,
  // keeps the current file as NAME.pts.orig (if there is none yet), writes the points (as
  // WritePts writes them) through WriteFileAtomically, and records the review in
  // annotations.json (also written atomically). Error(kData) for a malformed upload, nothing
  // written. Thread-safe: saves are serialised.
  SaveResult Save(const std::string& name, const std::string& pts_text);

 private:
  std::string root_;
  int num_points_;
  int without_pts_ = 0;
  std::map<std::string, AnnotatedImage> images_;  // by image file name
  mutable std::mutex mutex_;
};

}  // namespace hemiface
