#pragma once
// dlib's trainer (ensemble of regression trees) run on samples already in dlib's types: the
// one translation unit that compiles dlib's training templates. The checking build
// (HEMIFACE_SANITIZE) compiles it without the sanitizers: they slowed dlib's own split search
// tenfold (47 s against 4.3 s for the tests' 10-frame model) and check no line of ours;
// dlib_trainer.cc, which makes the samples and reads the model back, stays checked.

#include <string>
#include <vector>

#include <dlib/array.h>
#include <dlib/array2d.h>
#include <dlib/image_processing/full_object_detection.h>
#include <dlib/pixel.h>

namespace hemiface {

struct DlibTrainingOptions;

// Trains with the cascade settings of `options` and writes the model to `path` in dlib's
// shape_predictor format. Throws Error(kOutput) if `path` cannot be written.
void TrainAndWriteDlibCascade(const dlib::array<dlib::array2d<dlib::bgr_pixel>>& images,
                              const std::vector<std::vector<dlib::full_object_detection>>& samples,
                              const DlibTrainingOptions& options, const std::string& path);

}  // namespace hemiface
