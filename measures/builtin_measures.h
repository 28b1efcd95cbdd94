#pragma once
// The built-in measures and the registry that selects them at run time.

#include "framework/landmark_scheme.h"
#include "framework/measure.h"
#include "framework/registry.h"
#include "measures/procrustes_asymmetry.h"

namespace hemiface {

// Everything any built-in measure may be configured with.
struct MeasureConfig {
  LandmarkScheme scheme = LandmarkScheme::IBug68();
  ProcrustesAsymmetryOptions procrustes;
};

using MeasureRegistry = Registry<Measure, MeasureConfig>;

// One line per implementation.
void RegisterBuiltinMeasures(MeasureRegistry* registry);

}  // namespace hemiface
