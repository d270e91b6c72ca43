#include "vloc/localization/image_localizer.h"

#include <algorithm>
#include <cmath>

#include "vloc/matching/descriptor_matcher.h"
#include "vloc/matching/keypoint_grid.h"
#include "vloc/matching/projection_matcher.h"
#include "vloc/localization/place_matcher.h"
#include "vloc/util/check.h"
#include "vloc/util/timer.h"

namespace vloc {

Status ImageLocalizationOptions::Validate() const {
  VLOC_RETURN_IF_ERROR(visibility.Validate());
  VLOC_RETURN_IF_ERROR(refinement.Validate());
  VLOC_RETURN_IF_ERROR(ransac.Validate());
  VLOC_RETURN_IF_ERROR(global_ransac.Validate());
  if (!(ratio > 0 && ratio <= 1)) return InvalidArgument("ratio must be in (0, 1]");
  if (!(refine_ratio > 0 && refine_ratio <= 1)) return InvalidArgument("refine_ratio must be in (0, 1]");
  if (!(global_ratio > 0 && global_ratio <= 1)) return InvalidArgument("global_ratio must be in (0, 1]");
  if (!(max_float_distance > 0) || !(max_binary_distance > 0)) {
    return InvalidArgument("max_float_distance and max_binary_distance must be > 0");
  }
  if (!(prediction_radius_px > 0) || !(refine_radius_px > 0)) {
    return InvalidArgument("prediction_radius_px and refine_radius_px must be > 0");
  }
  if (max_refinement_rounds < 1) return InvalidArgument("max_refinement_rounds must be >= 1");
  if (retrieval_k < 1) return InvalidArgument("retrieval_k must be >= 1");
  if (!(agreement_translation_m > 0) || !(agreement_rotation_deg > 0)) {
    return InvalidArgument("agreement_translation_m and agreement_rotation_deg must be > 0");
  }
  if (min_inliers < 4) return InvalidArgument("min_inliers must be >= 4");
  if (!(uniqueness_ratio >= 1)) return InvalidArgument("uniqueness_ratio must be >= 1");
  if (places_refined < 1) return InvalidArgument("places_refined must be >= 1");
  if (min_inliers_unconfirmed < min_inliers) {
    return InvalidArgument("min_inliers_unconfirmed must be >= min_inliers");
  }
  if (!(pixel_sigma_px > 0)) return InvalidArgument("pixel_sigma_px must be > 0");
  return Status::Ok();
}

bool PosesAgree(const Rigid3d& a_cam_from_map, const Rigid3d& b_cam_from_map, double translation_m,
                double rotation_deg) {
  const Rigid3d a_from_b = a_cam_from_map * b_cam_from_map.Inverse();
  const double center_distance =
      (a_cam_from_map.Inverse().translation - b_cam_from_map.Inverse().translation).norm();
  return center_distance <= translation_m && a_from_b.RotationAngle() * 180.0 / M_PI <= rotation_deg;
}

// The query prepared once: keypoints indexed for radius search and undistorted to the camera's
// pinhole part for the pose solves.
struct ImageLocalizer::Query {
  const Camera* camera = nullptr;
  const FeatureSet* features = nullptr;
  KeypointGrid grid;
  optim::PinholeIntrinsics intrinsics;
  std::vector<Eigen::Vector2d> pinhole_pixels;  // per keypoint; NaN where it does not unproject
};

ImageLocalizer::ImageLocalizer(const PriorMap& map, const MapIndex& index,
                               ImageLocalizationOptions options)
    : map_(map), index_(index), options_(std::move(options)) {
  VLOC_CHECK(options_.Validate().ok()) << options_.Validate().ToString();
}

Status ImageLocalizer::CheckInput(const Camera& camera, const FeatureSet& features) const {
  VLOC_RETURN_IF_ERROR(camera.Validate());
  const MapMetadata& meta = map_.metadata();
  if (features.descriptor_type != meta.descriptor_type ||
      features.descriptors.cols != meta.descriptor_dim ||
      static_cast<size_t>(features.descriptors.rows) != features.keypoints.size()) {
    return InvalidArgument("the image's " + features.model + " features (" +
                           std::to_string(features.descriptors.cols) +
                           "-wide descriptors) do not match the map's " + meta.feature_model + " (" +
                           std::to_string(meta.descriptor_dim) + ")");
  }
  return Status::Ok();
}

ImageLocalizer::Query ImageLocalizer::PrepareQuery(const Camera& camera,
                                                   const FeatureSet& features) const {
  Query query{&camera, &features, KeypointGrid(features.keypoints, 16.0F), {}, {}};
  query.intrinsics = {camera.fx(), camera.fy(), camera.cx(), camera.cy(), 0.0};
  query.pinhole_pixels.reserve(features.keypoints.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Keypoint& k : features.keypoints) {
    const Eigen::Vector3d ray = camera.Unproject(Eigen::Vector2d(k.x, k.y));
    if (!(ray.z() > 1e-6) || !ray.allFinite()) {
      query.pinhole_pixels.emplace_back(nan, nan);
      continue;
    }
    query.pinhole_pixels.emplace_back(camera.fx() * ray.x() / ray.z() + camera.cx(),
                                      camera.fy() * ray.y() / ray.z() + camera.cy());
  }
  return query;
}

std::vector<MapAssociation> ImageLocalizer::MatchVisible(const Query& query,
                                                         const Rigid3d& cam_from_map,
                                                         double radius_px, float ratio,
                                                         int* num_projected) const {
  const std::vector<int> visible =
      index_.PointsVisibleFrom(cam_from_map, *query.camera, options_.visibility);
  std::vector<int> projected;
  std::vector<ProjectedPoint> predictions;
  projected.reserve(visible.size());
  predictions.reserve(visible.size());
  for (int index : visible) {
    Eigen::Vector2d pixel;
    const Eigen::Vector3d in_cam = cam_from_map * map_.points()[static_cast<size_t>(index)].position_in_map;
    if (query.camera->Project(in_cam, &pixel) != ProjectionStatus::kSuccessful) continue;
    projected.push_back(index);
    predictions.push_back({static_cast<float>(pixel.x()), static_cast<float>(pixel.y()), -1});
  }
  if (num_projected != nullptr) *num_projected = static_cast<int>(projected.size());
  std::vector<MapAssociation> associations;
  if (projected.empty() || query.features->empty()) return associations;
  cv::Mat descriptors(static_cast<int>(projected.size()), map_.descriptors().cols,
                      map_.descriptors().type());
  for (size_t i = 0; i < projected.size(); ++i) {
    map_.descriptors().row(projected[i]).copyTo(descriptors.row(static_cast<int>(i)));
  }
  ProjectionMatchOptions match_options;
  match_options.radius_px = static_cast<float>(radius_px);
  match_options.scale_factor = 1.0F;
  match_options.ratio = ratio;
  match_options.max_distance = MaxDescriptorDistance();
  const Result<std::vector<Match>> matches =
      MatchByProjection(descriptors, predictions, *query.features, query.grid, match_options);
  VLOC_CHECK(matches.ok()) << matches.status().ToString();
  associations.reserve(matches->size());
  for (const Match& m : *matches) {
    if (!query.pinhole_pixels[static_cast<size_t>(m.train)].allFinite()) continue;
    associations.push_back({m.train, projected[static_cast<size_t>(m.query)]});
  }
  return associations;
}

std::optional<std::pair<Rigid3d, std::vector<MapAssociation>>> ImageLocalizer::SolvePnp(
    const Query& query, const std::vector<MapAssociation>& candidates,
    const PnpRansacOptions& ransac) const {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  points.reserve(candidates.size());
  pixels.reserve(candidates.size());
  for (const MapAssociation& a : candidates) {
    points.push_back(map_.points()[static_cast<size_t>(a.point_index)].position_in_map);
    pixels.push_back(query.pinhole_pixels[static_cast<size_t>(a.keypoint)]);
  }
  const std::optional<PnpRansacResult> pnp =
      EstimatePoseRansac(points, pixels, query.intrinsics, ransac);
  if (!pnp) return std::nullopt;
  std::vector<MapAssociation> inliers;
  inliers.reserve(pnp->inliers.size());
  for (int i : pnp->inliers) inliers.push_back(candidates[static_cast<size_t>(i)]);
  return std::make_pair(pnp->cam_from_world, std::move(inliers));
}

std::vector<optim::PoseCorrespondence> ImageLocalizer::Correspondences(
    const Query& query, const std::vector<MapAssociation>& associations) const {
  std::vector<optim::PoseCorrespondence> correspondences;
  correspondences.reserve(associations.size());
  for (const MapAssociation& a : associations) {
    optim::PoseCorrespondence c;
    c.point_in_world = map_.points()[static_cast<size_t>(a.point_index)].position_in_map;
    c.observation.pixel = query.pinhole_pixels[static_cast<size_t>(a.keypoint)];
    c.observation.sigma_px = options_.pixel_sigma_px;
    correspondences.push_back(c);
  }
  return correspondences;
}

float ImageLocalizer::MaxDescriptorDistance() const {
  return map_.metadata().descriptor_type == DescriptorType::kFloat ? options_.max_float_distance
                                                                   : options_.max_binary_distance;
}

void ImageLocalizer::Refine(const Query& query, Rigid3d cam_from_map,
                            std::vector<MapAssociation> associations,
                            ImageLocalizationResult* result) const {
  Stopwatch clock;
  int best = -1;
  {
    // The seed's matches, plus those found by projection from the starting pose.
    Stopwatch matching;
    std::vector<char> taken(query.features->size(), 0);
    for (const MapAssociation& a : associations) taken[static_cast<size_t>(a.keypoint)] = 1;
    for (const MapAssociation& a :
         MatchVisible(query, cam_from_map, options_.refine_radius_px, options_.refine_ratio,
                      &result->visible_points)) {
      if (!taken[static_cast<size_t>(a.keypoint)]) associations.push_back(a);
    }
    result->timings.matching_ms += matching.ElapsedMs();
  }
  std::vector<optim::PoseCorrespondence> inlier_correspondences;
  for (int round = 0; round < options_.max_refinement_rounds; ++round) {
    const std::vector<optim::PoseCorrespondence> correspondences = Correspondences(query, associations);
    const optim::PoseRefinementResult refined =
        optim::RefinePose(query.intrinsics, correspondences, cam_from_map, options_.refinement);
    if (!refined.success || refined.num_inliers <= best) break;
    best = refined.num_inliers;
    cam_from_map = refined.cam_from_world;
    result->cam_from_map = cam_from_map;
    result->inliers.clear();
    inlier_correspondences.clear();
    for (size_t i = 0; i < associations.size(); ++i) {
      if (!refined.inliers[i]) continue;
      result->inliers.push_back(associations[i]);
      inlier_correspondences.push_back(correspondences[i]);
    }
    result->num_inliers = refined.num_inliers;
    result->refinement_rounds = round + 1;
    if (round + 1 == options_.max_refinement_rounds) break;
    Stopwatch matching;
    associations = MatchVisible(query, cam_from_map, options_.refine_radius_px, options_.refine_ratio,
                                &result->visible_points);
    result->timings.matching_ms += matching.ElapsedMs();
  }
  result->timings.refinement_ms += clock.ElapsedMs();
  if (result->num_inliers < options_.min_inliers) {
    result->localized = false;
    result->reason = "refinement kept " + std::to_string(std::max(result->num_inliers, 0)) +
                     " inliers, fewer than " + std::to_string(options_.min_inliers);
    return;
  }
  result->covariance = optim::PoseCovariance(query.intrinsics, inlier_correspondences, result->cam_from_map);
  result->localized = true;
  result->reason.clear();
}

ImageLocalizationResult ImageLocalizer::LocalizeWithPrediction(
    const Camera& camera, const FeatureSet& features, const Rigid3d& predicted_cam_from_map) const {
  Stopwatch total;
  ImageLocalizationResult result;
  result.cam_from_map = predicted_cam_from_map;
  const Query query = PrepareQuery(camera, features);
  Stopwatch matching;
  std::vector<MapAssociation> candidates =
      MatchVisible(query, predicted_cam_from_map, options_.prediction_radius_px, options_.ratio);
  result.timings.matching_ms = matching.ElapsedMs();
  Rigid3d start = predicted_cam_from_map;
  if (options_.ransac_on_prediction) {
    Stopwatch pnp_clock;
    auto pnp = SolvePnp(query, candidates, options_.ransac);
    result.timings.pnp_ms = pnp_clock.ElapsedMs();
    result.hypotheses = 1;
    if (pnp) {
      start = pnp->first;
      candidates = std::move(pnp->second);
    }
    // Without a PnP pose the prediction itself is refined: with few matches it may be close
    // enough, and the refinement's inlier count decides.
  }
  Refine(query, start, std::move(candidates), &result);
  result.timings.total_ms = total.ElapsedMs();
  return result;
}

ImageLocalizationResult ImageLocalizer::LocalizeGlobal(
    const Camera& camera, const FeatureSet& features,
    const std::vector<float>& global_descriptor) const {
  Stopwatch total;
  ImageLocalizationResult result;
  Stopwatch retrieval;
  const std::vector<RetrievedKeyframe> retrieved =
      index_.Retrieve(global_descriptor, options_.retrieval_k);
  result.timings.retrieval_ms = retrieval.ElapsedMs();
  if (retrieved.empty()) {
    result.reason = "retrieval found no map keyframe (no global descriptors, or of another length)";
    result.timings.total_ms = total.ElapsedMs();
    return result;
  }
  const Query query = PrepareQuery(camera, features);

  // 2. One PnP hypothesis per retrieved keyframe, the descriptor distances to all their points
  // computed at once.
  Stopwatch matching;
  std::vector<std::vector<int>> place_points;
  std::vector<int> all_points;
  for (const RetrievedKeyframe& r : retrieved) {
    place_points.push_back(PlacePoints(r.id));
    all_points.insert(all_points.end(), place_points.back().begin(), place_points.back().end());
  }
  // The hypotheses need only the strongest keypoints (the refinement uses all of them).
  std::vector<int> strongest(features.keypoints.size());
  for (size_t i = 0; i < strongest.size(); ++i) strongest[i] = static_cast<int>(i);
  if (options_.hypothesis_keypoints > 0 && strongest.size() > options_.hypothesis_keypoints) {
    std::stable_sort(strongest.begin(), strongest.end(), [&](int a, int b) {
      return features.keypoints[static_cast<size_t>(a)].score > features.keypoints[static_cast<size_t>(b)].score;
    });
    strongest.resize(options_.hypothesis_keypoints);
    std::sort(strongest.begin(), strongest.end());
  }
  cv::Mat strongest_descriptors(static_cast<int>(strongest.size()), features.descriptors.cols,
                                features.descriptors.type());
  for (size_t i = 0; i < strongest.size(); ++i) {
    features.descriptors.row(strongest[i]).copyTo(strongest_descriptors.row(static_cast<int>(i)));
  }
  const PlaceMatcher matcher(map_, strongest_descriptors, std::move(all_points), options_.global_ratio,
                             MaxDescriptorDistance());
  result.timings.matching_ms += matching.ElapsedMs();
  std::vector<Hypothesis> hypotheses;
  for (size_t rank = 0; rank < retrieved.size(); ++rank) {
    std::optional<Hypothesis> hypothesis =
        HypothesisFromPlace(query, matcher, strongest, place_points[rank], &result.timings);
    ++result.hypotheses;
    if (!hypothesis) continue;
    hypothesis->rank = static_cast<int>(rank);
    hypotheses.push_back(std::move(*hypothesis));
  }
  // 3. Places: hypotheses grouped by pose (greedily, around the one with most inliers).
  std::vector<Place> places = GroupHypotheses(hypotheses);
  if (places.empty()) {
    result.reason = "no PnP hypothesis among the " + std::to_string(retrieved.size()) +
                    " retrieved keyframes";
    result.timings.total_ms = total.ElapsedMs();
    return result;
  }
  // 4. The strongest places are refined against every point visible from them; the one with the
  // most inliers wins if it is confirmed and clearly ahead of the next.
  std::vector<ImageLocalizationResult> refined;
  for (size_t p = 0; p < places.size() && p < options_.places_refined; ++p) {
    ImageLocalizationResult candidate;
    Refine(query, places[p].best().cam_from_map, places[p].best().inliers, &candidate);
    result.timings.refinement_ms += candidate.timings.refinement_ms;
    result.timings.matching_ms += candidate.timings.matching_ms;
    refined.push_back(std::move(candidate));
  }
  size_t winner = 0, runner_up = refined.size();
  for (size_t p = 1; p < refined.size(); ++p) {
    if (refined[p].num_inliers > refined[winner].num_inliers) winner = p;
  }
  for (size_t p = 0; p < refined.size(); ++p) {
    if (p != winner && (runner_up == refined.size() || refined[p].num_inliers > refined[runner_up].num_inliers)) {
      runner_up = p;
    }
  }
  const Place& place = places[winner];
  const LocalizationTimings timings = result.timings;
  const int tried = result.hypotheses;
  result = std::move(refined[winner]);
  result.timings = timings;
  result.hypotheses = tried;
  result.retrieval_rank = place.best().rank;
  result.confirming_rank = place.members.size() >= 2 ? place.members[1]->rank : -1;
  const int rival = runner_up < refined.size() ? refined[runner_up].num_inliers : 0;
  result.rival_inliers = rival;
  if (!result.localized) {
    // Refine's reason: too few inliers.
  } else if (place.members.size() < 2 && result.num_inliers < options_.min_inliers_unconfirmed) {
    result.localized = false;
    result.reason = "unconfirmed: one retrieved keyframe gives this pose (" +
                    std::to_string(result.num_inliers) + " inliers, " +
                    std::to_string(options_.min_inliers_unconfirmed) + " needed alone)";
  } else if (rival > 0 && result.num_inliers < options_.uniqueness_ratio * rival) {
    result.localized = false;
    result.reason = "two places explain the image: " + std::to_string(result.num_inliers) +
                    " inliers at rank " + std::to_string(place.best().rank) + " against " +
                    std::to_string(rival) + " at rank " + std::to_string(places[runner_up].best().rank);
  }
  result.timings.total_ms = total.ElapsedMs();
  return result;
}

std::vector<int> ImageLocalizer::PlacePoints(MapKeyframeId keyframe) const {
  std::vector<MapKeyframeId> place = {keyframe};
  for (const auto& [id, shared] : index_.CovisibleKeyframes(keyframe, options_.covisible_per_retrieved)) {
    place.push_back(id);
  }
  std::vector<int> points;
  for (MapKeyframeId id : place) {
    for (MapPointId point : map_.FindKeyframe(id)->point_ids) {
      if (point.valid()) points.push_back(map_.PointIndex(point));
    }
  }
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  return points;
}

std::optional<ImageLocalizer::Hypothesis> ImageLocalizer::HypothesisFromPlace(
    const Query& query, const PlaceMatcher& matcher, const std::vector<int>& matcher_keypoints,
    const std::vector<int>& points, LocalizationTimings* timings) const {
  if (points.size() < 4) return std::nullopt;
  Stopwatch matching;
  std::vector<MapAssociation> candidates;
  for (const Match& m : matcher.MatchPlace(points)) {
    const int keypoint = matcher_keypoints[static_cast<size_t>(m.query)];
    if (!query.pinhole_pixels[static_cast<size_t>(keypoint)].allFinite()) continue;
    candidates.push_back({keypoint, m.train});
  }
  timings->matching_ms += matching.ElapsedMs();
  Stopwatch pnp_clock;
  auto pnp = SolvePnp(query, candidates, options_.global_ransac);
  timings->pnp_ms += pnp_clock.ElapsedMs();
  if (!pnp) return std::nullopt;
  return Hypothesis{pnp->first, std::move(pnp->second), -1};
}

std::vector<ImageLocalizer::Place> ImageLocalizer::GroupHypotheses(
    const std::vector<Hypothesis>& hypotheses) const {
  std::vector<const Hypothesis*> order;
  for (const Hypothesis& h : hypotheses) order.push_back(&h);
  std::stable_sort(order.begin(), order.end(), [](const Hypothesis* a, const Hypothesis* b) {
    return a->inliers.size() > b->inliers.size();
  });
  std::vector<Place> places;
  for (const Hypothesis* h : order) {
    auto place = std::find_if(places.begin(), places.end(), [&](const Place& p) {
      return PosesAgree(p.best().cam_from_map, h->cam_from_map, options_.agreement_translation_m,
                        options_.agreement_rotation_deg);
    });
    if (place == places.end()) {
      places.push_back({{h}, 0});
      place = places.end() - 1;
    } else {
      place->members.push_back(h);
    }
    place->total_inliers += h->inliers.size();
  }
  std::stable_sort(places.begin(), places.end(), [](const Place& a, const Place& b) {
    return a.total_inliers > b.total_inliers;
  });
  return places;
}

}  // namespace vloc
