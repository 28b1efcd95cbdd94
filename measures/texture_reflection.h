#pragma once
// Texture reflection asymmetry (the MSc report's "Measure Two").
//
// Per frame: the face is mapped into a canonical frontal frame by a piecewise-affine warp from
// the frame's landmarks to the scheme's mirror-symmetric reference shape (so the symmetry axis
// is the canvas's vertical centre line and no cropping is guessed), converted to grey, and each
// pixel of the subject's left half is compared with its mirror partner on the right half after
// the two halves' mean intensities are equalised (each half's mean is subtracted: the report's
// guard against light from one side).
//
// Columns (grey levels, 0-255):
//   texture_asym_mean      mean |(L - mean L) - (R - mean R)| over the mirror pixel pairs
//   texture_asym_median    median of the same
//   texture_asym_<r>       mean over the pixels of region r (each pixel belongs to the
//                          region of its nearest reference landmark)
// Frames with success = 0 or without an image give no value.

#include <memory>

#include "framework/landmark_scheme.h"
#include "framework/measure.h"

namespace hemiface {

struct TextureReflectionOptions {
  // Canonical frame resolution: pixels per inter-ocular distance (canvas 2x this square).
  int pixels_per_iod = 64;
  // Subtract each half's mean intensity before comparing.
  bool equalise_halves = true;

  bool Check(std::string* error) const;
};

// Throws Error(kUsage) if options fail Check or the scheme has no reference shape or its
// reference shape is not mirror-symmetric.
std::unique_ptr<Measure> CreateTextureReflection(const TextureReflectionOptions& options, const LandmarkScheme& scheme);

}  // namespace hemiface
