#include "vloc/eval/alignment.h"

#include <optional>
#include <vector>

#include "vloc/geometry/umeyama.h"

namespace vloc {
namespace {

constexpr size_t kMinPairsForAlignment = 3;

}  // namespace

const char* AlignmentTypeName(AlignmentType type) {
  switch (type) {
    case AlignmentType::kNone:
      return "none";
    case AlignmentType::kSe3:
      return "se3";
    case AlignmentType::kSim3:
      return "sim3";
  }
  return "unknown";
}

Result<AlignmentType> ParseAlignmentTypeName(const std::string& name) {
  for (const AlignmentType type : {AlignmentType::kNone, AlignmentType::kSe3, AlignmentType::kSim3}) {
    if (name == AlignmentTypeName(type)) return type;
  }
  return InvalidArgument("unknown alignment '" + name + "' (expected none, se3 or sim3)");
}

Result<Sim3d> EstimateAlignment(const AssociatedTrajectories& pairs, AlignmentType type) {
  if (type == AlignmentType::kNone) return Sim3d::Identity();
  if (pairs.size() < kMinPairsForAlignment) {
    return InvalidArgument(std::string("too few associated pairs for ") + AlignmentTypeName(type) +
                           " alignment: " + std::to_string(pairs.size()) + " (need at least " +
                           std::to_string(kMinPairsForAlignment) + ")");
  }
  std::vector<Eigen::Vector3d> est_positions;
  std::vector<Eigen::Vector3d> gt_positions;
  est_positions.reserve(pairs.size());
  gt_positions.reserve(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    est_positions.push_back(pairs.est[k].world_from_cam.translation);
    gt_positions.push_back(pairs.gt[k].world_from_cam.translation);
  }
  const std::optional<Sim3d> gt_from_est =
      EstimateSim3dUmeyama(est_positions, gt_positions, type == AlignmentType::kSim3);
  if (!gt_from_est) {
    return InvalidArgument(std::string(AlignmentTypeName(type)) + " alignment of " +
                           std::to_string(pairs.size()) +
                           " pairs is degenerate: the positions are coincident or collinear");
  }
  return *gt_from_est;
}

Result<AlignedTrajectories> AssociateAndAlign(const Trajectory& gt, const Trajectory& est,
                                              const AssociationOptions& association,
                                              AlignmentType alignment) {
  AlignedTrajectories aligned;
  VLOC_ASSIGN_OR_RETURN(aligned.pairs, AssociateTrajectories(gt, est, association));
  VLOC_ASSIGN_OR_RETURN(aligned.gt_from_est, EstimateAlignment(aligned.pairs, alignment));
  aligned.est_aligned = ApplyAlignment(aligned.gt_from_est, aligned.pairs.est);
  return aligned;
}

Trajectory ApplyAlignment(const Sim3d& gt_from_est, const Trajectory& est) {
  Trajectory aligned = est;
  for (StampedPose& pose : aligned) {
    pose.world_from_cam = TransformPose(gt_from_est, pose.world_from_cam);
  }
  return aligned;
}

}  // namespace vloc
