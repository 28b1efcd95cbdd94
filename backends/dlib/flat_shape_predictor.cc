#include "backends/dlib/flat_shape_predictor.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "framework/binary_io.h"

namespace hemiface {
namespace {

// dlib's deserialize sizes a std::vector or matrix by the count in the stream before it reads
// an element, so a corrupt count allocates gigabytes. Every element takes at least one byte,
// so this reader refuses a count beyond the bytes left, and reads the elements with dlib's
// own deserializers (the same format).
// Shapes, leaves and feature offsets are in units of the face box (a trained model's stay
// within a few); far larger finite values overflow dlib's rounding to whole pixels.
bool InRange(float value) { return std::abs(value) <= 1000.0f; }

class BoundedInput {
 public:
  explicit BoundedInput(std::istream& in) : in_(in), end_(StreamEnd(in)) {}

  template <typename T>
  void Read(T* item) {
    using dlib::deserialize;  // and by argument-dependent lookup the hidden friends of dlib::impl's types
    deserialize(*item, in_);
  }

  template <typename T, typename ReadElement>
  void Vector(std::vector<T>* v, const char* what, ReadElement read_element) {
    unsigned long count = 0;
    Read(&count);
    Check(count, what);
    v->resize(count);
    for (T& element : *v) read_element(&element);
  }

  // A dlib::matrix<float, 0, 1>: rows and columns (negated in dlib's newer format), values.
  void Column(dlib::matrix<float, 0, 1>* m, const char* what) {
    long rows = 0, columns = 0;
    Read(&rows);
    Read(&columns);
    if (rows < 0 && columns < 0 && rows != std::numeric_limits<long>::min() && columns != std::numeric_limits<long>::min()) {
      rows = -rows;
      columns = -columns;
    }
    if (rows < 0 || columns != 1) throw std::runtime_error(std::string("shape_predictor ") + what + " is not a column vector");
    Check(static_cast<unsigned long>(rows), what);
    m->set_size(rows);
    for (long r = 0; r < rows; ++r) {
      Read(&(*m)(r));
      if (!InRange((*m)(r))) throw std::runtime_error(std::string("shape_predictor ") + what + " holds a value beyond +-1000");
    }
  }

 private:
  void Check(unsigned long count, const char* what) {
    const std::istream::pos_type here = in_.tellg();
    if (end_ < 0 || here < 0) return;
    const unsigned long left = static_cast<unsigned long>(end_ - here);
    if (count > left)
      throw std::runtime_error(std::string("shape_predictor ") + what + " count " + std::to_string(count) + " exceeds the " +
                               std::to_string(left) + " bytes left");
  }

  std::istream& in_;
  const std::istream::pos_type end_;  // -1: unknown
};

}  // namespace

void FlatShapePredictor::Load(std::istream& in) {
  // The field order of dlib::serialize(const shape_predictor&), dlib 19.x.
  BoundedInput input(in);
  int version = 0;
  input.Read(&version);
  if (version != 1) throw std::runtime_error("unsupported shape_predictor version " + std::to_string(version));
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_index;
  std::vector<std::vector<dlib::vector<float, 2>>> anchor_deltas;
  input.Column(&initial_shape_, "initial shape");
  input.Vector(&forests, "cascade", [&](std::vector<dlib::impl::regression_tree>* trees) {
    input.Vector(trees, "tree", [&](dlib::impl::regression_tree* tree) {
      input.Vector(&tree->splits, "split", [&](dlib::impl::split_feature* split) { input.Read(split); });
      input.Vector(&tree->leaf_values, "leaf", [&](dlib::matrix<float, 0, 1>* leaf) { input.Column(leaf, "leaf"); });
    });
  });
  input.Vector(&anchor_index, "cascade", [&](std::vector<unsigned long>* indices) {
    input.Vector(indices, "anchor", [&](unsigned long* index) { input.Read(index); });
  });
  input.Vector(&anchor_deltas, "cascade", [&](std::vector<dlib::vector<float, 2>>* deltas) {
    input.Vector(deltas, "anchor", [&](dlib::vector<float, 2>* delta) {
      input.Read(delta);
      if (!InRange(delta->x()) || !InRange(delta->y())) throw std::runtime_error("shape_predictor anchor offset beyond +-1000");
    });
  });
  if (initial_shape_.size() == 0 || initial_shape_.size() % 2 != 0 || forests.size() != anchor_index.size() ||
      forests.size() != anchor_deltas.size())
    throw std::runtime_error("inconsistent shape_predictor");

  const size_t coordinates = static_cast<size_t>(initial_shape_.size());
  cascades_.clear();
  for (size_t c = 0; c < forests.size(); ++c) {
    Cascade cascade;
    cascade.anchor_index = anchor_index[c];
    cascade.anchor_deltas = anchor_deltas[c];
    const size_t features = cascade.anchor_index.size();
    if (cascade.anchor_deltas.size() != features) throw std::runtime_error("inconsistent shape_predictor features");
    for (unsigned long a : cascade.anchor_index)
      if (a >= coordinates / 2) throw std::runtime_error("shape_predictor anchor out of range");
    for (const dlib::impl::regression_tree& tree : forests[c]) {
      if (tree.leaf_values.size() != tree.splits.size() + 1) throw std::runtime_error("shape_predictor tree is not full");
      cascade.tree_split_offset.push_back(cascade.split_threshold.size());
      cascade.tree_leaf_offset.push_back(cascade.leaves.size());
      for (const dlib::impl::split_feature& split : tree.splits) {
        if (split.idx1 >= features || split.idx2 >= features) throw std::runtime_error("shape_predictor split out of range");
        cascade.split_first.push_back(static_cast<uint32_t>(split.idx1));
        cascade.split_second.push_back(static_cast<uint32_t>(split.idx2));
        cascade.split_threshold.push_back(split.thresh);
      }
      for (const dlib::matrix<float, 0, 1>& leaf : tree.leaf_values) {
        if (static_cast<size_t>(leaf.size()) != coordinates) throw std::runtime_error("shape_predictor leaf of wrong size");
        cascade.leaves.insert(cascade.leaves.end(), leaf.begin(), leaf.end());
      }
    }
    cascade.tree_split_offset.push_back(cascade.split_threshold.size());
    cascades_.push_back(std::move(cascade));
  }
}

Points FlatShapePredictor::Predict(const dlib::cv_image<dlib::bgr_pixel>& image, const dlib::rectangle& box) const {
  dlib::matrix<float, 0, 1> shape = initial_shape_;
  const size_t coordinates = static_cast<size_t>(shape.size());
  std::vector<float> features;
  std::vector<const float*> leaves;
  for (const Cascade& cascade : cascades_) {
    dlib::impl::extract_feature_pixel_values(image, box, shape, initial_shape_, cascade.anchor_index, cascade.anchor_deltas,
                                             features);
    // The features are fixed within a cascade, so every tree's leaf can be chosen first;
    // summing them afterwards (in dlib's tree order, so the result is the same) lets the
    // memory reads of upcoming leaves be prefetched instead of waited for.
    const size_t trees = cascade.tree_leaf_offset.size();
    leaves.resize(trees);
    for (size_t t = 0; t < trees; ++t) {
      // Walk the full binary tree as dlib does: left child 2i+1 when the pixel difference
      // exceeds the threshold, right child 2i+2 otherwise.
      const size_t first = cascade.tree_split_offset[t];
      const size_t splits = cascade.tree_split_offset[t + 1] - first;
      size_t i = 0;
      while (i < splits) {
        const size_t s = first + i;
        i = features[cascade.split_first[s]] - features[cascade.split_second[s]] > cascade.split_threshold[s] ? 2 * i + 1
                                                                                                              : 2 * i + 2;
      }
      leaves[t] = cascade.leaves.data() + cascade.tree_leaf_offset[t] + (i - splits) * coordinates;
    }
    constexpr size_t kPrefetchAhead = 8;
    constexpr size_t kCacheLine = 64 / sizeof(float);
    float* current = &shape(0);
    for (size_t t = 0; t < trees; ++t) {
      if (t + kPrefetchAhead < trees)
        for (size_t k = 0; k < coordinates; k += kCacheLine) __builtin_prefetch(leaves[t + kPrefetchAhead] + k);
      const float* leaf = leaves[t];
      for (size_t k = 0; k < coordinates; ++k) current[k] += leaf[k];
    }
  }
  const dlib::point_transform_affine to_image = dlib::impl::unnormalizing_tform(box);
  Points points(static_cast<Eigen::Index>(coordinates / 2), 2);
  for (Eigen::Index p = 0; p < points.rows(); ++p) {
    const dlib::vector<double, 2> q = to_image(dlib::impl::location(shape, static_cast<unsigned long>(p)));
    points(p, 0) = q.x();
    points(p, 1) = q.y();
  }
  return points;
}

}  // namespace hemiface
