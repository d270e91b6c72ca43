#include "vloc/mapping/sequence_mapper.h"

#include <algorithm>
#include <cmath>

#include "vloc/util/timer.h"

namespace vloc {
namespace {

std::optional<Rigid3d> NearestPose(const Trajectory& poses, double t, double tolerance) {
  auto it = std::lower_bound(poses.begin(), poses.end(), t,
                             [](const StampedPose& p, double v) { return p.timestamp_s < v; });
  const StampedPose* best = nullptr;
  if (it != poses.end()) best = &*it;
  if (it != poses.begin()) {
    const StampedPose* prev = &*(it - 1);
    if (!best || std::abs(prev->timestamp_s - t) < std::abs(best->timestamp_s - t)) best = prev;
  }
  if (!best || std::abs(best->timestamp_s - t) > tolerance) return std::nullopt;
  return best->world_from_cam;
}

}  // namespace

Status SequenceMapOptions::Validate() const {
  if (!(keyframe_distance_m >= 0)) return InvalidArgument("map build: keyframe distance must be >= 0");
  if (!(keyframe_angle_deg >= 0)) return InvalidArgument("map build: keyframe angle must be >= 0");
  if (!(max_pose_time_difference_s >= 0))
    return InvalidArgument("map build: pose time tolerance must be >= 0");
  VLOC_RETURN_IF_ERROR(stereo.Validate());
  VLOC_RETURN_IF_ERROR(patch_stereo.Validate());
  return build.Validate();
}

Result<PriorMap> BuildMapFromSequence(const Sequence& sequence, const Trajectory* poses,
                                      const FeatureFunction& extract,
                                      const SequenceMapOptions& options,
                                      const ProgressFunction& progress, SequenceMapStats* stats) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  Stopwatch total;
  SequenceMapStats local;
  SequenceMapStats& st = stats ? *stats : local;
  st = SequenceMapStats();
  st.frames = sequence.size();
  Trajectory sorted;
  if (poses) {
    sorted = *poses;
    std::sort(sorted.begin(), sorted.end(),
              [](const StampedPose& a, const StampedPose& b) { return a.timestamp_s < b.timestamp_s; });
  }
  std::vector<std::optional<Rigid3d>> world_from_cam(sequence.size());
  for (size_t i = 0; i < sequence.size(); ++i) {
    world_from_cam[i] = poses ? NearestPose(sorted, sequence.timestamp_s(i), options.max_pose_time_difference_s)
                              : sequence.ReferencePoseAt(i, options.max_pose_time_difference_s);
    if (world_from_cam[i]) ++st.frames_with_pose;
  }
  const std::string name = sequence.info().directory;
  if (st.frames_with_pose == 0) {
    return InvalidArgument(poses ? "map build: no pose of the poses file lies within " +
                                       std::to_string(options.max_pose_time_difference_s) +
                                       " s of a frame of " + name
                                 : "map build: " + name + " has no reference poses (give --poses FILE)");
  }
  const std::vector<size_t> selected = SelectKeyframes(
      world_from_cam, options.keyframe_distance_m, options.keyframe_angle_deg, options.max_keyframes);
  const SequenceCalibration& calibration = sequence.calibration();
  std::vector<MappingKeyframe> keyframes;
  keyframes.reserve(selected.size());
  Stopwatch features_clock;
  for (size_t n = 0; n < selected.size(); ++n) {
    const size_t i = selected[n];
    VLOC_ASSIGN_OR_RETURN(const Frame frame, sequence.LoadFrame(i));
    MappingKeyframe kf;
    kf.timestamp_s = frame.timestamp_s;
    kf.name = sequence.frame_record(i).left_path;
    const size_t slash = kf.name.find_last_of('/');
    if (slash != std::string::npos) kf.name = kf.name.substr(slash + 1);
    kf.cam_from_map = world_from_cam[i]->Inverse();
    VLOC_ASSIGN_OR_RETURN(kf.features, extract(frame.left));
    if (sequence.sensor() == SensorType::kStereo && !frame.right.empty() &&
        options.stereo_method == StereoMethod::kPatch) {
      VLOC_ASSIGN_OR_RETURN(kf.depth_m, PatchStereoDepth(frame.left, frame.right, kf.features.keypoints,
                                                         calibration.camera.fx(), calibration.baseline_m,
                                                         options.patch_stereo));
    } else if (sequence.sensor() == SensorType::kStereo && !frame.right.empty()) {
      VLOC_ASSIGN_OR_RETURN(const FeatureSet right, extract(frame.right));
      VLOC_ASSIGN_OR_RETURN(kf.depth_m, StereoDepth(kf.features, right, calibration.camera.fx(),
                                                    calibration.baseline_m, options.stereo));
    } else if (sequence.sensor() == SensorType::kRgbd && !frame.depth.empty()) {
      kf.depth_m = DepthFromImage(frame.depth, kf.features.keypoints);
    }
    keyframes.push_back(std::move(kf));
    if (progress) progress(n + 1, selected.size());
  }
  st.features_ms = features_clock.ElapsedMs();
  MapBuildOptions build = options.build;
  if (sequence.sensor() == SensorType::kStereo) build.virtual_baseline_m = calibration.baseline_m;
  VLOC_ASSIGN_OR_RETURN(PriorMap map, BuildMap(calibration.camera, keyframes, build, &st.build));
  st.total_ms = total.ElapsedMs();
  return map;
}

}  // namespace vloc
