#include "vloc/eval/rpe.h"

#include <cmath>
#include <sstream>

namespace vloc {

const char* DeltaUnitName(DeltaUnit unit) { return unit == DeltaUnit::kFrames ? "frames" : "m"; }

Result<DeltaUnit> ParseDeltaUnitName(const std::string& name) {
  if (name == "frames" || name == "f") return DeltaUnit::kFrames;
  if (name == "m" || name == "meters") return DeltaUnit::kMeters;
  return InvalidArgument("unknown delta unit '" + name + "' (expected frames or m)");
}

Status RpeOptions::Validate() const {
  VLOC_RETURN_IF_ERROR(association.Validate());
  if (delta_unit == DeltaUnit::kFrames) {
    if (!(delta >= 1.0) || delta != std::floor(delta) || delta > 1e9) {
      return InvalidArgument("rpe: a delta in frames must be a positive integer");
    }
  } else if (!std::isfinite(delta) || delta < 0.0) {
    return InvalidArgument("rpe: a delta in metres must be a finite value >= 0");
  }
  if (!std::isfinite(rel_delta_tol) || rel_delta_tol < 0.0) {
    return InvalidArgument("rpe: the relative delta tolerance must be >= 0");
  }
  return Status::Ok();
}

IdPairs PairsByIndex(size_t num_poses, size_t delta, bool all_pairs) {
  VLOC_CHECK(delta >= 1) << "delta in frames must be >= 1";
  IdPairs pairs;
  if (all_pairs) {
    for (size_t i = 0; i + delta < num_poses; ++i) pairs.emplace_back(i, i + delta);
  } else {
    for (size_t i = 0; i + delta < num_poses; i += delta) pairs.emplace_back(i, i + delta);
  }
  return pairs;
}

IdPairs PairsByPath(const Trajectory& trajectory, double delta_m, double tol_m, bool all_pairs) {
  IdPairs pairs;
  const size_t n = trajectory.size();
  if (n == 0) return pairs;
  if (all_pairs) {
    // Accumulated path length from the first pose, as evo's geometry.accumulated_distances.
    std::vector<double> distances(n, 0.0);
    for (size_t i = 1; i < n; ++i) {
      distances[i] = distances[i - 1] + (trajectory[i].world_from_cam.translation -
                                         trajectory[i - 1].world_from_cam.translation)
                                            .norm();
    }
    for (size_t i = 0; i + 1 < n; ++i) {
      size_t best = i + 1;
      double best_diff = INFINITY;
      for (size_t j = i + 1; j < n; ++j) {
        const double diff = std::abs((distances[j] - distances[i]) - delta_m);
        if (diff < best_diff) {
          best_diff = diff;
          best = j;
        }
      }
      if (best_diff <= tol_m) pairs.emplace_back(i, best);
    }
    return pairs;
  }
  std::vector<size_t> ids;
  double current_path = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      current_path += (trajectory[i].world_from_cam.translation -
                       trajectory[i - 1].world_from_cam.translation)
                          .norm();
    }
    if (current_path >= delta_m) {
      ids.push_back(i);
      current_path = 0.0;
    }
  }
  for (size_t k = 0; k + 1 < ids.size(); ++k) pairs.emplace_back(ids[k], ids[k + 1]);
  return pairs;
}

PoseErrors ComputeRelativeErrors(const Trajectory& gt, const Trajectory& est,
                                 const IdPairs& pairs) {
  VLOC_CHECK(gt.size() == est.size() && !pairs.empty())
      << "relative errors need equally long trajectories and pairs";
  PoseErrors errors;
  errors.timestamps_s.reserve(pairs.size());
  errors.translation_m.reserve(pairs.size());
  errors.rotation_deg.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    VLOC_CHECK(i < gt.size() && j < gt.size()) << "pair index out of range";
    const Rigid3d gt_i_from_j = gt[i].world_from_cam.Inverse() * gt[j].world_from_cam;
    const Rigid3d est_i_from_j = est[i].world_from_cam.Inverse() * est[j].world_from_cam;
    const Rigid3d error = gt_i_from_j.Inverse() * est_i_from_j;
    errors.timestamps_s.push_back(est[j].timestamp_s);
    errors.translation_m.push_back(error.translation.norm());
    errors.rotation_deg.push_back(error.RotationAngle() * (180.0 / M_PI));
  }
  errors.Summarize();
  return errors;
}

Result<RpeResult> ComputeRpe(const Trajectory& gt, const Trajectory& est,
                             const RpeOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  RpeResult result;
  VLOC_ASSIGN_OR_RETURN(static_cast<AlignedTrajectories&>(result),
                        AssociateAndAlign(gt, est, options.association, options.alignment));
  result.id_pairs =
      options.delta_unit == DeltaUnit::kFrames
          ? PairsByIndex(result.est_aligned.size(), static_cast<size_t>(options.delta),
                         options.all_pairs)
          : PairsByPath(result.est_aligned, options.delta, options.delta * options.rel_delta_tol,
                        options.all_pairs);
  if (result.id_pairs.empty()) {
    std::ostringstream message;
    message << "rpe: delta " << options.delta << " " << DeltaUnitName(options.delta_unit)
            << " gives no pose pair among " << result.pairs.size()
            << " associated poses; try a smaller delta";
    return InvalidArgument(message.str());
  }
  result.errors = ComputeRelativeErrors(result.pairs.gt, result.est_aligned, result.id_pairs);
  return result;
}

}  // namespace vloc
