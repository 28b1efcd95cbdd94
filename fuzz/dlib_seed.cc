#include <dlib/image_processing/shape_predictor.h>

#include <sstream>

#include "fuzz/model_seeds.h"

namespace hemiface::fuzz {

std::string TinyDlibPredictorBytes() {
  dlib::matrix<float, 0, 1> initial_shape(6);
  initial_shape = 0.2f, 0.3f, 0.5f, 0.7f, 0.8f, 0.3f;
  std::vector<std::vector<dlib::impl::regression_tree>> forests(1);
  for (int t = 0; t < 2; ++t) {
    dlib::impl::regression_tree tree;
    tree.splits.push_back({0, static_cast<unsigned long>(t + 1), 0.5f});
    for (int leaf = 0; leaf < 2; ++leaf) {
      dlib::matrix<float, 0, 1> values(6);
      values = 0.01f * static_cast<float>(leaf + 1);
      tree.leaf_values.push_back(values);
    }
    forests[0].push_back(tree);
  }
  const std::vector<std::vector<dlib::vector<float, 2>>> pixels = {{{0.25f, 0.3f}, {0.5f, 0.6f}, {0.75f, 0.3f}}};
  const dlib::shape_predictor predictor(initial_shape, forests, pixels);
  std::ostringstream out;
  dlib::serialize(predictor, out);
  return out.str();
}

}  // namespace hemiface::fuzz
