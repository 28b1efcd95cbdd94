// Replays a fuzz target's seed corpus and saved crashers (fuzz/corpus/<target>/,
// fuzz/regressions/<target>/) through its LLVMFuzzerTestOneInput, built without libFuzzer:
// one executable per target, so every build runs what fuzzing once found. A crash fails the
// test by crashing it; an exception other than the target's expected ones escapes the
// harness and fails the CHECK that names the file.

#include <doctest/doctest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#ifdef HEMIFACE_FUZZ_GENERATED_SEED
#include "fuzz/model_seeds.h"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

namespace fs = std::filesystem;

void Feed(const std::string& bytes, const std::string& name) {
  INFO("input: " << name << " (" << bytes.size() << " bytes)");
  CHECK_NOTHROW(LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
}

std::vector<fs::path> FilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.is_regular_file() && entry.path().filename().string()[0] != '.') files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST_CASE("every seed and saved crasher of " HEMIFACE_FUZZ_TARGET " is handled") {
  const fs::path fuzz_dir = fs::path(HEMIFACE_SOURCE_DIR) / "fuzz";
  int fed = 0;
  for (const char* folder : {"corpus", "regressions"}) {
    for (const fs::path& file : FilesIn(fuzz_dir / folder / HEMIFACE_FUZZ_TARGET)) {
      std::ifstream in(file, std::ios::binary);
      REQUIRE_MESSAGE(in, "cannot read " << file);
      Feed(std::string(std::istreambuf_iterator<char>(in), {}), file.string());
      ++fed;
    }
  }
#ifdef HEMIFACE_FUZZ_GENERATED_SEED
  Feed(hemiface::fuzz::HEMIFACE_FUZZ_GENERATED_SEED(), "generated seed " HEMIFACE_FUZZ_TARGET);
  ++fed;
#endif
  // Not vacuous: a missing or emptied corpus folder fails.
  CHECK(fed >= 1);
  MESSAGE(fed << " inputs fed to " HEMIFACE_FUZZ_TARGET);
}

}  // namespace
