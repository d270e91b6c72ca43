// `vloc localize-image`: the pose of single images in a prior map (localization/image_localizer.h).
//
//   vloc localize-image --map MAP IMAGE... --camera CALIB [--prior POSE] [--json FILE]
//   vloc localize-image --map MAP --sequence DIR [--step N] [--perturb-prior M,DEG] [--json FILE]
//
// CALIB: a sequence folder or its sequence.yaml (any format `vloc dataset info` reads), a COLMAP
// cameras.txt (its first camera) or one of its lines, or `pinhole:fx,fy,cx,cy` (size from the
// image). POSE: map_from_cam as "tx,ty,tz,qx,qy,qz,qw" (TUM order). Without a prior, global
// localization (retrieval, PnP, confirmation) runs; with one, the prediction's projection search.
// --sequence: the images, calibration and ground truth of a recording whose frame is the map's;
// every N-th frame is localized and scored (recall at the long-term benchmarks' thresholds, and
// confident wrong answers). --perturb-prior M,DEG: the prior of each frame is its ground truth
// moved M metres and turned DEG degrees in a random direction (seeded), the localizer's case.
//
// JSON: a list, one object per image in order: image, localized, map_from_cam {translation,
// rotation_wxyz} (when localized), inliers, retrieval_rank, time_ms (extraction included),
// stages_ms {extraction, retrieval, matching, pnp, refinement}, reason; with ground truth also
// error_m and error_deg.

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "command_table.h"
#include "extractor_by_name.h"
#include "flag_parsing.h"
#include "vloc/dataset/image_file.h"
#include "vloc/dataset/open_sequence.h"
#include "vloc/localization/image_localizer.h"
#include "vloc/map/global_descriptor.h"
#include "vloc/map/map_index.h"
#include "vloc/map/map_io.h"
#include "vloc/mapping/colmap_model.h"
#include "vloc/util/file.h"
#include "vloc/util/progress.h"
#include "vloc/util/timer.h"

namespace vloc::apps {
namespace {

struct LocalizeImageFlags {
  std::string map;
  std::vector<std::string> images;
  std::string camera;
  std::string prior;
  std::string sequence;
  size_t step = 5;
  std::string perturb;
  unsigned seed = 1;
  std::string json;
  ExtractorFlags features;
  ImageLocalizationOptions options;
};

// CALIB as the command-line help describes it. A pinhole with unknown size has width 0, filled in
// from the first image.
Result<Camera> ParseCalibration(const std::string& calib) {
  const std::string prefix = "pinhole:";
  if (calib.rfind(prefix, 0) == 0) {
    VLOC_ASSIGN_OR_RETURN(const std::vector<double> v,
                          ParseNumberList(calib.substr(prefix.size()), 4, "--camera " + calib,
                                          "pinhole:fx,fy,cx,cy"));
    if (!(v[0] > 0) || !(v[1] > 0)) return InvalidArgument("--camera " + calib + ": fx and fy must be > 0");
    return Camera::Pinhole(0, 0, v[0], v[1], v[2], v[3]);
  }
  if (IsDirectory(calib)) {
    VLOC_ASSIGN_OR_RETURN(const Sequence sequence, OpenSequence(calib));
    return sequence.calibration().camera;
  }
  const std::filesystem::path path(calib);
  if (path.filename() == "sequence.yaml") {
    VLOC_ASSIGN_OR_RETURN(const Sequence sequence, OpenSequence(path.parent_path().string()));
    return sequence.calibration().camera;
  }
  if (FileExists(calib)) {
    VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(calib));
    if (lines.empty()) return ParseError(calib + ": no camera line");
    Result<Camera> camera = ParseColmapCameraLine(lines.front().text);
    if (!camera.ok()) {
      return ParseError(calib + ":" + std::to_string(lines.front().number) + ": " + camera.status().message());
    }
    return camera;
  }
  // A COLMAP camera line given inline ("1 PINHOLE 640 480 fx fy cx cy").
  if (calib.find(' ') != std::string::npos) {
    Result<Camera> camera = ParseColmapCameraLine(calib);
    if (!camera.ok()) return InvalidArgument("--camera '" + calib + "': " + camera.status().message());
    return camera;
  }
  return NotFound("--camera " + calib + ": no such file or folder (and not pinhole:fx,fy,cx,cy)");
}

// "tx,ty,tz,qx,qy,qz,qw" (map_from_cam) as cam_from_map.
Result<Rigid3d> ParsePrior(const std::string& text) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<double> v,
                        ParseNumberList(text, 7, "--prior", "tx,ty,tz,qx,qy,qz,qw"));
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(q.norm() > 0.5 && q.norm() < 1.5)) return InvalidArgument("--prior: the quaternion is not unit");
  return Rigid3d(q, Eigen::Vector3d(v[0], v[1], v[2])).Inverse();
}

Result<std::pair<double, double>> ParsePerturbation(const std::string& text) {
  const std::string form = "METRES,DEGREES (>= 0)";
  VLOC_ASSIGN_OR_RETURN(const std::vector<double> v, ParseNumberList(text, 2, "--perturb-prior", form));
  if (!(v[0] >= 0) || !(v[1] >= 0)) {
    return InvalidArgument("--perturb-prior: expected " + form + ", got " + text);
  }
  return std::make_pair(v[0], v[1]);
}

// `cam_from_map` moved by `metres` and turned by `degrees` about random directions.
Rigid3d PerturbPose(const Rigid3d& cam_from_map, double metres, double degrees, std::mt19937* rng) {
  std::normal_distribution<double> normal(0, 1);
  Eigen::Vector3d axis(normal(*rng), normal(*rng), normal(*rng));
  Eigen::Vector3d shift(normal(*rng), normal(*rng), normal(*rng));
  const Eigen::AngleAxisd turn(degrees * M_PI / 180, axis.normalized());
  const Rigid3d map_from_cam = cam_from_map.Inverse();
  const Rigid3d moved(map_from_cam.rotation * Eigen::Quaterniond(turn),
                      map_from_cam.translation + metres * shift.normalized());
  return moved.Inverse();
}

struct Query {
  std::string name;
  cv::Mat image;
  std::optional<Rigid3d> truth_cam_from_map;
};

nlohmann::ordered_json PoseJson(const Rigid3d& map_from_cam) {
  nlohmann::ordered_json j;
  j["translation"] = {map_from_cam.translation.x(), map_from_cam.translation.y(),
                      map_from_cam.translation.z()};
  const Eigen::Quaterniond& q = map_from_cam.rotation;
  j["rotation_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
  return j;
}

struct Recall {
  double metres;
  double degrees;
  int hits = 0;
};

class Localizer {
 public:
  static Result<std::unique_ptr<Localizer>> Create(const LocalizeImageFlags& flags) {
    auto self = std::unique_ptr<Localizer>(new Localizer());
    VLOC_ASSIGN_OR_RETURN(self->map_, LoadMap(flags.map));
    if (self->map_.points().empty() || self->map_.keyframes().empty()) {
      return InvalidArgument(flags.map + ": the map is empty (" + std::to_string(self->map_.keyframes().size()) +
                             " keyframes, " + std::to_string(self->map_.points().size()) + " points)");
    }
    const std::string& model = self->map_.metadata().feature_model;
    ExtractorFlags features = flags.features;
    if (features.name.empty()) features.name = model;
    if (features.name != model) {
      return InvalidArgument(flags.map + " holds " + model + " features, not " + features.name +
                             " (--features)");
    }
    self->index_ = std::make_unique<MapIndex>(self->map_);
    VLOC_RETURN_IF_ERROR(flags.options.Validate());
    self->localizer_ = std::make_unique<ImageLocalizer>(self->map_, *self->index_, flags.options);
    VLOC_ASSIGN_OR_RETURN(self->extract_, MakeExtractorByName(features));
    return self;
  }

  const PriorMap& map() const { return map_; }

  // Localizes one image; `prior` empty for global localization. Errors: features that do not fit.
  Result<std::pair<ImageLocalizationResult, double>> Run(const Camera& camera, const cv::Mat& image,
                                                         const std::optional<Rigid3d>& prior,
                                                         const std::string& map_path) {
    Stopwatch extraction;
    VLOC_ASSIGN_OR_RETURN(const FeatureSet features, extract_(image));
    const double extraction_ms = extraction.ElapsedMs();
    VLOC_RETURN_IF_ERROR(localizer_->CheckInput(camera, features));
    if (prior) return std::make_pair(localizer_->LocalizeWithPrediction(camera, features, *prior), extraction_ms);
    if (map_.global_descriptor_model().empty()) {
      return InvalidArgument(map_path +
                             ": the map has no global-descriptor vocabulary (format 1.0); rebuild it "
                             "with `vloc map build` for localization without --prior");
    }
    Stopwatch descriptor;
    const std::vector<float> global = ComputeGlobalDescriptor(
        map_.global_descriptor_model(), features.descriptors, features.descriptor_type);
    const double descriptor_ms = descriptor.ElapsedMs();
    ImageLocalizationResult result = localizer_->LocalizeGlobal(camera, features, global);
    result.timings.retrieval_ms += descriptor_ms;
    result.timings.total_ms += descriptor_ms;
    return std::make_pair(std::move(result), extraction_ms);
  }

 private:
  Localizer() = default;
  PriorMap map_;
  std::unique_ptr<MapIndex> index_;
  std::unique_ptr<ImageLocalizer> localizer_;
  ExtractorFunction extract_;
};

Status RunLocalizeImage(const LocalizeImageFlags& flags) {
  if (flags.sequence.empty() == flags.images.empty()) {
    return InvalidArgument("give either images (with --camera) or --sequence");
  }
  if (!flags.images.empty() && flags.camera.empty()) return InvalidArgument("images need --camera CALIB");
  if (!flags.perturb.empty() && flags.sequence.empty()) {
    return InvalidArgument("--perturb-prior needs --sequence (the ground truth to perturb)");
  }
  if (!flags.perturb.empty() && !flags.prior.empty()) return InvalidArgument("give --prior or --perturb-prior, not both");
  if (flags.step < 1) return InvalidArgument("--step must be >= 1");
  std::optional<Rigid3d> fixed_prior;
  if (!flags.prior.empty()) {
    VLOC_ASSIGN_OR_RETURN(fixed_prior, ParsePrior(flags.prior));
  }
  std::optional<std::pair<double, double>> perturbation;
  if (!flags.perturb.empty()) {
    VLOC_ASSIGN_OR_RETURN(perturbation, ParsePerturbation(flags.perturb));
  }
  if (!flags.json.empty()) VLOC_RETURN_IF_ERROR(CheckWritable(flags.json));

  std::optional<Sequence> sequence;
  Camera camera;
  std::vector<size_t> frames;
  if (!flags.sequence.empty()) {
    VLOC_ASSIGN_OR_RETURN(sequence, OpenSequence(flags.sequence));
    camera = sequence->calibration().camera;
    for (size_t i = 0; i < sequence->size(); i += flags.step) frames.push_back(i);
  } else {
    VLOC_ASSIGN_OR_RETURN(camera, ParseCalibration(flags.camera));
    for (const std::string& image : flags.images) {
      if (!FileExists(image)) return NotFound("image " + image + " not found");
    }
  }
  VLOC_ASSIGN_OR_RETURN(std::unique_ptr<Localizer> localizer, Localizer::Create(flags));

  std::mt19937 rng(flags.seed);
  const size_t count = sequence ? frames.size() : flags.images.size();
  std::unique_ptr<ProgressBar> bar;
  if (count > 1) bar = std::make_unique<ProgressBar>("localize", static_cast<long long>(count));
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  std::vector<Recall> recalls = {{0.25, 2}, {0.5, 5}, {5, 10}};
  int scored = 0, localized = 0, confident_wrong = 0;
  std::vector<double> total_ms, extraction_ms, retrieval_ms, matching_ms, pnp_ms, refinement_ms;
  for (size_t q = 0; q < count; ++q) {
    Query query;
    if (sequence) {
      VLOC_ASSIGN_OR_RETURN(const Frame frame, sequence->LoadFrame(frames[q]));
      query.name = sequence->frame_record(frames[q]).left_path;
      query.image = frame.left;
      const std::optional<Rigid3d> world_from_cam = sequence->ReferencePoseAt(frames[q], 0.02);
      if (world_from_cam) query.truth_cam_from_map = world_from_cam->Inverse();
    } else {
      query.name = flags.images[q];
      VLOC_ASSIGN_OR_RETURN(query.image, ReadImageFile(query.name, cv::IMREAD_UNCHANGED));
    }
    Camera query_camera = camera;
    if (query_camera.width() == 0) {
      query_camera = Camera::Pinhole(query.image.cols, query.image.rows, camera.fx(), camera.fy(),
                                     camera.cx(), camera.cy());
    } else if (query.image.cols != camera.width() || query.image.rows != camera.height()) {
      return InvalidArgument(query.name + ": size " + std::to_string(query.image.cols) + "x" +
                             std::to_string(query.image.rows) + " differs from the calibration's " +
                             std::to_string(camera.width()) + "x" + std::to_string(camera.height()));
    }
    std::optional<Rigid3d> prior = fixed_prior;
    if (perturbation) {
      if (!query.truth_cam_from_map) continue;
      prior = PerturbPose(*query.truth_cam_from_map, perturbation->first, perturbation->second, &rng);
    }
    Result<std::pair<ImageLocalizationResult, double>> run =
        localizer->Run(query_camera, query.image, prior, flags.map);
    if (!run.ok()) return run.status().WithContext(query.name);
    const ImageLocalizationResult& r = run->first;
    const double extract_ms = run->second;
    nlohmann::ordered_json j;
    j["image"] = query.name;
    j["localized"] = r.localized;
    if (r.localized) j["map_from_cam"] = PoseJson(r.cam_from_map.Inverse());
    j["inliers"] = r.num_inliers;
    j["visible_points"] = r.visible_points;
    j["retrieval_rank"] = r.retrieval_rank;
    j["confirming_rank"] = r.confirming_rank;
    j["rival_inliers"] = r.rival_inliers;
    j["time_ms"] = extract_ms + r.timings.total_ms;
    j["stages_ms"] = {{"extraction", extract_ms},         {"retrieval", r.timings.retrieval_ms},
                      {"matching", r.timings.matching_ms}, {"pnp", r.timings.pnp_ms},
                      {"refinement", r.timings.refinement_ms}};
    j["reason"] = r.reason;
    total_ms.push_back(extract_ms + r.timings.total_ms);
    extraction_ms.push_back(extract_ms);
    retrieval_ms.push_back(r.timings.retrieval_ms);
    matching_ms.push_back(r.timings.matching_ms);
    pnp_ms.push_back(r.timings.pnp_ms);
    refinement_ms.push_back(r.timings.refinement_ms);
    if (query.truth_cam_from_map) {
      ++scored;
      if (r.localized) {
        ++localized;
        const Rigid3d& truth = *query.truth_cam_from_map;
        const double error_m = (r.cam_from_map.Inverse().translation - truth.Inverse().translation).norm();
        const double error_deg = (r.cam_from_map * truth.Inverse()).RotationAngle() * 180 / M_PI;
        j["error_m"] = error_m;
        j["error_deg"] = error_deg;
        for (Recall& recall : recalls) recall.hits += error_m <= recall.metres && error_deg <= recall.degrees;
        confident_wrong += error_m > 2.0 || error_deg > 10.0;
      }
    }
    if (!sequence || count == 1) {
      if (r.localized) {
        const Rigid3d map_from_cam = r.cam_from_map.Inverse();
        const Eigen::Quaterniond& qr = map_from_cam.rotation;
        std::printf("%s: localized, %d inliers, %.1f ms, map_from_cam t=(%.3f %.3f %.3f) q_wxyz=(%.4f %.4f %.4f %.4f)\n",
                    query.name.c_str(), r.num_inliers, extract_ms + r.timings.total_ms,
                    map_from_cam.translation.x(), map_from_cam.translation.y(), map_from_cam.translation.z(),
                    qr.w(), qr.x(), qr.y(), qr.z());
      } else {
        std::printf("%s: not localized: %s\n", query.name.c_str(), r.reason.c_str());
      }
    }
    list.push_back(std::move(j));
    if (bar) bar->Update(static_cast<long long>(q + 1));
  }
  if (bar) bar->Finish();
  if (scored > 0) {
    std::printf("localized %d of %d images (%.1f %%), %s\n", localized, scored, 100.0 * localized / scored,
                fixed_prior || perturbation ? "with a prediction" : "global (no prediction)");
    for (const Recall& recall : recalls) {
      std::printf("  within %.2f m and %.0f deg: %5.1f %%\n", recall.metres, recall.degrees,
                  100.0 * recall.hits / scored);
    }
    std::printf("  confident wrong (> 2 m or 10 deg): %d\n", confident_wrong);
  }
  if (!total_ms.empty()) {
    std::printf("time per image, median ms: %.1f (extraction %.1f, retrieval %.1f, matching %.1f, "
                "pnp %.1f, refinement %.1f)\n",
                Summarize(total_ms).median, Summarize(extraction_ms).median, Summarize(retrieval_ms).median,
                Summarize(matching_ms).median, Summarize(pnp_ms).median, Summarize(refinement_ms).median);
  }
  if (!flags.json.empty()) VLOC_RETURN_IF_ERROR(WriteFileAtomically(flags.json, list.dump(2) + "\n"));
  return Status::Ok();
}

}  // namespace

void RegisterLocalizeImageCommand(CLI::App& root, CommandTable& table) {
  auto flags = std::make_shared<LocalizeImageFlags>();
  flags->features.flag = "--features";
  flags->features.name.clear();
  CLI::App* c = table.Add(root, "localize-image",
                          "The pose of single images in a prior map, with or without a prediction",
                          [flags] { return RunLocalizeImage(*flags); });
  c->add_option("--map", flags->map, "Prior map (.vmap)")->required();
  c->add_option("images", flags->images, "Images to localize");
  c->add_option("--camera", flags->camera,
                "Calibration: a sequence folder or its sequence.yaml, a COLMAP cameras.txt or one of "
                "its lines, or pinhole:fx,fy,cx,cy");
  c->add_option("--prior", flags->prior, "Predicted map_from_cam for every image: tx,ty,tz,qx,qy,qz,qw");
  c->add_option("--sequence", flags->sequence,
                "Localize frames of a recording in the map's frame and score them against its ground truth");
  c->add_option("--step", flags->step, "--sequence: every N-th frame")->capture_default_str();
  c->add_option("--perturb-prior", flags->perturb,
                "--sequence: predict each frame at its ground truth moved METRES and turned DEGREES "
                "(e.g. 1,5)");
  c->add_option("--seed", flags->seed, "Seed of --perturb-prior's directions")->capture_default_str();
  c->add_option("--json", flags->json, "Write one JSON object per image to this file");
  c->add_option("--retrieval-k", flags->options.retrieval_k, "Map keyframes retrieved for global localization")
      ->capture_default_str();
  c->add_option("--min-inliers", flags->options.min_inliers, "Inliers needed to accept a pose")
      ->capture_default_str();
  c->add_option("--prediction-radius", flags->options.prediction_radius_px,
                "Search radius around the prediction's projections, px")
      ->capture_default_str();
  c->add_option("--refine-radius", flags->options.refine_radius_px,
                "Search radius around the refined pose's projections, px")
      ->capture_default_str();
  c->add_option("--refine-ratio", flags->options.refine_ratio, "Ratio test when matching from a refined pose")
      ->capture_default_str();
  c->add_option("--covisible", flags->options.covisible_per_retrieved,
                "Global: covisible keyframes whose points join each retrieved keyframe's")
      ->capture_default_str();
  c->add_option("--hypothesis-keypoints", flags->options.hypothesis_keypoints,
                "Global: strongest keypoints the hypotheses are made from (0: all)")
      ->capture_default_str();
  c->add_option("--global-ransac-iterations", flags->options.global_ransac.max_iterations,
                "Global: RANSAC iterations per hypothesis")
      ->capture_default_str();
  c->add_option("--pixel-sigma", flags->options.pixel_sigma_px, "Keypoint position noise, px")
      ->capture_default_str();
  AddExtractorOptions(c, &flags->features,
                      "Features of the images (default: the map's; must equal it)");
}

}  // namespace vloc::apps
