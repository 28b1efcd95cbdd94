#include "backends/dlib/flat_shape_predictor.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "framework/util/binary_io.h"

namespace hemiface {
namespace {

// dlib's deserialize sizes a std::vector or matrix by the count in the stream before it reads
// an element, so a corrupt count allocates gigabytes. Every element takes at least one byte,
// so this reader refuses a count beyond the bytes left, and reads the elements with dlib's
// own deserializers (the same format).
// Shapes, leaves and feature offsets are in units of the face box (a trained model's stay
// within a few); far larger finite values overflow dlib's rounding to whole pixels.
bool InRange(float value) { return std::abs(value) <= 1000.0f; }

// The 2 x 2 part of dlib's find_tform_between_shapes(from, to) (Umeyama's similarity, as
// dlib::find_similarity_transform computes it), cast to float as extract_feature_pixel_values
// casts it, without the singular value decomposition: for a 2 x 2 covariance C with det C >= 0
// the rotation is atan2(C10 - C01, C00 + C11) and the sum of the singular values
// |(C00 + C11, C10 - C01)|, so scale times rotation is [p -q; q p] / sigma_from with
// p = C00 + C11, q = C10 - C01. dlib gets it through LAPACK's SVD and two vectors of points
// for each of the 15 cascades a face (about 1% of the tracker's thread); this differs from it
// by double rounding, below what the float result shows (tests/backends/flat_shape_predictor:
// dlib's points exactly, rounded as dlib rounds). The reflected or degenerate case (det C <= 0:
// the shapes mirror each other) and a shape of one point go to dlib.
dlib::matrix<float, 2, 2> SimilarityMatrix(const dlib::matrix<float, 0, 1>& from, const dlib::matrix<float, 0, 1>& to) {
  auto dlibs = [&] { return dlib::matrix_cast<float>(dlib::impl::find_tform_between_shapes(from, to).get_m()); };
  const long points = from.size() / 2;
  if (points < 2) return dlibs();
  double from_x = 0, from_y = 0, to_x = 0, to_y = 0;
  for (long i = 0; i < points; ++i) {
    from_x += from(2 * i);
    from_y += from(2 * i + 1);
    to_x += to(2 * i);
    to_y += to(2 * i + 1);
  }
  from_x /= points;
  from_y /= points;
  to_x /= points;
  to_y /= points;
  double sigma_from = 0, c00 = 0, c01 = 0, c10 = 0, c11 = 0;
  for (long i = 0; i < points; ++i) {
    const double fx = from(2 * i) - from_x, fy = from(2 * i + 1) - from_y;
    const double tx = to(2 * i) - to_x, ty = to(2 * i + 1) - to_y;
    sigma_from += fx * fx + fy * fy;
    c00 += tx * fx;
    c01 += tx * fy;
    c10 += ty * fx;
    c11 += ty * fy;
  }
  if (sigma_from == 0 || c00 * c11 - c01 * c10 <= 0) return dlibs();
  // Every sum over `points` in C and sigma_from: the 1/points factors cancel.
  const double p = (c00 + c11) / sigma_from, q = (c10 - c01) / sigma_from;
  dlib::matrix<float, 2, 2> m;
  m = static_cast<float>(p), static_cast<float>(-q), static_cast<float>(q), static_cast<float>(p);
  return m;
}

// dlib::impl::extract_feature_pixel_values with the transform above, and with the box's
// transform to the image (dlib::impl::unnormalizing_tform, which dlib recomputes for every
// cascade from the box's corners by a pseudo-inverse through LAPACK: 4% of the tracker's
// thread) computed once per face by the caller: the same points, pixels and order.
void ExtractFeaturePixelValues(const dlib::cv_image<dlib::bgr_pixel>& image, const dlib::point_transform_affine& to_image,
                               const dlib::matrix<float, 0, 1>& current_shape, const dlib::matrix<float, 0, 1>& reference_shape,
                               const std::vector<unsigned long>& anchor_index,
                               const std::vector<dlib::vector<float, 2>>& anchor_deltas, std::vector<float>& values) {
  const dlib::matrix<float, 2, 2> tform = SimilarityMatrix(reference_shape, current_shape);
  const dlib::rectangle area = dlib::get_rect(image);
  const dlib::const_image_view<dlib::cv_image<dlib::bgr_pixel>> view(image);
  values.resize(anchor_deltas.size());
  for (size_t i = 0; i < values.size(); ++i) {
    const dlib::point p = to_image(tform * anchor_deltas[i] + dlib::impl::location(current_shape, anchor_index[i]));
    values[i] = area.contains(p) ? dlib::get_pixel_intensity(view[p.y()][p.x()]) : 0;
  }
}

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
      cascade.tree_leaf_offset.push_back(cascade.owned_leaves.size());
      for (const dlib::impl::split_feature& split : tree.splits) {
        if (split.idx1 >= features || split.idx2 >= features) throw std::runtime_error("shape_predictor split out of range");
        cascade.split_first.push_back(static_cast<uint32_t>(split.idx1));
        cascade.split_second.push_back(static_cast<uint32_t>(split.idx2));
        cascade.split_threshold.push_back(split.thresh);
      }
      for (const dlib::matrix<float, 0, 1>& leaf : tree.leaf_values) {
        if (static_cast<size_t>(leaf.size()) != coordinates) throw std::runtime_error("shape_predictor leaf of wrong size");
        cascade.owned_leaves.insert(cascade.owned_leaves.end(), leaf.begin(), leaf.end());
      }
    }
    cascade.tree_split_offset.push_back(cascade.split_threshold.size());
    cascade.leaves = cascade.owned_leaves.data();
    cascade.leaf_floats = cascade.owned_leaves.size();
    cascades_.push_back(std::move(cascade));
  }
  mapped_.reset();
}

namespace {

// The flat form: a fixed header, the initial shape, then per cascade its counts and arrays,
// each array starting at a multiple of 64 bytes (the leaves are read in place, by cache line).
constexpr char kFlatMagic[32] = "hemiface flat shape predictor\n";
constexpr uint32_t kFlatVersion = 1;
constexpr size_t kFlatAlignment = 64;

struct FlatHeader {
  char magic[32];
  uint32_t version, byte_order_mark, coordinates, cascades;
  char source_sha256[64];
};

static_assert(sizeof(dlib::vector<float, 2>) == 2 * sizeof(float), "anchor offsets are stored as two floats");

struct FlatCascadeCounts {
  uint64_t features, splits, trees, leaf_floats;
};

class FlatWriter {
 public:
  template <typename T>
  void Value(const T& value) {
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <typename T>
  void Array(const T* data, size_t count) {
    bytes_.resize((bytes_.size() + kFlatAlignment - 1) / kFlatAlignment * kFlatAlignment, '\0');
    bytes_.append(reinterpret_cast<const char*>(data), count * sizeof(T));
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class FlatReader {
 public:
  FlatReader(const char* data, size_t size) : data_(data), size_(size) {}
  template <typename T>
  T Value() {
    if (size_ - position_ < sizeof(T)) throw std::runtime_error("flat shape predictor truncated");
    T value;
    std::memcpy(&value, data_ + position_, sizeof(T));
    position_ += sizeof(T);
    return value;
  }
  // `count` elements of T in place, after the alignment padding.
  template <typename T>
  const T* Array(uint64_t count) {
    position_ = (position_ + kFlatAlignment - 1) / kFlatAlignment * kFlatAlignment;
    if (position_ > size_ || count > (size_ - position_) / sizeof(T)) throw std::runtime_error("flat shape predictor truncated");
    const T* array = reinterpret_cast<const T*>(data_ + position_);
    position_ += count * sizeof(T);
    return array;
  }
  bool AtEnd() const { return position_ == size_; }

 private:
  const char* data_;
  size_t size_;
  size_t position_ = 0;
};

}  // namespace

std::string FlatShapePredictor::SerializeFlat(const std::string& source_sha256) const {
  if (source_sha256.size() != 64) throw std::runtime_error("flat shape predictor: the source SHA-256 must be 64 hex digits");
  FlatHeader header{};
  std::memcpy(header.magic, kFlatMagic, sizeof(header.magic));
  header.version = kFlatVersion;
  header.byte_order_mark = 0x01020304u;
  header.coordinates = static_cast<uint32_t>(initial_shape_.size());
  header.cascades = static_cast<uint32_t>(cascades_.size());
  std::memcpy(header.source_sha256, source_sha256.data(), 64);
  FlatWriter out;
  out.Value(header);
  out.Array(&initial_shape_(0), header.coordinates);
  for (const Cascade& c : cascades_) {
    std::vector<uint32_t> anchors(c.anchor_index.begin(), c.anchor_index.end());
    std::vector<uint64_t> split_offsets(c.tree_split_offset.begin(), c.tree_split_offset.end());
    std::vector<uint64_t> leaf_offsets(c.tree_leaf_offset.begin(), c.tree_leaf_offset.end());
    const FlatCascadeCounts counts{anchors.size(), c.split_threshold.size(), leaf_offsets.size(), c.leaf_floats};
    out.Array(&counts, 1);
    out.Array(anchors.data(), anchors.size());
    out.Array(c.anchor_deltas.data(), c.anchor_deltas.size());
    out.Array(c.split_first.data(), c.split_first.size());
    out.Array(c.split_second.data(), c.split_second.size());
    out.Array(c.split_threshold.data(), c.split_threshold.size());
    out.Array(split_offsets.data(), split_offsets.size());
    out.Array(leaf_offsets.data(), leaf_offsets.size());
    out.Array(c.leaves, c.leaf_floats);
  }
  return std::move(out.bytes());
}

void FlatShapePredictor::LoadFlat(std::shared_ptr<const MappedFile> file, const std::string& source_sha256) {
  if (!file) throw std::runtime_error("flat shape predictor: no file");
  FlatReader in(file->data(), file->size());
  const auto header = in.Value<FlatHeader>();
  if (std::memcmp(header.magic, kFlatMagic, sizeof(header.magic)) != 0) throw std::runtime_error("not a flat shape predictor");
  if (header.version != kFlatVersion || header.byte_order_mark != 0x01020304u)
    throw std::runtime_error("flat shape predictor of another version or byte order");
  if (std::string(header.source_sha256, 64) != source_sha256)
    throw std::runtime_error("flat shape predictor made from another model");
  if (header.coordinates == 0 || header.coordinates % 2 != 0 || header.coordinates > 100000)
    throw std::runtime_error("flat shape predictor: bad shape size");
  const size_t coordinates = header.coordinates;
  const float* initial = in.Array<float>(coordinates);
  dlib::matrix<float, 0, 1> initial_shape(static_cast<long>(coordinates));
  for (size_t k = 0; k < coordinates; ++k) initial_shape(static_cast<long>(k)) = initial[k];
  std::vector<Cascade> cascades(header.cascades);
  for (Cascade& c : cascades) {
    const auto counts = *in.Array<FlatCascadeCounts>(1);
    const uint32_t* anchors = in.Array<uint32_t>(counts.features);
    const auto* deltas = in.Array<dlib::vector<float, 2>>(counts.features);
    const uint32_t* first = in.Array<uint32_t>(counts.splits);
    const uint32_t* second = in.Array<uint32_t>(counts.splits);
    const float* thresholds = in.Array<float>(counts.splits);
    const uint64_t* split_offsets = in.Array<uint64_t>(counts.trees + 1);
    const uint64_t* leaf_offsets = in.Array<uint64_t>(counts.trees);
    c.leaves = in.Array<float>(counts.leaf_floats);
    c.leaf_floats = counts.leaf_floats;
    c.anchor_index.assign(anchors, anchors + counts.features);
    c.anchor_deltas.assign(deltas, deltas + counts.features);
    c.split_first.assign(first, first + counts.splits);
    c.split_second.assign(second, second + counts.splits);
    c.split_threshold.assign(thresholds, thresholds + counts.splits);
    c.tree_split_offset.assign(split_offsets, split_offsets + counts.trees + 1);
    c.tree_leaf_offset.assign(leaf_offsets, leaf_offsets + counts.trees);
    // What Predict relies on, so that a damaged file cannot make it read out of bounds.
    for (uint32_t a : c.anchor_index)
      if (a >= coordinates / 2) throw std::runtime_error("flat shape predictor anchor out of range");
    for (size_t s = 0; s < counts.splits; ++s)
      if (c.split_first[s] >= counts.features || c.split_second[s] >= counts.features)
        throw std::runtime_error("flat shape predictor split out of range");
    if (c.tree_split_offset.front() != 0 || c.tree_split_offset.back() != counts.splits)
      throw std::runtime_error("flat shape predictor split offsets inconsistent");
    for (size_t t = 0; t < counts.trees; ++t) {
      const uint64_t splits = c.tree_split_offset[t + 1] - c.tree_split_offset[t];
      if (c.tree_split_offset[t + 1] < c.tree_split_offset[t] || c.tree_leaf_offset[t] > counts.leaf_floats ||
          (splits + 1) * coordinates > counts.leaf_floats - c.tree_leaf_offset[t])
        throw std::runtime_error("flat shape predictor tree offsets inconsistent");
    }
  }
  if (!in.AtEnd()) throw std::runtime_error("flat shape predictor has trailing bytes");
  initial_shape_ = initial_shape;
  cascades_ = std::move(cascades);
  mapped_ = std::move(file);
}

Points FlatShapePredictor::Predict(const dlib::cv_image<dlib::bgr_pixel>& image, const dlib::rectangle& box) const {
  dlib::matrix<float, 0, 1> shape = initial_shape_;
  const size_t coordinates = static_cast<size_t>(shape.size());
  std::vector<float> features;
  std::vector<const float*> leaves;
  const dlib::point_transform_affine to_image = dlib::impl::unnormalizing_tform(box);
  for (const Cascade& cascade : cascades_) {
    ExtractFeaturePixelValues(image, to_image, shape, initial_shape_, cascade.anchor_index, cascade.anchor_deltas, features);
    // The features are fixed within a cascade, so every tree's leaf can be chosen first;
    // summing them afterwards (in dlib's tree order, so the result is the same) lets the
    // memory reads of upcoming leaves be prefetched instead of waited for.
    const size_t trees = cascade.tree_leaf_offset.size();
    constexpr size_t kCacheLine = 64 / sizeof(float);
    leaves.resize(trees);
    for (size_t t = 0; t < trees; ++t) {
      // Walk the full binary tree as dlib does: left child 2i+1 when the pixel difference
      // exceeds the threshold, right child 2i+2 otherwise. Written without a branch: which
      // way a split goes is a coin toss to the processor, and its mispredicted branches took
      // about a quarter of the predictor's time (the same leaves either way).
      const size_t first = cascade.tree_split_offset[t];
      const size_t splits = cascade.tree_split_offset[t + 1] - first;
      size_t i = 0;
      while (i < splits) {
        const size_t s = first + i;
        const bool left = features[cascade.split_first[s]] - features[cascade.split_second[s]] > cascade.split_threshold[s];
        i = 2 * i + 2 - static_cast<size_t>(left);
      }
      leaves[t] = cascade.leaves + cascade.tree_leaf_offset[t] + (i - splits) * coordinates;
      // Ask for the leaf now, into the second-level cache (a cascade's 500 leaves, 272 KB,
      // fit there), so that memory fetches it while the next trees are walked; the sum
      // below then mostly finds it there (0.54-0.55 -> 0.50-0.54 ms a face on varied faces).
      for (size_t k = 0; k < coordinates; k += kCacheLine) __builtin_prefetch(leaves[t] + k, 0, 1);
    }
    constexpr size_t kPrefetchAhead = 8;
    float* current = &shape(0);
    for (size_t t = 0; t < trees; ++t) {
      if (t + kPrefetchAhead < trees)
        for (size_t k = 0; k < coordinates; k += kCacheLine) __builtin_prefetch(leaves[t + kPrefetchAhead] + k);
      const float* leaf = leaves[t];
      for (size_t k = 0; k < coordinates; ++k) current[k] += leaf[k];
    }
  }
  Points points(static_cast<Eigen::Index>(coordinates / 2), 2);
  for (Eigen::Index p = 0; p < points.rows(); ++p) {
    const dlib::vector<double, 2> q = to_image(dlib::impl::location(shape, static_cast<unsigned long>(p)));
    points(p, 0) = q.x();
    points(p, 1) = q.y();
  }
  return points;
}

}  // namespace hemiface
