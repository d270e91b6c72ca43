#pragma once

// Spatial alignment of an estimated trajectory onto the ground truth before computing errors, as
// evo's `--align` (SE(3)) and `--align --correct_scale` (Sim(3)) do: Umeyama on the positions of
// the associated pairs (all of them), estimate as source, ground truth as destination.

#include <string>

#include "vloc/eval/association.h"
#include "vloc/geometry/sim3d.h"
#include "vloc/geometry/trajectory.h"
#include "vloc/util/status.h"

namespace vloc {

enum class AlignmentType {
  kNone,  // compare in the frames as given
  kSe3,   // rotation and translation (evo -a)
  kSim3,  // rotation, translation and scale (evo -as), for monocular estimates
};

const char* AlignmentTypeName(AlignmentType type);  // "none", "se3", "sim3"
// Accepts the names above; InvalidArgument otherwise.
Result<AlignmentType> ParseAlignmentTypeName(const std::string& name);

// gt_from_est minimising sum_k ||gt_k - gt_from_est * est_k||^2 over the associated positions
// (identity for kNone). InvalidArgument when there are fewer than 3 pairs, or when the positions
// are degenerate (all coincident or collinear), so that the alignment is not unique.
Result<Sim3d> EstimateAlignment(const AssociatedTrajectories& pairs, AlignmentType type);

// Every pose moved into the ground-truth frame: world_from_cam -> gt_from_est * world_from_cam,
// with the scale applied to the camera centre only (geometry's TransformPose).
Trajectory ApplyAlignment(const Sim3d& gt_from_est, const Trajectory& est);

// The common start of ATE and RPE: the estimate associated with the ground truth and aligned onto it.
struct AlignedTrajectories {
  AssociatedTrajectories pairs;  // the associated poses, before alignment
  Sim3d gt_from_est;             // identity when not aligned
  Trajectory est_aligned;        // pairs.est moved by gt_from_est
};

// AssociateTrajectories, then EstimateAlignment and ApplyAlignment; fails as they do.
Result<AlignedTrajectories> AssociateAndAlign(const Trajectory& gt, const Trajectory& est,
                                              const AssociationOptions& association,
                                              AlignmentType alignment);

}  // namespace vloc
