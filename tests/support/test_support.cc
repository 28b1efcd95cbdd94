#include "tests/support/test_support.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "framework/landmark_scheme.h"

namespace hemiface::testing {
namespace fs = std::filesystem;

std::string SourceDir() { return HEMIFACE_SOURCE_DIR; }
std::string BinaryDir() { return HEMIFACE_BINARY_DIR; }
std::string HemifaceBinary() { return HEMIFACE_EXECUTABLE; }
std::string DemoVideo() { return BinaryDir() + "/demo/demo.mp4"; }
std::string GraceHopperPhoto() { return "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg"; }

std::string SharedDataOrSkip(const std::string& relative) {
  const char* env = std::getenv("HEMIFACE_DATA");
  const std::string root = env && *env ? env : SourceDir() + "/../shared/data";
  const std::string path = root + "/" + relative;
  if (!fs::exists(path)) {
    std::cout << "SKIPPED: this test needs '" << path << "' (../shared/data or $HEMIFACE_DATA), which is absent\n";
    std::exit(77);
  }
  return path;
}

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(BinaryDir()) / "test_output" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

Points RealFace68() {
  static const int kPoints[68][2] = {
      {180, 205}, {182, 225}, {186, 247}, {190, 269}, {198, 289}, {209, 308}, {225, 321}, {245, 329}, {267, 332},
      {289, 329}, {309, 321}, {325, 308}, {337, 288}, {347, 267}, {351, 245}, {354, 221}, {354, 198}, {192, 183},
      {198, 169}, {212, 161}, {228, 162}, {242, 168}, {285, 165}, {299, 156}, {316, 154}, {331, 160}, {339, 174},
      {266, 188}, {266, 205}, {267, 221}, {267, 237}, {246, 246}, {257, 249}, {268, 252}, {279, 249}, {289, 245},
      {212, 195}, {219, 187}, {230, 187}, {239, 195}, {230, 197}, {220, 197}, {291, 192}, {300, 184}, {311, 183},
      {319, 190}, {311, 193}, {301, 193}, {232, 281}, {244, 273}, {258, 271}, {267, 273}, {277, 270}, {289, 272},
      {301, 277}, {290, 284}, {278, 288}, {268, 290}, {257, 289}, {244, 286}, {238, 280}, {257, 278}, {267, 279},
      {277, 277}, {295, 277}, {278, 278}, {268, 280}, {258, 279}
  };
  Points p(68, 2);
  for (int i = 0; i < 68; ++i) p.row(i) << kPoints[i][0], kPoints[i][1];
  return p;
}

Points SymmetricFace68() {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const std::vector<int> partner = scheme.MirrorPartners();
  Points p = RealFace68();
  p.col(0).array() -= p.col(0).mean();
  Points symmetric(68, 2);
  for (int i = 0; i < 68; ++i) {
    const int j = partner[static_cast<size_t>(i)];
    // Average each point with its partner's mirror image: (x_i - x_j) / 2, (y_i + y_j) / 2.
    symmetric(i, 0) = 0.5 * (p(i, 0) - p(j, 0));
    symmetric(i, 1) = 0.5 * (p(i, 1) + p(j, 1));
  }
  return symmetric;
}

CommandResult RunHemiface(const std::string& args) {
  CommandResult result;
  const std::string command = "'" + HemifaceBinary() + "' " + args + " 2>&1";
  std::FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace hemiface::testing
