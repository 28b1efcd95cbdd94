#pragma once
// Model file helpers for the tests of the user-trained models (AamModel, AsmModel): their
// bytes, and the message a load of some bytes fails with.

#include <doctest/doctest.h>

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

}  // namespace hemiface::testing
