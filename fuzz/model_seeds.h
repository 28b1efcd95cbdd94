#pragma once
// Tiny valid model files for the model loaders' seed corpora, made by the real trainers and
// writers (so they follow the file formats as those change) from a few synthetic faces:
// a few KB each instead of the megabytes of a real model. Deterministic (seeded).

#include <string>

namespace hemiface::fuzz {

std::string TinyAamModelBytes();
std::string TinyAsmModelBytes();
// A 3-point dlib shape predictor: one cascade of two one-split trees (dlib_seed.cc; dlib headers).
std::string TinyDlibPredictorBytes();

}  // namespace hemiface::fuzz
