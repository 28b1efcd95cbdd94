#include "framework/pipeline/statistics_sink.h"

#include <doctest/doctest.h>

using namespace hemiface;

TEST_CASE("the sink counts frames without a value and ignores them") {
  StatisticsSink sink({{"a"}});
  Frame frame;
  MeasureResult valid;
  valid.valid = true;
  for (int i = 0; i < 4; ++i) {
    frame.index = i;
    valid.values = {static_cast<double>(i)};
    sink.Consume(frame, TrackResult(), {i == 2 ? MeasureResult() : valid});
  }
  const nlohmann::json j = sink.ToJson();
  CHECK(j["a"]["count"] == 3);
  CHECK(j["a"]["frames_without_value"] == 1);
  CHECK(j["a"]["max"] == 3.0);
  CHECK(j["a"]["frame_of_max"] == 3);
  CHECK(j["a"]["median"] == 1.0);
}
