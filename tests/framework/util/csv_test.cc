#include "framework/util/csv.h"

#include <doctest/doctest.h>

#include <fstream>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

TEST_CASE("split trims OpenFace's ', ' separators and keeps empty fields") {
  std::vector<std::string> f;
  SplitCsvLine("frame, face_id,x_0,,y_0\r", &f);
  CHECK(f == std::vector<std::string>{"frame", "face_id", "x_0", "", "y_0"});
}

TEST_CASE("strict finite number parsing") {
  double v = 0;
  CHECK(ParseFiniteDouble("12.5", &v));
  CHECK(v == 12.5);
  CHECK(ParseFiniteDouble("-1e3", &v));
  CHECK_FALSE(ParseFiniteDouble("", &v));
  CHECK_FALSE(ParseFiniteDouble("12a", &v));
  CHECK_FALSE(ParseFiniteDouble("nan", &v));
  CHECK_FALSE(ParseFiniteDouble("inf", &v));
  CHECK_FALSE(ParseFiniteDouble("1e999", &v));
}

TEST_CASE("reader: header, columns, rows, line numbers; blank lines skipped") {
  const std::string path = testing::FreshDir("csv_reader") + "/a.csv";
  std::ofstream(path) << "a, b\n1, 2\n\n3,4\n";
  CsvReader reader(path);
  CHECK(reader.Column("b") == 1);
  CHECK(reader.Column("c") == -1);
  std::vector<std::string> f;
  REQUIRE(reader.Next(&f));
  CHECK(f[1] == "2");
  REQUIRE(reader.Next(&f));
  CHECK(reader.line_number() == 4);
  CHECK_FALSE(reader.Next(&f));
  const std::string empty = testing::FreshDir("csv_empty") + "/e.csv";
  std::ofstream(empty).flush();
  CHECK_THROWS_AS(CsvReader{empty}, Error);
}
