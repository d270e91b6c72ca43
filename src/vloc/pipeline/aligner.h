#pragma once

// The localizer's Aligner (DESIGN.md, "Aligner" and "Global localization"; paper Sec. III-C): it
// places selected keyframes of the ORB odometry in the prior map and decides what the local
// mapper may use. A plain single-threaded class: the pipeline runs it on its own thread, a test
// calls it directly.
//
// Per keyframe: the learned extractor runs on the image; then, by state,
//   - not localized (start, or after max_failures failed or rejected alignments, or
//     max_seconds_unassociated without an accepted one): global localization (retrieval, PnP,
//     ImageLocalizer::LocalizeGlobal). An accepted global pose is only a candidate
//     odom_from_map = odom_from_cam * cam_from_map: the next keyframe, localized with the
//     candidate as its prediction, must agree with it (a second keyframe of the sequence
//     confirms it). Then odom_from_map is reset to the newer one: "reset".
//   - localized: the prediction cam_from_map = cam_from_odom * odom_from_map (the mapper's
//     current estimate), ImageLocalizer::LocalizeWithPrediction, then the gate.
// The gate: the implied odom_from_map is compared with the current one by the chi-square of
// their difference (the pose covariance of the localization plus a drift allowance that grows
// with the distance driven since the last accepted alignment), 6 degrees of freedom. Within it:
// "accepted", the 2D-3D inliers go to the mapper. Beyond it: "rejected" and logged, unless the
// previous rejected one agrees with this one (two keyframes in a row see the same other
// odom_from_map: the estimate was wrong, not the association): then "reset". One wrong
// association therefore never reaches the BA.
//
// Frames tracked while ORB tracking is lost (keyframe invalid) are localized the same way for
// the output only ("frame_pose"); their associations reach no BA.
//
// When the odometry restarts (a new local map after a tracking loss, begun at a guessed pose),
// odom_from_map no longer holds for what follows: the next keyframe is localized from the
// current estimate as a prediction, but only as a candidate, which the keyframe after must
// confirm (then "reset", as a cold start); the gate would reject the honest correction. When
// that localization fails, the restart's guess was far off: global localization at once. The
// same after a rejection followed by a failure (tracking resumed off after a fault, so that the
// estimate no longer predicts).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vloc/camera/camera.h"
#include "vloc/features/types.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/localization/image_localizer.h"
#include "vloc/map/map_index.h"
#include "vloc/map/prior_map.h"
#include "vloc/tracking/ids.h"
#include "vloc/tracking/local_mapper.h"
#include "vloc/util/status.h"

namespace vloc::pipeline {

using FeatureExtractor = std::function<Result<FeatureSet>(const cv::Mat& image)>;

struct AlignerOptions {
  ImageLocalizationOptions localization;
  // Gate: chi-square bound of 6 degrees of freedom (99.9 %: 22.46).
  double gate_chi2 = 22.46;
  // Drift allowance of the gate, standard deviations: a base plus a share of the distance
  // driven since the last accepted alignment (the odometry drifts 0.5 % on the test world).
  double drift_sigma_translation_m = 0.15;
  double drift_sigma_translation_per_m = 0.03;
  double drift_sigma_rotation_deg = 1.5;
  double drift_sigma_rotation_deg_per_m = 0.1;
  // Back to global localization after this many failed or rejected alignments in a row, or this
  // long without an accepted one.
  int max_failures = 6;
  double max_seconds_unassociated = 10.0;
  Status Validate() const;
};

struct AlignerInput {
  size_t frame_index = 0;
  double timestamp_s = 0.0;
  tracking::KeyframeId keyframe;  // invalid: a frame while ORB tracking is lost
  Rigid3d cam_from_odom;          // as tracked (lost: the tracker's extrapolation)
  cv::Mat image;                  // left / colour image of the tracking camera
  int odometry_restarts = 0;      // new local maps after losses so far (none: 0)
};

enum class AlignmentStatus {
  kAccepted,   // associations for the mapper
  kReset,      // odom_from_map set anew (cold start confirmed, relocalization), with associations
  kCandidate,  // a global localization waiting for the next keyframe to confirm it
  kRejected,   // localized, but disagrees with the current odom_from_map
  kFailed,     // not localized
  kFramePose,  // a lost frame localized for the output
};
const char* AlignmentStatusName(AlignmentStatus status);

struct AlignmentOutcome {
  size_t frame_index = 0;
  double timestamp_s = 0.0;
  tracking::KeyframeId keyframe;
  AlignmentStatus status = AlignmentStatus::kFailed;
  bool global = false;       // global localization (no prediction)
  std::string reason;        // failed / rejected: why
  std::optional<Rigid3d> cam_from_map;  // the localized pose (also when rejected)
  int keypoints = 0;
  int inliers = 0;
  int visible_points = 0;
  double chi2 = 0.0;          // of the gate (0 when not gated)
  double correction_m = 0.0;  // implied against current odom_from_map: camera-centre distance
  double correction_deg = 0.0;
  double extraction_ms = 0.0;
  double localization_ms = 0.0;
  // What the mapper gets (accepted and reset).
  std::optional<tracking::KeyframeAlignment> alignment;
};

// The Aligner's decisions (the state machine above), apart from extraction and matching so that
// a test can plant localizations: which localization the next item needs, and what a
// localization means for odom_from_map.
class AlignmentGate {
 public:
  explicit AlignmentGate(const AlignerOptions& options) : options_(options) {}

  struct Plan {
    bool global = false;                   // global localization, no prediction
    std::optional<Rigid3d> odom_from_map;  // else: predict cam_from_map from this
    bool from_candidate = false;           // the prediction is an unconfirmed candidate
  };
  // `odom_from_map` and `generation` are the mapper's current estimate (LocalMapSnapshot).
  Plan Next(double timestamp_s, const std::optional<Rigid3d>& odom_from_map,
            uint64_t generation) const;

  struct Decision {
    AlignmentStatus status = AlignmentStatus::kFailed;
    std::string reason;
    double chi2 = 0.0;
    double correction_m = 0.0;
    double correction_deg = 0.0;
    std::optional<Rigid3d> reset_odom_from_map;  // kReset: the new value
  };
  // `keyframe`: false for a frame tracked while ORB is lost (its cam_from_odom is a guess).
  Decision Decide(const Plan& plan, double timestamp_s, const Rigid3d& cam_from_odom,
                  bool keyframe, const ImageLocalizationResult& result);

  // Starts localized at `odom_from_map` (see Aligner::Seed).
  void Seed(const Rigid3d& odom_from_map, double timestamp_s, const Rigid3d& cam_from_odom);
  // The odometry restarted at a guessed pose: the estimate is only a prediction until two
  // keyframes confirm a new one (header comment).
  void OdometryRestarted();

  bool localized() const { return estimate_.has_value(); }
  int rejected() const { return rejected_; }
  int relocalizations() const { return relocalizations_; }

 private:
  struct Measurement {
    Rigid3d odom_from_map;
    Eigen::Vector3d centre_in_odom;
    double timestamp_s = 0.0;
    Eigen::Matrix<double, 6, 6> covariance;
  };
  // Chi-square of the difference between two odom_from_map estimates seen from the keyframe at
  // `cam_from_odom`, with the localization covariance and the drift allowance over `distance_m`.
  double GateChi2(const Rigid3d& cam_from_odom, const Rigid3d& measured_odom_from_map,
                  const Rigid3d& reference_odom_from_map,
                  const Eigen::Matrix<double, 6, 6>& covariance, double distance_m) const;
  void Reset(const Measurement& measurement, const char* why, Decision* decision);

  AlignerOptions options_;
  std::optional<Rigid3d> estimate_;         // the gate's own value after its last reset
  uint64_t expected_generation_ = 0;        // the mapper's generation once it took that reset
  std::optional<Measurement> candidate_;    // unconfirmed global localization
  std::optional<Measurement> pending_;      // last rejected measurement
  std::optional<Measurement> last_accepted_;
  bool restarted_ = false;  // OdometryRestarted, not yet confirmed
  int failures_ = 0;
  int rejected_ = 0;
  int relocalizations_ = 0;
};

class Aligner {
 public:
  // `map` and `index` must outlive the aligner; `camera` is the tracking camera (pinhole).
  Aligner(const PriorMap& map, const MapIndex& index, const Camera& camera,
          FeatureExtractor extract, const AlignerOptions& options);

  // Aligns one keyframe (or lost frame). `odom_from_map` and `generation` are the mapper's
  // current estimate (LocalMapSnapshot): the aligner uses its own newer value until the mapper
  // has taken its last reset. Errors only when the extractor fails or its features do not fit
  // the map.
  Result<AlignmentOutcome> Align(const AlignerInput& input,
                                 const std::optional<Rigid3d>& odom_from_map, uint64_t generation);

  // Starts localized at `odom_from_map` (a pose given by hand, at `timestamp_s` with the camera
  // at `cam_from_odom`): returns the reset to hand the mapper.
  tracking::KeyframeAlignment Seed(const Rigid3d& odom_from_map, double timestamp_s,
                                   const Rigid3d& cam_from_odom);

  bool localized() const { return gate_.localized(); }
  int rejected() const { return gate_.rejected(); }
  int relocalizations() const { return gate_.relocalizations(); }

 private:
  tracking::KeyframeAlignment MakeAlignment(const AlignerInput& input,
                                            const FeatureSet& features,
                                            const ImageLocalizationResult& result) const;

  const PriorMap& map_;
  ImageLocalizer localizer_;
  Camera camera_;
  FeatureExtractor extract_;
  AlignerOptions options_;
  AlignmentGate gate_;
  int odometry_restarts_ = 0;  // the last AlignerInput::odometry_restarts seen
};

}  // namespace vloc::pipeline
