#include "framework/io/frames_table.h"

#include <doctest/doctest.h>

#include <fstream>
#include <string>
#include <vector>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

TEST_CASE("header uses OpenFace's landmark column names, then measure columns") {
  const auto h = FramesCsvHeader(2, {"m_a", "m_b"});
  CHECK(h == std::vector<std::string>{"frame", "timestamp", "success", "confidence", "x_0", "x_1", "y_0", "y_1", "m_a", "m_b"});
}

TEST_CASE("a damaged frames.csv is refused with the line") {
  const std::string dir = testing::FreshDir("frames_csv_bad");
  auto error_of = [&](const std::string& text) -> std::string {
    {
      std::ofstream out(dir + "/f.csv");
      out << text;
    }
    try {
      ReadFramesCsv(dir + "/f.csv");
    } catch (const Error& e) {
      CHECK(e.kind() == ErrorKind::kData);
      return e.what();
    }
    return "";
  };
  const std::string header = "frame,timestamp,success,confidence,x_0,y_0,m\n";
  CHECK(error_of("a,b\n1,2\n").find("not a hemiface frames.csv") != std::string::npos);
  CHECK(error_of("frame,success,x_0\n0,1,3\n").find("column y_0 is missing") != std::string::npos);
  CHECK(error_of(header + "0,0,1,1,5,6\n").find("line 2: has 6 fields") != std::string::npos);
  CHECK(error_of(header + "0,0,1,1,,6,1\n").find("without landmark 0") != std::string::npos);
  CHECK(error_of(header + "0,0,1,1,5,6,abc\n").find("'abc' in column m") != std::string::npos);
  CHECK(error_of(header + "0,0,0,0,,,\n1,0.04,1,1,5,6,nan\n").find("line 3") != std::string::npos);
}
