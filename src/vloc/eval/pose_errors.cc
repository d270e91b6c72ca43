#include "vloc/eval/pose_errors.h"

namespace vloc {

const char* PoseRelationName(PoseRelation relation) {
  return relation == PoseRelation::kTranslation ? "trans" : "rot";
}

Result<PoseRelation> ParsePoseRelationName(const std::string& name) {
  if (name == "trans" || name == "translation") return PoseRelation::kTranslation;
  if (name == "rot" || name == "rotation") return PoseRelation::kRotation;
  return InvalidArgument("unknown pose relation '" + name + "' (expected trans or rot)");
}

void PoseErrors::Summarize() {
  translation_stats = ComputeErrorStatistics(translation_m);
  rotation_stats = ComputeErrorStatistics(rotation_deg);
}

}  // namespace vloc
