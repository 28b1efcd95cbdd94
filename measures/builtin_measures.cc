#include "measures/builtin_measures.h"

namespace hemiface {

void RegisterBuiltinMeasures(MeasureRegistry* registry) {
  registry->Add("procrustes",
                "shape asymmetry: reflected right half aligned to the left half (rotation det +1), RMS residual in px "
                "and per inter-ocular distance, per region",
                [](const MeasureConfig& c) { return CreateProcrustesAsymmetry(c.procrustes, c.scheme); });
}

}  // namespace hemiface
