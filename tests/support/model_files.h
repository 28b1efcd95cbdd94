#pragma once
// Model file helpers for the tests of the user-trained models (AamModel, AsmModel): their
// bytes, and the message a load of some bytes fails with.

#include <doctest/doctest.h>

#include <cstring>
#include <sstream>
#include <string>

#include "framework/errors.h"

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

}  // namespace hemiface::testing
