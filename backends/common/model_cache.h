#pragma once
// A folder of files derived from model files, kept between runs so that a process starts
// fast: dlib's decoded face detector, the dlib predictor in a form that is memory-mapped
// instead of parsed, and model files' SHA-256. Everything in it can be rebuilt from the
// model files; a cache that cannot be read or written only makes start-up slower.

#include <cstddef>
#include <memory>
#include <string>

namespace hemiface {

// $HEMIFACE_CACHE_DIR; else $XDG_CACHE_HOME/hemiface; else $HOME/.cache/hemiface. Empty (no
// cache) when HEMIFACE_CACHE_DIR is "off" or none of these is set.
std::string ModelCacheDirectory();

// A whole file mapped read-only into memory. Processes that map the same file share its pages.
class MappedFile {
 public:
  // Null when `path` cannot be opened or mapped (or is empty).
  static std::shared_ptr<const MappedFile> Open(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const char* data() const { return static_cast<const char*>(data_); }
  size_t size() const { return size_; }

 private:
  MappedFile(void* data, size_t size) : data_(data), size_(size) {}
  void* data_;
  size_t size_;
};

// `name` in the cache folder's `kind` subfolder ("dlib-predictor"), or "" without a cache.
std::string CachePath(const std::string& kind, const std::string& name);

// Stores `bytes` at CachePath(kind, name) (atomically: a reader sees the whole file or none).
// Returns false, and leaves the cache as it was, when there is no cache or it cannot be written.
bool StoreInCache(const std::string& kind, const std::string& name, const std::string& bytes);

// A string that changes whenever the file at `path` may have: its canonical path, size,
// modification time (ns), inode and device. Throws Error(kInput) if it does not exist.
std::string FileIdentity(const std::string& path);

// Sha256OfFile (framework/util/file_hash.h), remembered in the cache under the file's identity,
// so an unchanged file is hashed once.
std::string CachedSha256OfFile(const std::string& path);

}  // namespace hemiface
