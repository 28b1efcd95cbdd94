#pragma once
// DIR/checkpoint.bin: where a `measure` run stood after one of its frames, so that
// `measure --resume` goes on from the next frame exactly as the run would have (frames.csv
// and summary.json the same as an uninterrupted run's). It holds the frames done, the size of
// frames.csv after them, the failure reasons of those frames, and the tracker's and the pose
// step's state (framework/core/tracker.h's SaveState). The run writes it about every 5 s of
// frames (--checkpoint-interval) and after its last frame when stopped by SIGINT or SIGTERM,
// each time through a temporary file and a rename, so a kill leaves the last whole one; a
// complete run removes it.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace hemiface::cli {

struct RunCheckpoint {
  int64_t frames = 0;     // the frames done: 0 .. frames - 1
  int64_t csv_bytes = 0;  // frames.csv's size with their rows
  std::map<std::string, int64_t> failures;  // why frames done had no face, with their counts
  std::string tracker_state;
  std::optional<std::string> pose_state;  // none without a pose step
};

// DIR/checkpoint.bin.
std::string CheckpointPath(const std::string& folder);

// Writes `checkpoint` for a run of the input with SHA-256 `input_sha256` (empty for an input
// that is not one file) and landmark scheme `scheme`. Throws Error(kOutput) when it cannot.
void WriteCheckpoint(const std::string& folder, const std::string& input_sha256, const std::string& scheme,
                     const RunCheckpoint& checkpoint);

// The folder's checkpoint, if a resumed run can start from it: it exists, reads whole, is of
// this input and scheme, and frames.csv holds at least its rows. Else std::nullopt and *why
// says which ("no checkpoint.bin", "checkpoint.bin is of another input", ...).
std::optional<RunCheckpoint> ReadCheckpoint(const std::string& folder, const std::string& input_sha256,
                                            const std::string& scheme, std::string* why);

}  // namespace hemiface::cli
