#include "cli/run_checkpoint.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "framework/util/atomic_file.h"
#include "framework/util/binary_io.h"
#include "framework/util/errors.h"

namespace hemiface::cli {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[] = "hemiface checkpoint";
constexpr int32_t kVersion = 1;
constexpr int32_t kMaxState = 64 << 20;  // bytes of a tracker's or the pose step's state, at most

}  // namespace

std::string CheckpointPath(const std::string& folder) { return (fs::path(folder) / "checkpoint.bin").string(); }

void WriteCheckpoint(const std::string& folder, const std::string& input_sha256, const std::string& scheme,
                     const RunCheckpoint& checkpoint) {
  std::ostringstream bytes;
  BinaryWriter out(bytes, "checkpoint");
  out.Header(kMagic, kVersion, scheme);
  out.String(input_sha256);
  out.Value(checkpoint.frames);
  out.Value(checkpoint.csv_bytes);
  out.Counts(checkpoint.failures);
  out.String(checkpoint.tracker_state);
  out.Value<uint8_t>(checkpoint.pose_state ? 1 : 0);
  out.String(checkpoint.pose_state.value_or(""));
  out.Finish();
  WriteFileAtomically(CheckpointPath(folder), bytes.str());
}

std::optional<RunCheckpoint> ReadCheckpoint(const std::string& folder, const std::string& input_sha256,
                                            const std::string& scheme, std::string* why) {
  const std::string path = CheckpointPath(folder);
  if (!fs::exists(path)) {
    *why = "no checkpoint.bin";
    return std::nullopt;
  }
  std::ifstream file(path, std::ios::binary);
  RunCheckpoint c;
  try {
    BinaryReader in(file, "checkpoint.bin", ErrorKind::kData);
    in.Header(kMagic, kVersion, scheme);
    if (in.String("input", 256) != input_sha256) {
      *why = "checkpoint.bin is of another input";
      return std::nullopt;
    }
    c.frames = in.Value<int64_t>("frames");
    c.csv_bytes = in.Value<int64_t>("frames.csv size");
    if (c.frames < 1 || c.csv_bytes < 1) in.Fail("bad counts");
    c.failures = in.Counts("failure reasons", c.frames);  // a reason has a frame at least
    c.tracker_state = in.String("tracker state", kMaxState);
    const bool pose = in.Value<uint8_t>("pose step") != 0;
    std::string pose_state = in.String("pose step state", kMaxState);
    if (pose) c.pose_state = std::move(pose_state);
    in.Finish();
  } catch (const Error& e) {
    *why = std::string("checkpoint.bin is unreadable (") + e.what() + ")";
    return std::nullopt;
  }
  std::error_code ec;
  const uintmax_t csv_size = fs::file_size(fs::path(folder) / "frames.csv", ec);
  if (ec || csv_size < static_cast<uintmax_t>(c.csv_bytes)) {
    *why = "frames.csv is shorter than checkpoint.bin says (" + std::to_string(ec ? 0 : csv_size) + " bytes, not " +
           std::to_string(c.csv_bytes) + ")";
    return std::nullopt;
  }
  return c;
}

}  // namespace hemiface::cli
