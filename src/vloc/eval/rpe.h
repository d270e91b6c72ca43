#pragma once

// Relative pose error (RPE), computed as evo_rpe computes it (evo v1.36, its defaults):
//   1. associate by timestamp (eval/association.h); optionally align (evo_rpe aligns only with
//      -a / -as, so the default here is no alignment);
//   2. choose index pairs (i, j) on the (aligned) ESTIMATE, as evo does without
//      --pairs_from_reference:
//        frames, consecutive:  ids 0, d, 2d, ... and pairs (ids[k], ids[k+1])
//        frames, all pairs:    (i, i + d) for every i with i + d < n
//        metres, consecutive:  walk the path summing ||t_i - t_{i-1}|| from index 0; every index
//                              where the sum reaches >= d is kept (and the sum reset to 0);
//                              pairs are consecutive kept indices (evo's filter_pairs_by_path)
//        metres, all pairs:    for each i, the j > i whose path distance from i is closest to d
//                              (first on ties), kept when within tol = d * rel_delta_tol
//   3. per pair, with Q ground truth and P estimate (world_from_cam):
//        E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j),
//        translation error ||t(E)|| (metres), rotation error angle(R(E)) (degrees).

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "vloc/eval/alignment.h"
#include "vloc/eval/association.h"
#include "vloc/eval/pose_errors.h"
#include "vloc/geometry/sim3d.h"
#include "vloc/geometry/trajectory.h"
#include "vloc/util/status.h"

namespace vloc {

enum class DeltaUnit { kFrames, kMeters };
const char* DeltaUnitName(DeltaUnit unit);  // "frames", "m"
Result<DeltaUnit> ParseDeltaUnitName(const std::string& name);  // also "f", "meters"

struct RpeOptions {
  AssociationOptions association;
  AlignmentType alignment = AlignmentType::kNone;
  double delta = 1.0;  // frames (a positive integer) or metres (>= 0)
  DeltaUnit delta_unit = DeltaUnit::kFrames;
  double rel_delta_tol = 0.1;  // metres, all pairs only: accepted |distance - delta| / delta
  bool all_pairs = false;

  Status Validate() const;
};

using IdPairs = std::vector<std::pair<size_t, size_t>>;

// Pairs (i, j) of a trajectory of `num_poses` poses, by index distance (see the header comment).
// Precondition: delta >= 1.
IdPairs PairsByIndex(size_t num_poses, size_t delta, bool all_pairs);
// Pairs by travelled path length between the positions (see the header comment).
IdPairs PairsByPath(const Trajectory& trajectory, double delta_m, double tol_m, bool all_pairs);

// Errors of the pairs on equally long, associated trajectories. Precondition: same size, valid and
// non-empty pairs (checked).
PoseErrors ComputeRelativeErrors(const Trajectory& gt, const Trajectory& est, const IdPairs& pairs);

struct RpeResult : AlignedTrajectories {
  IdPairs id_pairs;   // indices into pairs.gt / est_aligned
  PoseErrors errors;  // one per id pair
};

// The whole RPE. Fails as AssociateTrajectories and EstimateAlignment do, and with
// InvalidArgument when the delta gives no pair ("try a smaller delta").
Result<RpeResult> ComputeRpe(const Trajectory& gt, const Trajectory& est,
                             const RpeOptions& options = {});

}  // namespace vloc
