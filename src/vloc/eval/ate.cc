#include "vloc/eval/ate.h"

#include <cmath>

namespace vloc {

PoseErrors ComputeAbsoluteErrors(const Trajectory& gt, const Trajectory& est) {
  VLOC_CHECK(gt.size() == est.size() && !gt.empty())
      << "absolute errors need equally long, non-empty trajectories: " << gt.size() << " vs "
      << est.size();
  PoseErrors errors;
  errors.timestamps_s.reserve(gt.size());
  errors.translation_m.reserve(gt.size());
  errors.rotation_deg.reserve(gt.size());
  for (size_t k = 0; k < gt.size(); ++k) {
    const Rigid3d& gt_world_from_cam = gt[k].world_from_cam;
    const Rigid3d& est_world_from_cam = est[k].world_from_cam;
    errors.timestamps_s.push_back(est[k].timestamp_s);
    errors.translation_m.push_back(
        (est_world_from_cam.translation - gt_world_from_cam.translation).norm());
    // evo's ape_base: relative_se3(x_t, x_t_star) = est^-1 * gt.
    const Eigen::Quaterniond error_rotation =
        est_world_from_cam.rotation.conjugate() * gt_world_from_cam.rotation;
    errors.rotation_deg.push_back(Rigid3d(error_rotation, Eigen::Vector3d::Zero()).RotationAngle() *
                                  (180.0 / M_PI));
  }
  errors.Summarize();
  return errors;
}

Result<AteResult> ComputeAte(const Trajectory& gt, const Trajectory& est,
                             const AteOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  AteResult result;
  VLOC_ASSIGN_OR_RETURN(static_cast<AlignedTrajectories&>(result),
                        AssociateAndAlign(gt, est, options.association, options.alignment));
  result.errors = ComputeAbsoluteErrors(result.pairs.gt, result.est_aligned);
  return result;
}

}  // namespace vloc
