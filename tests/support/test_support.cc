#include "tests/support/test_support.h"

#include <doctest/doctest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <Eigen/Geometry>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "framework/geometry/landmark_scheme.h"
#include "framework/util/csv.h"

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
      {172, 202}, {176, 224}, {182, 245}, {187, 266}, {195, 287}, {206, 305}, {222, 319}, {243, 329}, {267, 331},
      {290, 328}, {308, 318}, {324, 304}, {335, 284}, {342, 263}, {345, 240}, {348, 217}, {349, 193}, {185, 189},
      {192, 173}, {209, 165}, {227, 164}, {244, 171}, {282, 168}, {298, 160}, {315, 159}, {330, 165}, {338, 180},
      {264, 189}, {266, 205}, {267, 221}, {268, 237}, {246, 245}, {257, 249}, {268, 252}, {278, 248}, {288, 245},
      {208, 195}, {216, 188}, {227, 187}, {238, 195}, {228, 196}, {217, 197}, {290, 193}, {300, 184}, {310, 184},
      {318, 190}, {311, 193}, {300, 194}, {231, 277}, {244, 273}, {258, 271}, {267, 273}, {278, 270}, {290, 272},
      {302, 276}, {291, 283}, {278, 288}, {268, 289}, {258, 288}, {244, 285}, {236, 277}, {257, 278}, {267, 278},
      {278, 277}, {298, 276}, {278, 278}, {268, 279}, {258, 278}
  };
  Points p(68, 2);
  for (int i = 0; i < 68; ++i) p.row(i) << kPoints[i][0], kPoints[i][1];
  return p;
}

Points ClosedMouthFace68() {
  Points face = RealFace68();
  face = ((face.rowwise() - face.colwise().mean()) * (150.0 / (face.col(0).maxCoeff() - face.col(0).minCoeff()))).rowwise() +
         Eigen::RowVector2d(160, 170);
  face.row(65) = face.row(63);
  face.row(66) = face.row(62);
  face.row(67) = face.row(61);
  return face;
}

Points SimilarityTransformed(const Points& p, double angle, double scale, double tx, double ty) {
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(angle).toRotationMatrix();
  return (scale * p * r.transpose()).rowwise() + Eigen::RowVector2d(tx, ty);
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

namespace {

}  // namespace

std::vector<Points> ReadFrameLandmarks(const std::string& path) {
  CsvReader reader(path);
  const int success = reader.Column("success"), x0 = reader.Column("x_0"), y0 = reader.Column("y_0");
  if (success < 0 || x0 < 0 || y0 < 0) throw std::runtime_error("'" + path + "' has no success, x_0 or y_0 column");
  std::vector<Points> frames;
  std::vector<std::string> f;
  while (reader.Next(&f)) {
    Points p;
    if (f[static_cast<size_t>(success)] == "1") {
      p.resize(68, 2);
      for (int i = 0; i < 68; ++i) {
        p(i, 0) = std::stod(f[static_cast<size_t>(x0 + i)]);
        p(i, 1) = std::stod(f[static_cast<size_t>(y0 + i)]);
      }
    }
    frames.push_back(p);
  }
  return frames;
}

std::vector<double> ReadCsvColumn(const std::string& path, const std::string& column) {
  CsvReader reader(path);
  const int index = reader.Column(column);
  if (index < 0) throw std::runtime_error("'" + path + "' has no column '" + column + "'");
  std::vector<double> values;
  std::vector<std::string> fields;
  while (reader.Next(&fields)) {
    const std::string& field = fields.at(static_cast<size_t>(index));
    double value = NAN;
    if (!field.empty() && !ParseFiniteDouble(field, &value))
      throw std::runtime_error("'" + path + "' line " + std::to_string(reader.line_number()) + ": '" + field + "' is not a number");
    values.push_back(value);
  }
  return values;
}

CommandResult RunHemiface(const std::string& args, const std::string& environment) {
  CommandResult result;
  const std::string command = (environment.empty() ? "" : environment + " ") + "'" + HemifaceBinary() + "' " + args + " 2>&1";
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

namespace hemiface::testing {

void ExpectOneLineError(const std::string& args, int exit_code, const std::string& text) {
  const CommandResult r = RunHemiface(args);
  INFO("hemiface " << args << "\n" << r.output);
  CHECK(r.exit_code == exit_code);
  CHECK(r.output.find(text) != std::string::npos);
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  CHECK(r.output.rfind("hemiface: ", 0) == 0);
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

int SpawnHemiface(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all = {HemifaceBinary()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  REQUIRE(rc == 0);
  return pid;
}

int WaitForExit(int pid) {
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

size_t CsvRows(const std::string& path) {
  const std::string text = ReadTextFile(path);
  size_t lines = 0;
  for (char c : text) lines += c == '\n' ? 1 : 0;
  return lines > 0 ? lines - 1 : 0;
}

std::string Quote(const std::string& path) { return "'" + path + "'"; }

std::string ErrorOf(const std::function<void()>& f, ErrorKind* kind) {
  try {
    f();
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  }
  return "no error";
}

int CountTemporaries(const std::string& dir) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().filename().string().rfind(".hemiface-save-", 0) == 0) ++n;
  return n;
}

}  // namespace hemiface::testing
