#include "vloc/mapping/sequence_mapper.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "vloc/util/timer.h"

namespace vloc {
namespace {

// The pose at time t, interpolated between the two poses around it (geodesic, Rigid3d
// Interpolate) when both lie within `tolerance` of t, else the nearest within `tolerance`.
// Interpolation matters for fast motion: TUM fr1_rpy turns ~1 rad/s, so the nearest 100 Hz
// ground-truth pose can be 5 ms = 2.5 px off.
std::optional<Rigid3d> PoseAt(const Trajectory& poses, double t, double tolerance) {
  auto it = std::lower_bound(poses.begin(), poses.end(), t,
                             [](const StampedPose& p, double v) { return p.timestamp_s < v; });
  const StampedPose* after = it != poses.end() ? &*it : nullptr;
  const StampedPose* before = it != poses.begin() ? &*(it - 1) : nullptr;
  if (after && after->timestamp_s == t) return after->world_from_cam;
  if (before && after && t - before->timestamp_s <= tolerance && after->timestamp_s - t <= tolerance &&
      after->timestamp_s > before->timestamp_s) {
    const double alpha = (t - before->timestamp_s) / (after->timestamp_s - before->timestamp_s);
    return Interpolate(before->world_from_cam, after->world_from_cam, alpha);
  }
  const StampedPose* best = after;
  if (before && (!best || std::abs(before->timestamp_s - t) < std::abs(best->timestamp_s - t))) best = before;
  if (!best || std::abs(best->timestamp_s - t) > tolerance) return std::nullopt;
  return best->world_from_cam;
}

}  // namespace

SequenceMapOptions SequenceMapOptions::ForSensor(SensorType sensor) {
  SequenceMapOptions options;
  if (sensor != SensorType::kRgbd) return options;
  // TUM RGB-D (fr1_rpy, 148 keyframes; configs/map_rgbd.yaml has the measurements): motion
  // capture at 100 Hz against 30 Hz frames and the Kinect's rolling shutter leave 2-3 px between
  // exact poses and keypoints, so the pixel thresholds are looser; with good depth images the
  // built-in association by projection keeps more and better points than COLMAP (105 against
  // 98 keypoints per keyframe with a point, 1.66 against 1.75 cm median depth error), without the
  // overlap pairs that pair every keyframe of a camera turning on the spot; refined poses and
  // epipolar matches with depth add good points there.
  MapBuildOptions& build = options.build;
  build.triangulator = MapTriangulator::kBuiltin;
  build.overlap_distance_m = 0.0;
  build.colmap.use_depth = true;
  build.colmap.max_reprojection_error_px = 3.0;
  build.projection_radius_px = 20.0;
  build.epipolar_max_px = 4.0;
  build.epipolar_matching_with_depth = true;
  build.max_reprojection_error_px = 4.0;
  build.pixel_sigma_px = 2.0;
  build.refine_poses = true;
  return options;
}

Status SequenceMapOptions::Validate() const {
  if (!(keyframe_distance_m >= 0)) return InvalidArgument("map build: keyframe distance must be >= 0");
  if (!(keyframe_angle_deg >= 0)) return InvalidArgument("map build: keyframe angle must be >= 0");
  if (!(max_pose_time_difference_s >= 0))
    return InvalidArgument("map build: pose time tolerance must be >= 0");
  VLOC_RETURN_IF_ERROR(stereo.Validate());
  VLOC_RETURN_IF_ERROR(patch_stereo.Validate());
  return build.Validate();
}

Status ComputeKeyframeDepth(const Sequence& sequence, const Frame& frame, const FeatureFunction& extract,
                            const SequenceMapOptions& options, MappingKeyframe* keyframe) {
  const SequenceCalibration& calibration = sequence.calibration();
  keyframe->depth_m.clear();
  if (sequence.sensor() == SensorType::kStereo && !frame.right.empty() &&
      options.stereo_method == StereoMethod::kPatch) {
    VLOC_ASSIGN_OR_RETURN(keyframe->depth_m,
                          PatchStereoDepth(frame.left, frame.right, keyframe->features.keypoints,
                                           calibration.camera.fx(), calibration.baseline_m,
                                           options.patch_stereo));
  } else if (sequence.sensor() == SensorType::kStereo && !frame.right.empty()) {
    VLOC_ASSIGN_OR_RETURN(const FeatureSet right, extract(frame.right));
    VLOC_ASSIGN_OR_RETURN(keyframe->depth_m, StereoDepth(keyframe->features, right, calibration.camera.fx(),
                                                         calibration.baseline_m, options.stereo));
  } else if (sequence.sensor() == SensorType::kRgbd && !frame.depth.empty()) {
    keyframe->depth_m = DepthFromImage(frame.depth, keyframe->features.keypoints);
  }
  return Status::Ok();
}

Result<std::vector<MappingKeyframe>> LoadMappingKeyframes(const Sequence& sequence, const Trajectory* poses,
                                                          const FeatureFunction& extract,
                                                          const SequenceMapOptions& options,
                                                          const ProgressFunction& progress,
                                                          SequenceMapStats* stats) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  SequenceMapStats local;
  SequenceMapStats& st = stats ? *stats : local;
  st = SequenceMapStats();
  st.frames = sequence.size();
  Trajectory sorted = poses ? *poses : sequence.reference_poses();
  std::sort(sorted.begin(), sorted.end(),
            [](const StampedPose& a, const StampedPose& b) { return a.timestamp_s < b.timestamp_s; });
  std::vector<std::optional<Rigid3d>> world_from_cam(sequence.size());
  for (size_t i = 0; i < sequence.size(); ++i) {
    world_from_cam[i] = PoseAt(sorted, sequence.timestamp_s(i), options.max_pose_time_difference_s);
    if (world_from_cam[i]) ++st.frames_with_pose;
  }
  const std::string name = sequence.info().directory;
  if (st.frames_with_pose == 0) {
    return InvalidArgument(poses ? "map build: no pose of the poses file lies within " +
                                       std::to_string(options.max_pose_time_difference_s) +
                                       " s of a frame of " + name
                                 : "map build: " + name + " has no reference poses (give --poses FILE)");
  }
  st.keyframe_frames = SelectKeyframes(world_from_cam, options.keyframe_distance_m,
                                       options.keyframe_angle_deg, options.max_keyframes);
  const std::vector<size_t>& selected = st.keyframe_frames;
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
    if (options.build.subpixel_refinement) {
      if (frame.left.channels() == 3) {
        cv::cvtColor(frame.left, kf.image, cv::COLOR_BGR2GRAY);  // a third of the memory
      } else {
        kf.image = frame.left;
      }
    }
    // The COLMAP back-end without depths triangulates from the views alone: no stereo matching.
    const bool needs_depth = options.build.triangulator == MapTriangulator::kBuiltin ||
                             (options.build.colmap.refine_tracks && options.build.colmap.use_depth);
    if (needs_depth) VLOC_RETURN_IF_ERROR(ComputeKeyframeDepth(sequence, frame, extract, options, &kf));
    keyframes.push_back(std::move(kf));
    if (progress) progress(n + 1, selected.size());
  }
  st.features_ms = features_clock.ElapsedMs();
  return keyframes;
}

Result<PriorMap> BuildMapFromSequence(const Sequence& sequence, const Trajectory* poses,
                                      const FeatureFunction& extract,
                                      const SequenceMapOptions& options,
                                      const ProgressFunction& progress, SequenceMapStats* stats) {
  Stopwatch total;
  SequenceMapStats local;
  SequenceMapStats& st = stats ? *stats : local;
  VLOC_ASSIGN_OR_RETURN(const std::vector<MappingKeyframe> keyframes,
                        LoadMappingKeyframes(sequence, poses, extract, options, progress, &st));
  const SequenceCalibration& calibration = sequence.calibration();
  MapBuildOptions build = options.build;
  if (sequence.sensor() == SensorType::kStereo) build.virtual_baseline_m = calibration.baseline_m;
  VLOC_ASSIGN_OR_RETURN(PriorMap map, BuildMap(calibration.camera, keyframes, build, &st.build));
  st.total_ms = total.ElapsedMs();
  return map;
}

Result<PriorMap> BuildMapFromSequences(const std::vector<const Sequence*>& sequences,
                                       const std::vector<const Trajectory*>& poses,
                                       const FeatureFunction& extract,
                                       const SequenceMapOptions& options,
                                       const ProgressFunction& progress, SequenceMapStats* stats) {
  if (sequences.empty()) return InvalidArgument("map build: no sequences");
  if (!poses.empty() && poses.size() != sequences.size()) {
    return InvalidArgument("map build: " + std::to_string(poses.size()) + " poses files for " +
                           std::to_string(sequences.size()) + " sequences");
  }
  if (sequences.size() == 1) {
    return BuildMapFromSequence(*sequences.front(), poses.empty() ? nullptr : poses.front(), extract, options,
                                progress, stats);
  }
  Stopwatch total;
  SequenceMapStats local;
  SequenceMapStats& st = stats ? *stats : local;
  st = SequenceMapStats();
  std::vector<Camera> cameras;
  std::vector<MappingKeyframe> keyframes;
  MapBuildOptions build = options.build;
  bool have_baseline = false;
  for (size_t s = 0; s < sequences.size(); ++s) {
    const Sequence& sequence = *sequences[s];
    SequenceMapStats one;
    VLOC_ASSIGN_OR_RETURN(std::vector<MappingKeyframe> part,
                          LoadMappingKeyframes(sequence, poses.empty() ? nullptr : poses[s], extract, options,
                                               progress, &one));
    for (MappingKeyframe& kf : part) {
      kf.camera = static_cast<uint32_t>(cameras.size());
      kf.recording = static_cast<int>(s);
      keyframes.push_back(std::move(kf));
    }
    cameras.push_back(sequence.calibration().camera);
    if (sequence.sensor() == SensorType::kStereo && !have_baseline) {
      build.virtual_baseline_m = sequence.calibration().baseline_m;
      have_baseline = true;
    }
    st.frames += one.frames;
    st.frames_with_pose += one.frames_with_pose;
    st.keyframe_frames.insert(st.keyframe_frames.end(), one.keyframe_frames.begin(), one.keyframe_frames.end());
    st.features_ms += one.features_ms;
  }
  VLOC_ASSIGN_OR_RETURN(PriorMap map, BuildMap(cameras, keyframes, build, &st.build));
  st.total_ms = total.ElapsedMs();
  return map;
}

}  // namespace vloc
