#include "framework/stats/descriptive.h"

#include <doctest/doctest.h>

#include <cmath>

using namespace hemiface;

TEST_CASE("percentiles interpolate linearly like numpy") {
  const std::vector<double> v = {1, 2, 3, 4, 10};
  CHECK(Percentile(v, 0.5) == 3.0);
  CHECK(Percentile(v, 0.95) == doctest::Approx(8.8));  // numpy.percentile([1,2,3,4,10], 95)
  CHECK(Percentile(v, 0.0) == 1.0);
  CHECK(Percentile(v, 1.0) == 10.0);
  CHECK(Percentile({7}, 0.95) == 7.0);
}

TEST_CASE("series statistics with the frame of the maximum") {
  const SeriesStatistics s = ComputeStatistics({2, 4, 4, 4, 5, 5, 7, 9}, {10, 11, 12, 13, 14, 15, 16, 17});
  CHECK(s.count == 8);
  CHECK(s.mean == 5.0);
  CHECK(s.sd == doctest::Approx(std::sqrt(32.0 / 7.0)));
  CHECK(s.median == 4.5);
  CHECK(s.max == 9.0);
  CHECK(s.min == 2.0);
  CHECK(s.frame_of_max == 17);
  CHECK(ComputeStatistics({}, {}).count == 0);
}
