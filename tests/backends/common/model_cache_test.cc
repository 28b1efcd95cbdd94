// The model cache: where it lives, what it remembers of a file, and that it only speeds
// things up (off, or unwritable, everything still works).

#include "backends/common/model_cache.h"

#include <doctest/doctest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "framework/util/errors.h"
#include "framework/util/file_hash.h"
#include "tests/support/test_support.h"

using namespace hemiface;
namespace fs = std::filesystem;

namespace {

// Sets an environment variable for the scope, restoring the old value after.
class ScopedEnvironment {
 public:
  ScopedEnvironment(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~ScopedEnvironment() {
    if (had_)
      ::setenv(name_, old_.c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  bool had_ = false;
  std::string old_;
};

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

int FilesIn(const std::string& folder) {
  if (!fs::exists(folder)) return 0;
  int n = 0;
  for (const auto& entry : fs::directory_iterator(folder)) n += entry.is_regular_file() ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("the cache folder: HEMIFACE_CACHE_DIR, then XDG_CACHE_HOME, then HOME; off turns it off") {
  const ScopedEnvironment xdg("XDG_CACHE_HOME", "/x/cache");
  const ScopedEnvironment home("HOME", "/home/someone");
  {
    const ScopedEnvironment own("HEMIFACE_CACHE_DIR", "/own");
    CHECK(ModelCacheDirectory() == "/own");
    CHECK(CachePath("kind", "name") == "/own/kind/name");
  }
  {
    const ScopedEnvironment own("HEMIFACE_CACHE_DIR", "off");
    CHECK(ModelCacheDirectory().empty());
    CHECK(CachePath("kind", "name").empty());
    CHECK_FALSE(StoreInCache("kind", "name", "bytes"));
  }
  const ScopedEnvironment own("HEMIFACE_CACHE_DIR", nullptr);
  CHECK(ModelCacheDirectory() == "/x/cache/hemiface");
  {
    const ScopedEnvironment no_xdg("XDG_CACHE_HOME", nullptr);
    CHECK(ModelCacheDirectory() == "/home/someone/.cache/hemiface");
    const ScopedEnvironment no_home("HOME", nullptr);
    CHECK(ModelCacheDirectory().empty());
  }
}

TEST_CASE("a file's SHA-256 is remembered for the unchanged file and recomputed when it changes") {
  const std::string folder = testing::FreshDir("model_cache");
  const std::string cache = folder + "/cache";
  const ScopedEnvironment own("HEMIFACE_CACHE_DIR", cache.c_str());
  const std::string model = folder + "/model.bin";
  WriteText(model, "first content");
  const std::string first = CachedSha256OfFile(model);
  CHECK(first == Sha256OfFile(model));
  CHECK(FilesIn(cache + "/file-sha256") == 1);

  // The entry is what is read back: a forged hash under the same identity is returned, which
  // shows the file is not hashed again while unchanged.
  const std::string entry = fs::directory_iterator(cache + "/file-sha256")->path().string();
  WriteText(entry, FileIdentity(model) + "\n" + std::string(64, 'c') + "\n");
  CHECK(CachedSha256OfFile(model) == std::string(64, 'c'));
  // A damaged entry is not trusted.
  WriteText(entry, FileIdentity(model) + "\nnot a hash\n");
  CHECK(CachedSha256OfFile(model) == first);

  // New content (another size and time): another identity, hashed anew.
  WriteText(model, "second, longer content");
  fs::last_write_time(model, fs::last_write_time(model) + std::chrono::seconds(2));
  CHECK(CachedSha256OfFile(model) == Sha256OfFile(model));
  CHECK(CachedSha256OfFile(model) != first);
  CHECK_THROWS_AS(CachedSha256OfFile(folder + "/missing"), Error);
}

TEST_CASE("without a cache, or with one that cannot be written, the hash is still right") {
  const std::string folder = testing::FreshDir("model_cache_off");
  const std::string model = folder + "/model.bin";
  WriteText(model, "content");
  {
    const ScopedEnvironment off("HEMIFACE_CACHE_DIR", "off");
    CHECK(CachedSha256OfFile(model) == Sha256OfFile(model));
  }
  // A regular file where the cache folder would be: nothing can be created under it.
  WriteText(folder + "/blocked", "");
  const ScopedEnvironment blocked("HEMIFACE_CACHE_DIR", (folder + "/blocked").c_str());
  CHECK(CachedSha256OfFile(model) == Sha256OfFile(model));
  CHECK_FALSE(StoreInCache("kind", "name", "bytes"));
}

TEST_CASE("a mapped file shows the file's bytes; an empty or missing one does not map") {
  const std::string folder = testing::FreshDir("model_cache_map");
  WriteText(folder + "/some", "mapped bytes");
  const auto file = MappedFile::Open(folder + "/some");
  REQUIRE(file);
  CHECK(std::string(file->data(), file->size()) == "mapped bytes");
  WriteText(folder + "/empty", "");
  CHECK_FALSE(MappedFile::Open(folder + "/empty"));
  CHECK_FALSE(MappedFile::Open(folder + "/missing"));
  CHECK_FALSE(MappedFile::Open(folder));
  CHECK_FALSE(MappedFile::Open(""));
}

TEST_CASE("a stored entry is complete and replaces the old one") {
  const std::string folder = testing::FreshDir("model_cache_store");
  const ScopedEnvironment own("HEMIFACE_CACHE_DIR", (folder + "/cache").c_str());
  CHECK(StoreInCache("kind", "entry", "old"));
  CHECK(StoreInCache("kind", "entry", "new bytes"));
  CHECK(testing::ReadTextFile(CachePath("kind", "entry")) == "new bytes");
  CHECK(FilesIn(folder + "/cache/kind") == 1);  // no temporary file left
}
