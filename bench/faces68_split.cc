#include "bench/faces68_split.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "framework/io/pts_io.h"
#include "framework/training/asymmetric_augment.h"

namespace hemiface::bench {

bool LoadFaces68Split(const std::string& dir, std::vector<Faces68Face>* faces, int max_train, int max_test) {
  if (!std::filesystem::is_directory(dir)) {
    std::cerr << "SKIPPED: " << dir << " is absent (the shared faces68 data)\n";
    return false;
  }
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".pts") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  int counts[2] = {0, 0};  // training, held out
  for (size_t i = 0; i < names.size(); ++i) {
    const bool test = i % 5 == 4;
    if (counts[test] >= (test ? max_test : max_train)) continue;
    ++counts[test];
    faces->push_back({cv::imread(dir + "/" + names[i] + ".jpg", cv::IMREAD_COLOR), ReadPts(dir + "/" + names[i] + ".pts", 68), test, names[i]});
  }
  return true;
}

double Nme(const Points& p, const Points& truth) {
  return (p - truth).rowwise().norm().mean() / (truth.row(36) - truth.row(45)).norm();
}

Faces68Sets SplitSets(const std::vector<Faces68Face>& faces, bool mirror) {
  Faces68Sets sets;
  for (const Faces68Face& f : faces) {
    (f.held_out ? sets.test_images : sets.train_images).push_back(f.image);
    (f.held_out ? sets.test_shapes : sets.train_shapes).push_back(f.shape);
  }
  sets.photos = sets.train_images.size();
  if (mirror)
    for (size_t i = 0; i < sets.photos; ++i) {
      AugmentedFace m = MirroredFace(sets.train_images[i], sets.train_shapes[i], LandmarkScheme::IBug68());
      sets.train_images.push_back(m.image);
      sets.train_shapes.push_back(m.landmarks);
    }
  return sets;
}

}  // namespace hemiface::bench
