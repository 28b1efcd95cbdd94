#include "framework/core/registry.h"

#include <doctest/doctest.h>

#include "framework/util/errors.h"

using namespace hemiface;

namespace {
struct Thing {
  virtual ~Thing() = default;
  int value = 0;
};
}  // namespace

TEST_CASE("registry: sorted entries, creation, unknown names list the known ones") {
  Registry<Thing, int> registry("tracker");
  registry.Add("dlib", "one", [](const int& v) {
    auto t = std::make_unique<Thing>();
    t->value = v;
    return t;
  });
  registry.Add("aam", "two", [](const int&) { return std::make_unique<Thing>(); });
  CHECK(registry.entries().front().name == "aam");
  CHECK(registry.Get("dlib").create(7)->value == 7);
  CHECK(registry.Contains("aam"));
  try {
    registry.Get("aan");
    CHECK(false);
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kUsage);
    CHECK(std::string(e.what()) == "unknown tracker 'aan'; known: aam, dlib");
  }
}
