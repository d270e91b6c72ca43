#include "vloc/eval/association.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace vloc {
namespace {

// The first index of the minimum of |shifted[j] - stamp| over a non-decreasing `shifted`.
// Left of the first element >= stamp the differences do not increase, right of it they do not
// decrease (rounding is monotone), so the minimum is at that boundary; among equal differences
// on the left the earliest index wins, as np.argmin returns the first minimum.
size_t NearestIndexSorted(const std::vector<double>& shifted, double stamp, double* diff) {
  const size_t right = static_cast<size_t>(
      std::lower_bound(shifted.begin(), shifted.end(), stamp) - shifted.begin());
  const double right_diff =
      right < shifted.size() ? std::abs(shifted[right] - stamp) : INFINITY;
  if (right > 0) {
    const double left_diff = std::abs(shifted[right - 1] - stamp);
    if (left_diff <= right_diff) {
      size_t left = right - 1;
      while (left > 0 && std::abs(shifted[left - 1] - stamp) == left_diff) --left;
      *diff = left_diff;
      return left;
    }
  }
  *diff = right_diff;
  return right;
}

size_t NearestIndexExhaustive(const std::vector<double>& shifted, double stamp, double* diff) {
  size_t best = 0;
  double best_diff = INFINITY;
  for (size_t j = 0; j < shifted.size(); ++j) {
    const double d = std::abs(shifted[j] - stamp);
    if (d < best_diff) {
      best_diff = d;
      best = j;
    }
  }
  *diff = best_diff;
  return best;
}

std::vector<double> Stamps(const Trajectory& trajectory) {
  std::vector<double> stamps;
  stamps.reserve(trajectory.size());
  for (const StampedPose& pose : trajectory) stamps.push_back(pose.timestamp_s);
  return stamps;
}

}  // namespace

Status AssociationOptions::Validate() const {
  if (!std::isfinite(max_diff_s) || max_diff_s < 0.0) {
    return InvalidArgument("association: max time difference must be a finite value >= 0 s");
  }
  if (!std::isfinite(offset_s)) return InvalidArgument("association: time offset must be finite");
  return Status::Ok();
}

MatchedIndices MatchTimeIndices(const std::vector<double>& stamps_1,
                                const std::vector<double>& stamps_2, double max_diff,
                                double offset_2) {
  MatchedIndices matches;
  if (stamps_2.empty()) return matches;
  // evo adds the offset to a copy of stamps_2 first, then subtracts each stamp of stamps_1.
  std::vector<double> shifted(stamps_2.size());
  for (size_t j = 0; j < stamps_2.size(); ++j) shifted[j] = stamps_2[j] + offset_2;
  const bool sorted = std::is_sorted(shifted.begin(), shifted.end());
  for (size_t i = 0; i < stamps_1.size(); ++i) {
    double diff = 0.0;
    const size_t j = sorted ? NearestIndexSorted(shifted, stamps_1[i], &diff)
                            : NearestIndexExhaustive(shifted, stamps_1[i], &diff);
    if (diff <= max_diff) {
      matches.first.push_back(i);
      matches.second.push_back(j);
    }
  }
  return matches;
}

Result<AssociatedTrajectories> AssociateTrajectories(const Trajectory& gt, const Trajectory& est,
                                                     const AssociationOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  if (gt.empty()) return InvalidArgument("association: the ground truth has no poses");
  if (est.empty()) return InvalidArgument("association: the estimate has no poses");

  // evo: traj_1 = reference, traj_2 = estimate; the estimate is the "short" side unless it is
  // strictly longer. The offset applies to the estimate, hence its sign flips when the estimate
  // is the side being searched in.
  const bool est_longer = est.size() > gt.size();
  const Trajectory& short_side = est_longer ? gt : est;
  const Trajectory& long_side = est_longer ? est : gt;
  const MatchedIndices matches =
      MatchTimeIndices(Stamps(short_side), Stamps(long_side), options.max_diff_s,
                       est_longer ? options.offset_s : -options.offset_s);
  if (matches.first.empty()) {
    std::ostringstream message;
    message << "no associated pairs between the ground truth (" << gt.size()
            << " poses) and the estimate (" << est.size() << " poses) within a time difference of "
            << options.max_diff_s << " s (offset " << options.offset_s << " s)";
    return NotFound(message.str());
  }

  AssociatedTrajectories result;
  result.gt_indices = est_longer ? matches.first : matches.second;
  result.est_indices = est_longer ? matches.second : matches.first;
  result.gt.reserve(result.gt_indices.size());
  result.est.reserve(result.est_indices.size());
  for (size_t k = 0; k < result.gt_indices.size(); ++k) {
    result.gt.push_back(gt[result.gt_indices[k]]);
    result.est.push_back(est[result.est_indices[k]]);
  }
  return result;
}

}  // namespace vloc
