#include "measures/builtin_measures.h"

namespace hemiface {

void RegisterBuiltinMeasures(MeasureRegistry* registry) {
  registry->Add("procrustes",
                "shape asymmetry: reflected right half aligned to the left half (rotation det +1), RMS residual in px "
                "and per inter-ocular distance, per region",
                [](const MeasureConfig& c) { return CreateProcrustesAsymmetry(c.procrustes, c.scheme); });
  registry->Add("texture",
                "texture reflection asymmetry: face warped to a symmetric canonical frame, |left - mirrored right| "
                "grey levels after equalising the halves' means, per region",
                [](const MeasureConfig& c) { return CreateTextureReflection(c.texture, c.scheme); });
  registry->Add("movement",
                "movement of each half of the face from a neutral face (rigid Procrustes), overall movement and "
                "laterality (L-R)/(L+R)",
                [](const MeasureConfig& c) { return CreateMovement(c.movement, c.scheme); });
}

std::vector<ColumnRelation> BuiltinRelations() {
  return {
      {"share_left_moves_more", "share_greater", "movement_left", "movement_right"},
      {"pearson_left_right_movement", "pearson", "movement_left", "movement_right"},
      {"pearson_asymmetry_movement", "pearson", "procrustes_asym", "movement"},
      {"pearson_shape_texture", "pearson", "procrustes_asym", "texture_asym_mean"},
  };
}

}  // namespace hemiface
