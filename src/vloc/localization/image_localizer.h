#pragma once

// Localization of one image (or keyframe) in the prior map (paper Sec. III-C; DESIGN.md,
// "Aligner" and "Global localization"). Two entry points over the same steps:
//
// With a pose prediction (the localizer's case, LocalizeWithPrediction):
//   1. the map points visible from the predicted pose (MapIndex::PointsVisibleFrom: nearby
//      keyframes and their covisible ones, viewing-angle and distance filters) are projected and
//      matched by descriptor within `prediction_radius_px`, a radius that covers the prediction's
//      uncertainty;
//   2. those candidates give a pose by PnP with RANSAC (OpenCV's USAC, pnp_ransac.h), unless the
//      prediction is trusted (`ransac_on_prediction` off); if PnP finds none, the prediction is
//      refined as it is;
//   3. refinement rounds: the visible points are projected from the pose and matched within
//      `refine_radius_px` (no ratio test by default: the radius is small and the robust solve
//      rejects what does not fit), the pose is optimised against them (optim::RefinePose,
//      robust, the same pose-only solve as tracking), until the inlier set stops growing
//      (`max_refinement_rounds`); accepted with `min_inliers`.
// Without a prediction (cold start, after loss; LocalizeGlobal):
//   1. the top `retrieval_k` map keyframes by global descriptor (MapIndex::Retrieve with the
//      map's own vocabulary, map/global_descriptor.h);
//   2. for each, the query's descriptors are matched (mutual nearest neighbour and ratio) to the
//      points of that keyframe and its `covisible_per_retrieved` covisible ones (one distance
//      product for all of them, place_matcher.h), and PnP with RANSAC gives a hypothesis;
//   3. hypotheses that agree in pose (`agreement_*`) form a place;
//   4. the `places_refined` strongest places go through the refinement rounds above, against
//      every map point visible from them; the place with the most inliers is accepted when it has
//      at least `min_inliers`, is confirmed (two retrieved keyframes' hypotheses agree, or it has
//      `min_inliers_unconfirmed` alone), and has `uniqueness_ratio` times the inliers of the next
//      place. The last test is what refuses a repetitive scene: the test world's garage looks
//      alike from its opposite side, and there both places gather inliers.
// Anything else is "not localized" with the reason, never a guessed pose.
//
// Frames: cam_from_map maps map points into the query camera. Keypoints are pixels of `camera`
// (any model): map points are projected through the camera model for matching, and the pose is
// solved on keypoints undistorted to the camera's pinhole part. Deterministic for fixed inputs
// (RANSAC is seeded). Not thread-safe per instance; the map and index are only read.

#include <Eigen/Core>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "vloc/camera/camera.h"
#include "vloc/features/types.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/localization/pnp_ransac.h"
#include "vloc/map/map_index.h"
#include "vloc/map/prior_map.h"
#include "vloc/optim/pose_refinement.h"
#include "vloc/util/status.h"

namespace vloc {

class PlaceMatcher;

struct ImageLocalizationOptions {
  VisibilityOptions visibility;
  // Matching by projection: descriptor ratio test among the candidates, largest L2 (learned,
  // L2-normalised descriptors) or Hamming (ORB) distance.
  float ratio = 0.9F;
  float max_float_distance = 1.1F;
  float max_binary_distance = 80.0F;
  double prediction_radius_px = 80.0;  // first matching, around the predicted projections
  bool ransac_on_prediction = true;    // PnP on the first matches (prediction 1 m / 5 deg off)
  double refine_radius_px = 8.0;       // matching again from a refined pose
  float refine_ratio = 1.0F;           // ratio test of that matching
  int max_refinement_rounds = 4;
  optim::PoseRefinementOptions refinement;
  PnpRansacOptions ransac;
  // Global localization.
  size_t retrieval_k = 20;
  size_t covisible_per_retrieved = 2;
  // Hypotheses come from this many of the query's strongest keypoints (0: all); the
  // refinement matches all of them.
  size_t hypothesis_keypoints = 0;
  // Of the hypotheses: 300 iterations (night, colmap-loose test map: 97.5 % localized as with 1000,
  // PnP time 124 -> 88 ms on a loaded machine).
  PnpRansacOptions global_ransac = {6.0, 0.999, 300, 12, 0};
  float global_ratio = 0.9F;
  double agreement_translation_m = 1.0;
  double agreement_rotation_deg = 10.0;
  int min_inliers = 50;  // after refinement, to accept a pose
  // Global: the confirmed place's refined inliers must exceed this many times those of the best
  // other place, else the image is ambiguous (a repetitive scene) and refused.
  double uniqueness_ratio = 1.5;
  size_t places_refined = 3;  // strongest places refined before choosing
  // A place that only one retrieved keyframe's PnP supports is accepted with this many inliers.
  int min_inliers_unconfirmed = 80;
  double pixel_sigma_px = 1.0;
  Status Validate() const;
};

// One query keypoint associated with one map point (an inlier of the final pose).
struct MapAssociation {
  int keypoint = -1;     // index into the query's keypoints
  int point_index = -1;  // index into map.points()
};

struct LocalizationTimings {
  double retrieval_ms = 0.0;
  double matching_ms = 0.0;
  double pnp_ms = 0.0;
  double refinement_ms = 0.0;
  double total_ms = 0.0;
};

struct ImageLocalizationResult {
  bool localized = false;
  std::string reason;  // why not, when not localized
  Rigid3d cam_from_map;
  int num_inliers = 0;
  std::vector<MapAssociation> inliers;
  // Covariance of the pose under pixel_sigma_px, in the tangent of a left perturbation
  // cam_from_map <- Exp(delta) * cam_from_map, delta = [rho (translation); phi (rotation)].
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  int retrieval_rank = -1;        // global: rank (0-based) of the retrieved keyframe used
  int confirming_rank = -1;       // global: rank of the keyframe whose hypothesis agreed
  int hypotheses = 0;             // global: PnP hypotheses tried
  int refinement_rounds = 0;
  int visible_points = 0;         // map points projected into the image at the last matching
  int rival_inliers = 0;          // global: refined inliers of the best other place (0: none)
  LocalizationTimings timings;
};

class ImageLocalizer {
 public:
  // `map` and `index` (built on that map) must outlive the localizer.
  ImageLocalizer(const PriorMap& map, const MapIndex& index, ImageLocalizationOptions options);

  // Checks the options, the camera and the features against the map (descriptor type and
  // width). InvalidArgument naming the problem.
  Status CheckInput(const Camera& camera, const FeatureSet& features) const;

  ImageLocalizationResult LocalizeWithPrediction(const Camera& camera, const FeatureSet& features,
                                                 const Rigid3d& predicted_cam_from_map) const;

  // `global_descriptor`: the query's, computed with the map's model (ComputeGlobalDescriptor).
  ImageLocalizationResult LocalizeGlobal(const Camera& camera, const FeatureSet& features,
                                         const std::vector<float>& global_descriptor) const;

  const ImageLocalizationOptions& options() const { return options_; }

 private:
  struct Query;
  struct Hypothesis {
    Rigid3d cam_from_map;
    std::vector<MapAssociation> inliers;
    int rank = -1;  // of the retrieved keyframe it came from
  };
  // Hypotheses that agree in pose; members[0] has the most inliers.
  struct Place {
    std::vector<const Hypothesis*> members;
    size_t total_inliers = 0;
    const Hypothesis& best() const { return *members.front(); }
  };
  // The points of `keyframe` and its covisible keyframes (indices into map.points(), sorted).
  std::vector<int> PlacePoints(MapKeyframeId keyframe) const;
  // The query matched to those points, then PnP.
  // `matcher_keypoints`: the query keypoint of each of the matcher's descriptor rows.
  std::optional<Hypothesis> HypothesisFromPlace(const Query& query, const PlaceMatcher& matcher,
                                                const std::vector<int>& matcher_keypoints,
                                                const std::vector<int>& points,
                                                LocalizationTimings* timings) const;
  // Places, most total inliers first.
  std::vector<Place> GroupHypotheses(const std::vector<Hypothesis>& hypotheses) const;
  Query PrepareQuery(const Camera& camera, const FeatureSet& features) const;
  // PnP with RANSAC on candidate associations: the pose and the inlier associations.
  std::optional<std::pair<Rigid3d, std::vector<MapAssociation>>> SolvePnp(
      const Query& query, const std::vector<MapAssociation>& candidates,
      const PnpRansacOptions& ransac) const;
  // Points visible from the pose, projected and matched within radius_px with this ratio test;
  // the number projected into *num_projected when given.
  std::vector<MapAssociation> MatchVisible(const Query& query, const Rigid3d& cam_from_map,
                                           double radius_px, float ratio,
                                           int* num_projected = nullptr) const;
  // The associations as pose-refinement correspondences (pinhole pixels, pixel_sigma_px).
  std::vector<optim::PoseCorrespondence> Correspondences(
      const Query& query, const std::vector<MapAssociation>& associations) const;
  // The options' largest descriptor distance for the map's descriptor type.
  float MaxDescriptorDistance() const;
  void Refine(const Query& query, Rigid3d cam_from_map, std::vector<MapAssociation> seed,
              ImageLocalizationResult* result) const;

  const PriorMap& map_;
  const MapIndex& index_;
  ImageLocalizationOptions options_;
};

// Whether two poses agree within a translation (camera centres) and rotation bound.
bool PosesAgree(const Rigid3d& a_cam_from_map, const Rigid3d& b_cam_from_map, double translation_m,
                double rotation_deg);

}  // namespace vloc
