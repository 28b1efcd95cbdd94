#include "framework/io/pts_io.h"

#include <doctest/doctest.h>

#include <fstream>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir + "/" + name) << text;
  return dir + "/" + name;
}

std::string DataErrorOf(const std::string& path, int expected = -1) {
  try {
    ReadPts(path, expected);
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kData);
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE(".pts: 1-based on disk, 0-based in memory, round trip") {
  const std::string dir = testing::FreshDir("pts_round_trip");
  const std::string path = Write(dir, "a.pts", "version: 1\nn_points:  3\n{\n1 1\n10.5 20.25\n3 4\n}\n");
  const Points p = ReadPts(path, 3);
  CHECK(p(0, 0) == 0.0);
  CHECK(p(0, 1) == 0.0);
  CHECK(p(1, 0) == 9.5);
  CHECK(p(1, 1) == 19.25);
  WritePts(dir + "/b.pts", p);
  CHECK(ReadPts(dir + "/b.pts").isApprox(p));
  const Points face = testing::RealFace68();
  WritePts(dir + "/face.pts", face);
  CHECK((ReadPts(dir + "/face.pts", 68) - face).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE(".pts: headerless files of bare x y lines are accepted") {
  const std::string dir = testing::FreshDir("pts_headerless");
  const Points p = ReadPts(Write(dir, "h.pts", "1 2\n3 4\n"));
  CHECK(p.rows() == 2);
  CHECK(p(1, 1) == 3.0);
}

TEST_CASE(".pts: wrong count, non-numbers, NaN and infinity are data errors naming the line") {
  const std::string dir = testing::FreshDir("pts_bad");
  CHECK(DataErrorOf(Write(dir, "count.pts", "version: 1\nn_points: 3\n{\n1 1\n2 2\n}\n")).find("n_points is 3 but 2") != std::string::npos);
  CHECK(DataErrorOf(Write(dir, "scheme.pts", "1 1\n2 2\n"), 68).find("the scheme has 68") != std::string::npos);
  CHECK(DataErrorOf(Write(dir, "word.pts", "{\n1 x\n}\n")).find("line 2") != std::string::npos);
  CHECK(DataErrorOf(Write(dir, "nan.pts", "{\nnan 1\n}\n")).find("finite") != std::string::npos);
  CHECK(DataErrorOf(Write(dir, "inf.pts", "{\n1 inf\n}\n")).find("finite") != std::string::npos);
  CHECK(DataErrorOf(Write(dir, "open.pts", "{\n1 1\n")).find("missing closing") != std::string::npos);
  CHECK(DataErrorOf(Write(dir, "empty.pts", "")).find("no points") != std::string::npos);
  // Beyond int's range (found by fuzz/pts_fuzz: the cast was undefined).
  CHECK(DataErrorOf(Write(dir, "huge.pts", "n_points: 5e9\n{\n1 2\n}\n")).find("line 1: bad n_points '5e9'") != std::string::npos);
  CHECK_THROWS_AS(ReadPts(dir + "/absent.pts"), Error);
}
