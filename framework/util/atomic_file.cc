#include "framework/util/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "framework/util/errors.h"

namespace hemiface {
namespace fs = std::filesystem;
namespace {

constexpr const char kTemporaryPrefix[] = ".hemiface-save-";

std::string ErrnoText() { return std::strerror(errno); }

// Writes all of `bytes` to `fd`, retrying short writes and EINTR.
bool WriteAll(int fd, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& bytes) {
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string temporary = (folder / (std::string(kTemporaryPrefix) + "XXXXXX")).string();
  auto fail = [&](const std::string& what) {
    return Error(ErrorKind::kOutput, "cannot write '" + path + "': " + what);
  };
  const int fd = ::mkstemp(temporary.data());
  if (fd < 0) throw fail(ErrnoText());
  // The new file keeps the old one's permissions (mkstemp makes 0600).
  struct stat old_stat;
  const mode_t mode = ::stat(path.c_str(), &old_stat) == 0 ? (old_stat.st_mode & 07777) : 0644;
  bool ok = ::fchmod(fd, mode) == 0 && WriteAll(fd, bytes) && ::fsync(fd) == 0;
  std::string error = ok ? "" : ErrnoText();
  if (::close(fd) != 0 && ok) {
    ok = false;
    error = ErrnoText();
  }
  if (ok && ::rename(temporary.c_str(), path.c_str()) != 0) {
    ok = false;
    error = ErrnoText();
  }
  if (!ok) {
    ::unlink(temporary.c_str());
    throw fail(error);
  }
  // The rename itself reaches the disk with the folder's entry.
  const int dir_fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

int RemoveStaleTemporaries(const std::string& directory) {
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() == sizeof(kTemporaryPrefix) - 1 + 6 && name.rfind(kTemporaryPrefix, 0) == 0 &&
        entry.is_regular_file() && fs::remove(entry.path(), ec))
      ++removed;
  }
  return removed;
}

}  // namespace hemiface
