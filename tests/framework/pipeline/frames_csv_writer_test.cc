#include "framework/pipeline/frames_csv_writer.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "framework/util/csv.h"
#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

TEST_CASE("rows: values for tracked frames, empty fields (never zeros) for failed ones") {
  const std::string path = testing::FreshDir("frames_csv") + "/frames.csv";
  {
    FramesCsvWriter writer(path, 2, {{"m_a", "m_b"}, {"n"}});
    Frame frame;
    frame.index = 0;
    frame.timestamp_s = 0.04;
    TrackResult ok;
    ok.success = true;
    ok.confidence = 0.75;
    Points p(2, 2);
    p << 1.5, 2.5, 3.25, 4.125;
    ok.landmarks = Landmarks::AllVisible(p);
    MeasureResult m;
    m.valid = true;
    m.values = {0.5, 1.0 / 3.0};
    MeasureResult n;
    n.valid = true;
    n.values = {std::numeric_limits<double>::quiet_NaN()};
    writer.Consume(frame, ok, {m, n});
    frame.index = 1;
    TrackResult failed;
    failed.message = "no face detected";
    writer.Consume(frame, failed, {MeasureResult(), MeasureResult()});
    // bytes(): the file's size with every row so far (a resumed run cuts the file back to it).
    CHECK(writer.bytes() == static_cast<int64_t>(std::filesystem::file_size(path)));
    writer.Close();
  }
  int64_t appended = 0;
  {
    FramesCsvWriter appending(path, 2, {{"m_a", "m_b"}, {"n"}}, /*append=*/true);
    const auto before = static_cast<int64_t>(std::filesystem::file_size(path));
    CHECK(appending.bytes() == before);
    Frame frame;
    frame.index = 2;
    appending.Consume(frame, TrackResult(), {MeasureResult(), MeasureResult()});
    CHECK(appending.bytes() == static_cast<int64_t>(std::filesystem::file_size(path)));
    appended = appending.bytes() - before;
    CHECK(appended == 27);  // "2,0.000000,0,0.0000" and 7 empty fields
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - static_cast<uintmax_t>(appended));
  CsvReader reader(path);
  CHECK(reader.header().size() == 11);
  std::vector<std::string> f;
  REQUIRE(reader.Next(&f));
  CHECK(f == std::vector<std::string>{"0", "0.040000", "1", "0.7500", "1.5000", "3.2500", "2.5000", "4.1250", "0.5",
                                      "0.3333333333333333", ""});
  REQUIRE(reader.Next(&f));
  CHECK(f == std::vector<std::string>{"1", "0.040000", "0", "0.0000", "", "", "", "", "", "", ""});
  CHECK_FALSE(reader.Next(&f));

  // Read back as a table: landmarks of tracked frames, NaN for empty values.
  const FramesTable table = ReadFramesCsv(path);
  CHECK(table.num_points == 2);
  CHECK(table.frame == std::vector<int64_t>{0, 1});
  CHECK(table.success == std::vector<bool>{true, false});
  REQUIRE(table.landmarks[0].rows() == 2);
  CHECK(table.landmarks[0](1, 0) == 3.25);
  CHECK(table.landmarks[0](1, 1) == 4.125);
  CHECK(table.landmarks[1].rows() == 0);
  CHECK(table.value_columns == std::vector<std::string>{"m_a", "m_b", "n"});
  CHECK(table.values[0][0] == 0.5);
  CHECK(std::isnan(table.values[2][0]));
  CHECK(std::isnan(table.values[0][1]));
}

TEST_CASE("measure values read back as the very doubles computed (for the Python module's 1e-9 agreement)") {
  const std::string path = testing::FreshDir("frames_csv_exact") + "/frames.csv";
  // Values where 9 significant digits are not enough: a large pixel value, a tiny one, and
  // doubles one unit in the last place apart.
  const std::vector<double> values = {12345.678901234567, 1e-300, 2.0 / 3.0, std::nextafter(1.0, 2.0), -0.1,
                                      123456789.000000012};
  {
    FramesCsvWriter writer(path, 1, {{"a", "b", "c", "d", "e", "f"}});
    Frame frame;
    TrackResult ok;
    ok.success = true;
    ok.landmarks = Landmarks::AllVisible(Points::Zero(1, 2));
    MeasureResult m;
    m.valid = true;
    m.values = values;
    writer.Consume(frame, ok, {m});
    writer.Close();
  }
  const FramesTable table = ReadFramesCsv(path);
  REQUIRE(table.values.size() == values.size());
  for (size_t c = 0; c < values.size(); ++c) {
    REQUIRE(table.values[c].size() == 1);
    CHECK(table.values[c][0] == values[c]);
  }
}

TEST_CASE("landmarks, timestamps and confidences are printf's %.4f and %.6f, to the character") {
  const std::string path = testing::FreshDir("frames_csv_fixed") + "/frames.csv";
  // Halfway cases in decimal that are not in binary (0.00005, 2.5e-5), negatives that round
  // to zero, negative zero, large coordinates, a value one unit in the last place below a
  // rounding boundary, and a seeded spread of the sizes landmarks have.
  std::vector<double> xs = {0.00005, -0.00005, 2.5e-5, -0.0, -0.00001, 123456.78905, 0.12345, std::nextafter(0.12345, 0.0),
                            1e15 + 0.5, 0.99995, 639.99995};
  uint64_t state = 12345;
  for (int i = 0; i < 200; ++i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    xs.push_back((static_cast<double>(state >> 11) / 9007199254740992.0 - 0.25) * 2000.0);
  }
  const int n = static_cast<int>(xs.size());
  {
    FramesCsvWriter writer(path, n, {});
    Frame frame;
    frame.timestamp_s = 1.0000005;
    TrackResult ok;
    ok.success = true;
    ok.confidence = 0.00005;
    Points p(n, 2);
    for (int i = 0; i < n; ++i) p.row(i) << xs[i], -xs[i];
    ok.landmarks = Landmarks::AllVisible(p);
    writer.Consume(frame, ok, {});
    writer.Close();
  }
  auto printed = [](const char* format, double v) {
    char buffer[400];
    std::snprintf(buffer, sizeof(buffer), format, v);
    return std::string(buffer);
  };
  CsvReader reader(path);
  std::vector<std::string> f;
  REQUIRE(reader.Next(&f));
  REQUIRE(f.size() == static_cast<size_t>(4 + 2 * n));
  CHECK(f[1] == printed("%.6f", 1.0000005));
  CHECK(f[3] == printed("%.4f", 0.00005));
  for (int i = 0; i < n; ++i) {
    CHECK(f[4 + i] == printed("%.4f", xs[i]));
    CHECK(f[4 + n + i] == printed("%.4f", -xs[i]));
  }
}

TEST_CASE("an output file that cannot be created is an output error") {
  try {
    FramesCsvWriter writer("/nonexistent-dir/frames.csv", 2, {});
    CHECK(false);
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kOutput);
  }
}
