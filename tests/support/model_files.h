#pragma once
// Model file helpers for the tests of the user-trained models (AamModel, AsmModel): their
// bytes, and the message a load of some bytes fails with.

#include <doctest/doctest.h>

#include <cstring>
#include <sstream>
#include <string>

#include "framework/util/errors.h"

namespace hemiface::testing {

template <typename Model>
std::string SavedBytes(const Model& model) {
  std::ostringstream out;
  model.Save(out);
  return out.str();
}

// The Error(kModel) message of loading `bytes` as a Model for `scheme`, "" if it loads.
template <typename Model>
std::string LoadError(const std::string& bytes, const std::string& scheme) {
  std::istringstream in(bytes);
  try {
    Model::Load(in, scheme);
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kModel);
    return e.what();
  }
  return "";
}

// Overwrites the bytes at `offset` with `value`, as the writer lays it out.
template <typename T>
void Put(std::string* bytes, size_t offset, T value) {
  REQUIRE(offset + sizeof(T) <= bytes->size());
  std::memcpy(bytes->data() + offset, &value, sizeof(T));
}

// Offset of the point and mode counts (two int32) of the shape model inside a model file:
// after its length-prefixed magic, int32 version and length-prefixed scheme name "ibug68".
inline size_t ShapeModelCountsOffset(const std::string& bytes) {
  const std::string magic = "hemiface-shape-model";
  const size_t found = bytes.find(magic);
  REQUIRE(found != std::string::npos);
  return found + magic.size() + 4 + 4 + 6;
}

// The shape model inside the model file `bytes` made corrupt: counts of 100,000 points with
// 200,000 modes (the largest allowed; 320 GB of modes) fail as truncated before allocating,
// and a mean coordinate far out (a face crop of gigapixels) fails the mean's check.
template <typename Model>
void CheckCorruptShapeModelRefused(const std::string& bytes) {
  const size_t counts = ShapeModelCountsOffset(bytes);
  std::string huge = bytes;
  Put<int32_t>(&huge, counts, 100000);
  Put<int32_t>(&huge, counts + 4, 200000);
  CHECK(LoadError<Model>(huge, "ibug68").find("shape model truncated in values (320003200000 bytes needed") !=
        std::string::npos);
  std::string spread = bytes;
  Put<double>(&spread, counts + 8 + 16, 1e300);
  CHECK(LoadError<Model>(spread, "ibug68").find("shape model: mean shape is not centred with unit RMS size") !=
        std::string::npos);
}

}  // namespace hemiface::testing
