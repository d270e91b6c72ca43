#pragma once

// Timestamp association of a ground-truth and an estimated trajectory, reproducing evo's
// (v1.36) `sync.matching_time_indices` and `sync.associate_trajectories` with the nearest-time
// method, so that ATE/RPE pair counts and values agree with evo_ape / evo_rpe:
//   - the trajectory with FEWER poses is the one whose stamps are searched for; with equal counts
//     the estimate is searched for (evo: traj_2, the second argument, is "short" unless it is
//     strictly longer);
//   - for every stamp s of the short trajectory, in order, the long trajectory's index j
//     minimising |(t_long[j] + offset) - s| is taken (the first such j on ties, like np.argmin)
//     and the pair is kept when that difference is <= max_diff_s;
//   - a long-trajectory pose may therefore appear in several pairs (evo does not prevent it).
// The offset is evo's `offset_2`: it is added to the estimate's stamps (t_est + offset matches
// t_gt). Timestamps need not be sorted (an unsorted input is searched exhaustively).

#include <cstddef>
#include <string>
#include <vector>

#include "vloc/geometry/trajectory.h"
#include "vloc/util/status.h"

namespace vloc {

struct AssociationOptions {
  double max_diff_s = 0.01;  // evo's --t_max_diff default
  double offset_s = 0.0;     // evo's --t_offset: added to the estimate's timestamps

  // InvalidArgument unless max_diff_s >= 0 and both values are finite.
  Status Validate() const;
};

// Indices of matched stamps: stamps_1[first[k]] is matched with stamps_2[second[k]].
struct MatchedIndices {
  std::vector<size_t> first;
  std::vector<size_t> second;
};

// evo's matching_time_indices(stamps_1, stamps_2, max_diff, offset_2): for each stamps_1[i] in
// order, the first index j minimising |(stamps_2[j] + offset_2) - stamps_1[i]|, kept when that is
// <= max_diff. O((n1 + n2) log n2) when stamps_2 is sorted, O(n1 n2) otherwise; same result.
MatchedIndices MatchTimeIndices(const std::vector<double>& stamps_1,
                                const std::vector<double>& stamps_2, double max_diff,
                                double offset_2 = 0.0);

// Ground truth and estimate reduced to their associated poses: gt[k] and est[k] form pair k,
// gt_indices[k] / est_indices[k] are their indices in the input trajectories. Pairs are in the
// order of the shorter trajectory.
struct AssociatedTrajectories {
  Trajectory gt;
  Trajectory est;
  std::vector<size_t> gt_indices;
  std::vector<size_t> est_indices;

  size_t size() const { return gt.size(); }
};

// evo's associate_trajectories(traj_ref = gt, traj_est = est, max_diff, offset). Fails with
// InvalidArgument for invalid options or an empty trajectory, and NotFound ("no associated
// pairs ...") when no stamp matches.
Result<AssociatedTrajectories> AssociateTrajectories(const Trajectory& gt, const Trajectory& est,
                                                     const AssociationOptions& options = {});

}  // namespace vloc
