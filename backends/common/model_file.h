#pragma once
// Pieces shared by the user-trained models' files (AAM, ASM): opening the file, and the
// detector's box relation stored with the model.

#include <cmath>
#include <fstream>
#include <string>

#include "backends/common/face_crop.h"
#include "backends/common/face_detector.h"
#include "framework/util/binary_io.h"
#include "framework/util/errors.h"

namespace hemiface {

// `kind` names the file in the error ("AAM model"): Error(kOutput) / Error(kModel).
inline std::ofstream OpenModelForWriting(const std::string& path, const std::string& kind) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(ErrorKind::kOutput, "cannot write " + kind + " '" + path + "'");
  return out;
}

inline std::ifstream OpenModelForReading(const std::string& path, const std::string& kind) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kModel, "cannot read " + kind + " '" + path + "'");
  return in;
}

inline void WriteBoxRelation(BinaryWriter* writer, const FaceBoxRelation& relation) {
  writer->Value<double>(relation.dx);
  writer->Value<double>(relation.dy);
  writer->Value<double>(relation.side);
  writer->Value<int32_t>(relation.faces);
}

// Fails (Error(kModel)) on a non-positive side or non-finite offsets.
inline FaceBoxRelation ReadBoxRelation(BinaryReader* reader) {
  FaceBoxRelation relation;
  relation.dx = reader->Value<double>("box relation");
  relation.dy = reader->Value<double>("box relation");
  relation.side = reader->Value<double>("box relation");
  relation.faces = reader->Value<int32_t>("box relation");
  if (!(relation.side > 0) || !std::isfinite(relation.dx) || !std::isfinite(relation.dy)) reader->Fail("bad box relation");
  return relation;
}

// A loaded model's crop pyramid; fails (Error(kModel)) when level 0 is wider than any face
// model needs (reference size <= 200 px puts a face in about 1,000 px), as a corrupt mean
// shape would make it, so that the crop's buffers are never gigabytes.
inline void CheckCropLayout(const BinaryReader& reader, const FaceCropLayout& layout) {
  constexpr int kMaxCropSide = 4096;
  if (layout.size(0).width > kMaxCropSide)
    reader.Fail("face crop of " + std::to_string(layout.size(0).width) + " px (at most " + std::to_string(kMaxCropSide) +
                "); bad mean shape");
}

}  // namespace hemiface
