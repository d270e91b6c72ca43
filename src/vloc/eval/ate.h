#pragma once

// Absolute trajectory error (ATE), computed as evo_ape computes its APE (evo v1.36):
//   1. associate the estimate with the ground truth by timestamp (eval/association.h);
//   2. optionally align the estimate onto the ground truth (eval/alignment.h, evo's -a / -as);
//   3. per pair k, with Q_k the ground-truth and P_k the aligned estimated world_from_cam:
//        translation error  ||t(P_k) - t(Q_k)||               (evo: translation_part, metres)
//        rotation error     angle(P_k^-1 Q_k) in degrees      (evo: rotation_angle_deg)
//   4. statistics of each (eval/statistics.h).

#include "vloc/eval/alignment.h"
#include "vloc/eval/association.h"
#include "vloc/eval/pose_errors.h"
#include "vloc/geometry/sim3d.h"
#include "vloc/geometry/trajectory.h"
#include "vloc/util/status.h"

namespace vloc {

struct AteOptions {
  AssociationOptions association;
  // evo_ape aligns only when asked; the TUM benchmark's ATE is the SE(3)-aligned one.
  AlignmentType alignment = AlignmentType::kSe3;

  Status Validate() const { return association.Validate(); }
};

struct AteResult : AlignedTrajectories {
  PoseErrors errors;  // one per pair
};

// Errors of equally long, pairwise associated trajectories (no association, no alignment).
// Precondition: same size, not empty (checked).
PoseErrors ComputeAbsoluteErrors(const Trajectory& gt, const Trajectory& est);

// The whole ATE. Fails as AssociateTrajectories and EstimateAlignment do.
Result<AteResult> ComputeAte(const Trajectory& gt, const Trajectory& est,
                             const AteOptions& options = {});

}  // namespace vloc
