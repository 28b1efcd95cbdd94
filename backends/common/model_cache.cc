#include "backends/common/model_cache.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "framework/util/atomic_file.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"

namespace hemiface {
namespace fs = std::filesystem;
namespace {

std::string Environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

// A name for the cache made of hex digits only: the FNV-1a hash of `text` (collisions only
// cost a rebuild, since the entries they key are checked against their content).
std::string HexName(const std::string& text) {
  uint64_t hash = 1469598103934665603ull;
  for (unsigned char c : text) hash = (hash ^ c) * 1099511628211ull;
  std::ostringstream out;
  out << std::hex << hash;
  return out.str();
}

bool IsSha256Hex(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

}  // namespace

std::string ModelCacheDirectory() {
  const std::string own = Environment("HEMIFACE_CACHE_DIR");
  if (own == "off") return "";
  if (!own.empty()) return own;
  const std::string xdg = Environment("XDG_CACHE_HOME");
  if (!xdg.empty()) return (fs::path(xdg) / "hemiface").string();
  const std::string home = Environment("HOME");
  if (!home.empty()) return (fs::path(home) / ".cache" / "hemiface").string();
  return "";
}

std::shared_ptr<const MappedFile> MappedFile::Open(const std::string& path) {
  if (path.empty()) return nullptr;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return nullptr;
  struct stat st;
  void* data = MAP_FAILED;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0)
    data = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);  // the mapping keeps the file
  if (data == MAP_FAILED) return nullptr;
  return std::shared_ptr<const MappedFile>(new MappedFile(data, static_cast<size_t>(st.st_size)));
}

MappedFile::~MappedFile() { ::munmap(data_, size_); }

std::string CachePath(const std::string& kind, const std::string& name) {
  const std::string root = ModelCacheDirectory();
  if (root.empty()) return "";
  return (fs::path(root) / kind / name).string();
}

bool StoreInCache(const std::string& kind, const std::string& name, const std::string& bytes) {
  const std::string path = CachePath(kind, name);
  if (path.empty()) return false;
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  if (ec) return false;
  try {
    WriteFileAtomically(path, bytes);
  } catch (const Error&) {
    return false;
  }
  return true;
}

std::string FileIdentity(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(ErrorKind::kInput, "'" + path + "' does not exist");
  std::error_code ec;
  const fs::path canonical = fs::canonical(path, ec);
  std::ostringstream identity;
  identity << (ec ? fs::absolute(path).string() : canonical.string()) << '|' << st.st_size << '|' << st.st_mtim.tv_sec
           << '.' << st.st_mtim.tv_nsec << '|' << st.st_ino << '|' << st.st_dev;
  return identity.str();
}

std::string CachedSha256OfFile(const std::string& path) {
  const std::string identity = FileIdentity(path);
  const std::string name = HexName(identity);
  const std::string cached = CachePath("file-sha256", name);
  if (!cached.empty()) {
    // The entry holds the identity it was made for, then the hash: a different file with a
    // colliding name is not taken for this one.
    std::ifstream in(cached);
    std::string stored_identity, sha;
    if (std::getline(in, stored_identity) && std::getline(in, sha) && stored_identity == identity && IsSha256Hex(sha))
      return sha;
  }
  const std::string sha = Sha256OfFile(path);
  StoreInCache("file-sha256", name, identity + "\n" + sha + "\n");
  return sha;
}

}  // namespace hemiface
