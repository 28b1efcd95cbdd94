// Writing a file atomically: replacing, keeping permissions, failing half way, and the
// temporary files a killed writer leaves.
#include "framework/util/atomic_file.h"

#include <doctest/doctest.h>

#include <sys/resource.h>
#include <sys/stat.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;
namespace fs = std::filesystem;

using testing::CountTemporaries;
using testing::ErrorOf;

namespace {

std::string Slurp(const std::string& path) { return testing::ReadTextFile(path); }

}  // namespace

TEST_CASE("WriteFileAtomically: writes, replaces, keeps the old file's permissions, leaves no temporary") {
  const std::string dir = testing::FreshDir("atomic_write");
  const std::string path = dir + "/x.pts";
  WriteFileAtomically(path, "first\n");
  CHECK(Slurp(path) == "first\n");
  ::chmod(path.c_str(), 0640);
  WriteFileAtomically(path, "second\n");
  CHECK(Slurp(path) == "second\n");
  struct stat st;
  REQUIRE(::stat(path.c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0640);
  CHECK(CountTemporaries(dir) == 0);
}

TEST_CASE("WriteFileAtomically: a write that fails half way leaves the old file and no temporary") {
  const std::string dir = testing::FreshDir("atomic_write_fail");
  const std::string path = dir + "/x.pts";
  WriteFileAtomically(path, "old content\n");
  // A file-size limit fails the write after 4 KB (EFBIG with SIGXFSZ ignored), like a full disk.
  std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit saved;
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &saved) == 0);
  struct rlimit limited = saved;
  limited.rlim_cur = 4096;
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &limited) == 0);
  ErrorKind kind = ErrorKind::kUsage;
  const std::string message = ErrorOf([&] { WriteFileAtomically(path, std::string(100000, 'x')); }, &kind);
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &saved) == 0);
  CHECK(kind == ErrorKind::kOutput);
  CHECK(message.find("cannot write '" + path + "'") != std::string::npos);
  CHECK(Slurp(path) == "old content\n");
  CHECK(CountTemporaries(dir) == 0);
}

TEST_CASE("WriteFileAtomically: an unwritable folder is an output error") {
  ErrorKind kind = ErrorKind::kUsage;
  ErrorOf([] { WriteFileAtomically("/nonexistent-folder/x.pts", "x"); }, &kind);
  CHECK(kind == ErrorKind::kOutput);
}

TEST_CASE("RemoveStaleTemporaries removes only what the writer leaves") {
  const std::string dir = testing::FreshDir("stale_temporaries");
  std::ofstream(dir + "/.hemiface-save-abc123") << "partial";
  std::ofstream(dir + "/.hemiface-save-notmine.txt") << "keep";
  std::ofstream(dir + "/a.pts") << "keep";
  CHECK(RemoveStaleTemporaries(dir) == 1);
  CHECK(!fs::exists(dir + "/.hemiface-save-abc123"));
  CHECK(fs::exists(dir + "/.hemiface-save-notmine.txt"));
  CHECK(fs::exists(dir + "/a.pts"));
}
