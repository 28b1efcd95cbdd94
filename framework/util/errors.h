#pragma once
// Error kinds shared by every layer, and the process exit code each maps to.
//
// Exceptions are for configuration and I/O errors (bad option, unreadable file, broken
// model). Per-frame outcomes (no face, lost track) are values in TrackResult, never
// exceptions. The CLI turns an Error into one line on stderr and ExitCode(kind).

#include <stdexcept>
#include <string>

namespace hemiface {

enum class ErrorKind {
  kUsage,   // bad command line: unknown option, tracker, measure; failed Check()
  kInput,   // input missing, unreadable or not a video / image folder
  kModel,   // model file missing, corrupt, wrong format or scheme
  kOutput,  // output folder not creatable or not writable, write failure
  kData,    // input readable but its content is invalid (bad .pts, bad replay CSV)
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// Distinct exit codes, documented in the README and `hemiface --help`.
inline int ExitCode(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kUsage: return 2;
    case ErrorKind::kInput: return 3;
    case ErrorKind::kModel: return 4;
    case ErrorKind::kOutput: return 5;
    case ErrorKind::kData: return 6;
  }
  return 1;
}

// Exit codes of runs that finished but whose results are not complete, or hold nothing.
constexpr int kExitTruncated = 7;      // the input ended before the frames its container announces
constexpr int kExitNoFace = 8;         // no face in any frame
constexpr int kExitRowsFailed = 9;     // batch: some rows failed (the others are complete)
constexpr int kExitInterrupted = 130;  // SIGINT or SIGTERM: results so far, resumable

}  // namespace hemiface
