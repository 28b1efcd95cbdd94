#include "backends/dlib/dlib_cascade_training.h"

#include <dlib/image_processing.h>

#include "backends/dlib/dlib_trainer.h"
#include "framework/util/errors.h"

namespace hemiface {

void TrainAndWriteDlibCascade(const dlib::array<dlib::array2d<dlib::bgr_pixel>>& images,
                              const std::vector<std::vector<dlib::full_object_detection>>& samples,
                              const DlibTrainingOptions& options, const std::string& path) {
  dlib::shape_predictor_trainer trainer;
  trainer.set_cascade_depth(options.cascade_depth);
  trainer.set_num_trees_per_cascade_level(options.trees_per_level);
  trainer.set_tree_depth(options.tree_depth);
  trainer.set_oversampling_amount(options.oversampling);
  trainer.set_nu(options.nu);
  trainer.set_feature_pool_size(options.feature_pool_size);
  trainer.set_num_threads(options.threads);
  trainer.set_random_seed(std::to_string(options.seed));
  const dlib::shape_predictor predictor = trainer.train(images, samples);
  try {
    dlib::serialize(path) << predictor;
  } catch (const std::exception& e) {
    throw Error(ErrorKind::kOutput, "cannot write model '" + path + "': " + e.what());
  }
}

}  // namespace hemiface
