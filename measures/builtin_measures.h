#pragma once
// The built-in measures and the registry that selects them at run time.

#include "framework/core/measure.h"
#include "framework/core/registry.h"
#include "framework/geometry/landmark_scheme.h"
#include "measures/movement.h"
#include "measures/procrustes_asymmetry.h"
#include "measures/texture_reflection.h"

namespace hemiface {

// Everything any built-in measure may be configured with.
struct MeasureConfig {
  LandmarkScheme scheme = LandmarkScheme::IBug68();
  ProcrustesAsymmetryOptions procrustes;
  TextureReflectionOptions texture;
  MovementOptions movement;  // its neutral face is resolved by the caller before creation
};

using MeasureRegistry = Registry<Measure, MeasureConfig>;

// One line per implementation.
void RegisterBuiltinMeasures(MeasureRegistry* registry);

// Statistics across measure columns for summary.json, computed on frames where both columns
// have a value: "pearson" (Pearson correlation) or "share_greater" (share of frames where
// column_a > column_b).
struct ColumnRelation {
  std::string name;
  std::string kind;
  std::string column_a, column_b;
};
std::vector<ColumnRelation> BuiltinRelations();

}  // namespace hemiface
