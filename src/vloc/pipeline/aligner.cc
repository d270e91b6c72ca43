#include "vloc/pipeline/aligner.h"

#include <cmath>
#include <utility>

#include <Eigen/Dense>

#include "vloc/map/global_descriptor.h"
#include "vloc/util/timer.h"

namespace vloc::pipeline {

namespace {

constexpr double kDegree = M_PI / 180.0;

// Camera-centre distance and rotation angle between two cam_from_map poses.
std::pair<double, double> PoseDifference(const Rigid3d& a_cam_from_map,
                                         const Rigid3d& b_cam_from_map) {
  const double metres =
      (a_cam_from_map.Inverse().translation - b_cam_from_map.Inverse().translation).norm();
  const double degrees = (a_cam_from_map * b_cam_from_map.Inverse()).RotationAngle() / kDegree;
  return {metres, degrees};
}

}  // namespace

const char* AlignmentStatusName(AlignmentStatus status) {
  switch (status) {
    case AlignmentStatus::kAccepted: return "accepted";
    case AlignmentStatus::kReset: return "reset";
    case AlignmentStatus::kCandidate: return "candidate";
    case AlignmentStatus::kRejected: return "rejected";
    case AlignmentStatus::kFailed: return "failed";
    case AlignmentStatus::kFramePose: return "frame_pose";
  }
  return "unknown";
}

Status AlignerOptions::Validate() const {
  VLOC_RETURN_IF_ERROR(localization.Validate());
  if (!(gate_chi2 > 0)) return InvalidArgument("aligner: gate_chi2 must be > 0");
  if (!(drift_sigma_translation_m > 0) || !(drift_sigma_rotation_deg > 0) ||
      drift_sigma_translation_per_m < 0 || drift_sigma_rotation_deg_per_m < 0) {
    return InvalidArgument("aligner: drift sigmas must be > 0 (per-metre shares >= 0)");
  }
  if (max_failures < 1 || !(max_seconds_unassociated > 0)) {
    return InvalidArgument("aligner: max_failures must be >= 1, max_seconds_unassociated > 0");
  }
  return Status::Ok();
}

Aligner::Aligner(const PriorMap& map, const MapIndex& index, const Camera& camera,
                 FeatureExtractor extract, const AlignerOptions& options)
    : map_(map),
      localizer_(map, index, options.localization),
      camera_(camera),
      extract_(std::move(extract)),
      options_(options),
      gate_(options) {}

double AlignmentGate::GateChi2(const Rigid3d& cam_from_odom,
                               const Rigid3d& measured_odom_from_map,
                               const Rigid3d& reference_odom_from_map,
                               const Eigen::Matrix<double, 6, 6>& covariance,
                               double distance_m) const {
  // Left perturbation of cam_from_map (the covariance's tangent): its translation rows are the
  // camera-centre displacement in the camera frame, its rotation rows the camera's rotation.
  const Rigid3d measured = cam_from_odom * measured_odom_from_map;
  const Rigid3d reference = cam_from_odom * reference_odom_from_map;
  const Vector6d delta = (measured * reference.Inverse()).Log();
  const double sigma_t =
      options_.drift_sigma_translation_m + options_.drift_sigma_translation_per_m * distance_m;
  const double sigma_r = (options_.drift_sigma_rotation_deg +
                          options_.drift_sigma_rotation_deg_per_m * distance_m) *
                         kDegree;
  Eigen::Matrix<double, 6, 6> total = covariance;
  total.diagonal().head<3>().array() += sigma_t * sigma_t;
  total.diagonal().tail<3>().array() += sigma_r * sigma_r;
  return delta.dot(total.ldlt().solve(delta));
}

void AlignmentGate::Seed(const Rigid3d& odom_from_map, double timestamp_s,
                         const Rigid3d& cam_from_odom) {
  estimate_ = odom_from_map;
  ++expected_generation_;
  last_accepted_ = Measurement{odom_from_map, cam_from_odom.Inverse().translation, timestamp_s,
                               Eigen::Matrix<double, 6, 6>::Zero()};
  candidate_.reset();
  pending_.reset();
  failures_ = 0;
}

void AlignmentGate::OdometryRestarted() {
  if (!estimate_) return;  // nothing to distrust yet
  restarted_ = true;
  candidate_.reset();
  pending_.reset();
  failures_ = 0;
}

AlignmentGate::Plan AlignmentGate::Next(double timestamp_s,
                                        const std::optional<Rigid3d>& odom_from_map,
                                        uint64_t generation) const {
  Plan plan;
  // The current estimate: the mapper's, once it holds the gate's last reset.
  std::optional<Rigid3d> current = estimate_;
  if (estimate_ && odom_from_map && generation >= expected_generation_) current = odom_from_map;
  const bool stale =
      failures_ >= options_.max_failures ||
      (last_accepted_ &&
       timestamp_s - last_accepted_->timestamp_s > options_.max_seconds_unassociated);
  // A rejection and then a failure: the odometry may have jumped (tracking resumed off after a
  // fault), so that the estimate no longer predicts; as after a restart, global localization.
  const bool jumped = pending_.has_value() && failures_ >= 2;
  if (current && !stale && (restarted_ || jumped)) {
    // After a restart: the old estimate as the first prediction; once that failed, the
    // restart's guess may be far off, so global localization (or its candidate) at once.
    if (candidate_ || (restarted_ && failures_ == 0)) {
      plan.odom_from_map = candidate_ ? candidate_->odom_from_map : *current;
      plan.from_candidate = true;
    } else {
      plan.global = true;
    }
  } else if (current && !stale) {
    plan.odom_from_map = current;
  } else if (candidate_) {
    plan.odom_from_map = candidate_->odom_from_map;
    plan.from_candidate = true;
  } else {
    plan.global = true;
  }
  return plan;
}

void AlignmentGate::Reset(const Measurement& measurement, const char* why, Decision* decision) {
  estimate_ = measurement.odom_from_map;
  ++expected_generation_;
  ++relocalizations_;
  candidate_.reset();
  pending_.reset();
  last_accepted_ = measurement;
  failures_ = 0;
  restarted_ = false;
  decision->status = AlignmentStatus::kReset;
  decision->reason = why;
  decision->reset_odom_from_map = measurement.odom_from_map;
}

AlignmentGate::Decision AlignmentGate::Decide(const Plan& plan, double timestamp_s,
                                              const Rigid3d& cam_from_odom, bool keyframe,
                                              const ImageLocalizationResult& result) {
  Decision out;
  if (!result.localized) {
    out.status = AlignmentStatus::kFailed;
    out.reason = result.reason;
    if (plan.from_candidate) candidate_.reset();  // not confirmed: start over
    ++failures_;
    return out;
  }
  const Rigid3d implied = cam_from_odom.Inverse() * result.cam_from_map;
  const Eigen::Vector3d centre = cam_from_odom.Inverse().translation;
  const Measurement measurement{implied, centre, timestamp_s, result.covariance};
  if (estimate_) {
    const Rigid3d reference = plan.odom_from_map.value_or(*estimate_);
    const auto [metres, degrees] =
        PoseDifference(result.cam_from_map, cam_from_odom * reference);
    out.correction_m = metres;
    out.correction_deg = degrees;
  }
  if (!keyframe) {
    // A lost frame: its odometry pose is a guess; the pose serves the output only.
    out.status = AlignmentStatus::kFramePose;
    return out;
  }
  auto agrees_with = [&](const Measurement& other) {
    const double distance = (centre - other.centre_in_odom).norm();
    out.chi2 = GateChi2(cam_from_odom, implied, other.odom_from_map,
                        result.covariance + other.covariance, distance);
    return out.chi2 <= options_.gate_chi2;
  };

  if (plan.global || plan.from_candidate) {
    if (candidate_ && agrees_with(*candidate_)) {
      Reset(measurement,
            !estimate_   ? "cold start: confirmed by a second keyframe"
            : restarted_ ? "odometry restarted: confirmed by a second keyframe"
                         : "relocalized: confirmed by a second keyframe",
            &out);
    } else {
      // The first sighting (or one that disagrees with the last): wait for the next keyframe.
      candidate_ = measurement;
      out.status = AlignmentStatus::kCandidate;
      out.reason = "waiting for a second keyframe to confirm";
    }
    return out;
  }

  const double driven = last_accepted_ ? (centre - last_accepted_->centre_in_odom).norm() : 0.0;
  out.chi2 = GateChi2(cam_from_odom, implied, *plan.odom_from_map, result.covariance, driven);
  if (out.chi2 <= options_.gate_chi2) {
    out.status = AlignmentStatus::kAccepted;
    last_accepted_ = measurement;
    pending_.reset();
    failures_ = 0;
    return out;
  }
  const double chi2_current = out.chi2;
  if (pending_ && agrees_with(*pending_)) {
    Reset(measurement, "relocalized: two keyframes in a row disagree with odom_from_map alike",
          &out);
    return out;
  }
  out.chi2 = chi2_current;
  out.status = AlignmentStatus::kRejected;
  char why[160];
  std::snprintf(why, sizeof(why),
                "disagrees with odom_from_map: chi2 %.1f > %.1f (%.2f m; %.1f deg)", chi2_current,
                options_.gate_chi2, out.correction_m, out.correction_deg);
  out.reason = why;
  pending_ = measurement;
  ++rejected_;
  ++failures_;
  return out;
}

tracking::KeyframeAlignment Aligner::Seed(const Rigid3d& odom_from_map, double timestamp_s,
                                          const Rigid3d& cam_from_odom) {
  gate_.Seed(odom_from_map, timestamp_s, cam_from_odom);
  tracking::KeyframeAlignment alignment;
  alignment.reset_odom_from_map = odom_from_map;
  return alignment;
}

tracking::KeyframeAlignment Aligner::MakeAlignment(const AlignerInput& input,
                                                   const FeatureSet& features,
                                                   const ImageLocalizationResult& result) const {
  tracking::KeyframeAlignment alignment;
  alignment.keyframe = input.keyframe;
  alignment.observations.reserve(result.inliers.size());
  for (const MapAssociation& a : result.inliers) {
    const Keypoint& kp = features.keypoints[a.keypoint];
    tracking::PriorMapObservation o;
    o.pixel = Eigen::Vector2d(kp.x, kp.y);
    o.point_in_map = map_.points()[a.point_index].position_in_map;
    o.sigma_px = options_.localization.pixel_sigma_px;
    alignment.observations.push_back(o);
  }
  return alignment;
}

Result<AlignmentOutcome> Aligner::Align(const AlignerInput& input,
                                        const std::optional<Rigid3d>& odom_from_map,
                                        uint64_t generation) {
  AlignmentOutcome out;
  out.frame_index = input.frame_index;
  out.timestamp_s = input.timestamp_s;
  out.keyframe = input.keyframe;
  Stopwatch extraction;
  VLOC_ASSIGN_OR_RETURN(const FeatureSet features, extract_(input.image));
  out.extraction_ms = extraction.ElapsedMs();
  out.keypoints = static_cast<int>(features.size());
  VLOC_RETURN_IF_ERROR(localizer_.CheckInput(camera_, features));

  if (input.odometry_restarts > odometry_restarts_) {
    odometry_restarts_ = input.odometry_restarts;
    gate_.OdometryRestarted();
  }
  const AlignmentGate::Plan plan = gate_.Next(input.timestamp_s, odom_from_map, generation);
  Stopwatch localization;
  ImageLocalizationResult result;
  if (plan.global) {
    out.global = true;
    if (map_.global_descriptor_model().empty()) {
      return InvalidArgument("the map has no global-descriptor vocabulary (format 1.0): rebuild "
                             "it with `vloc map build`, or give --initial-pose");
    }
    result = localizer_.LocalizeGlobal(
        camera_, features,
        ComputeGlobalDescriptor(map_.global_descriptor_model(), features.descriptors,
                                features.descriptor_type));
  } else {
    result = localizer_.LocalizeWithPrediction(camera_, features,
                                               input.cam_from_odom * *plan.odom_from_map);
  }
  out.localization_ms = localization.ElapsedMs();
  out.inliers = result.num_inliers;
  out.visible_points = result.visible_points;
  if (result.localized) out.cam_from_map = result.cam_from_map;
  AlignmentGate::Decision decision =
      gate_.Decide(plan, input.timestamp_s, input.cam_from_odom, input.keyframe.valid(), result);
  out.status = decision.status;
  out.reason = std::move(decision.reason);
  out.chi2 = decision.chi2;
  out.correction_m = decision.correction_m;
  out.correction_deg = decision.correction_deg;
  if (decision.status == AlignmentStatus::kAccepted || decision.status == AlignmentStatus::kReset) {
    out.alignment = MakeAlignment(input, features, result);
    out.alignment->reset_odom_from_map = decision.reset_odom_from_map;
  }
  return out;
}

}  // namespace vloc::pipeline
