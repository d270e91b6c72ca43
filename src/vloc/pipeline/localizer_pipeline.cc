#include "vloc/pipeline/localizer_pipeline.h"

#include <cmath>
#include <string>
#include <utility>

#include "vloc/map/global_descriptor.h"
#include "vloc/util/timer.h"

namespace vloc::pipeline {

using tracking::FrameState;

Status AlignmentSelection::Validate() const {
  if (min_interval_s < 0 || min_distance_m < 0) {
    return InvalidArgument("localizer: the aligner's selection interval and distance must be >= 0");
  }
  return Status::Ok();
}

Status LocalizerOptions::Validate() const {
  VLOC_RETURN_IF_ERROR(odometry.Validate());
  VLOC_RETURN_IF_ERROR(aligner.Validate());
  VLOC_RETURN_IF_ERROR(selection.Validate());
  if (aligner_queue < 1) return InvalidArgument("localizer: aligner_queue must be >= 1");
  return Status::Ok();
}

namespace {

Camera PinholeCamera(const tracking::TrackingCamera& camera) {
  const optim::PinholeIntrinsics& k = camera.intrinsics;
  return Camera::Pinhole(camera.width, camera.height, k.fx, k.fy, k.cx, k.cy);
}

bool Tracked(FrameState state) {
  return state == FrameState::kTracking || state == FrameState::kRecovered ||
         state == FrameState::kNewMap;
}

}  // namespace

Result<std::unique_ptr<LocalizerPipeline>> LocalizerPipeline::Create(
    const LocalizerOptions& options, const SequenceCalibration& calibration, SensorType sensor,
    const PriorMap& map, const MapIndex& index, FeatureExtractor extract,
    std::optional<Trajectory> initial_poses, LocalizerSinks sinks) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  VLOC_ASSIGN_OR_RETURN(std::unique_ptr<OdometryPipeline> odometry,
                        OdometryPipeline::Create(options.odometry, calibration, sensor));
  auto aligner = std::make_unique<Aligner>(map, index, PinholeCamera(odometry->camera()),
                                           std::move(extract), options.aligner);
  return std::unique_ptr<LocalizerPipeline>(
      new LocalizerPipeline(options, std::move(odometry), std::move(aligner),
                            std::move(initial_poses), std::move(sinks)));
}

LocalizerPipeline::LocalizerPipeline(const LocalizerOptions& options,
                                     std::unique_ptr<OdometryPipeline> odometry,
                                     std::unique_ptr<Aligner> aligner,
                                     std::optional<Trajectory> initial, LocalizerSinks sinks)
    : options_(options),
      odometry_(std::move(odometry)),
      aligner_(std::move(aligner)),
      initial_poses_(std::move(initial)),
      sinks_(std::move(sinks)) {
  if (sinks_.frame) odometry_->KeepRecords(false);
  if (options_.threaded) thread_ = std::thread([this] { AlignerLoop(); });
}

LocalizerPipeline::~LocalizerPipeline() {
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      queue_.clear();
    }
    wake_.notify_all();
    thread_.join();
  }
}

Status LocalizerPipeline::AlignOne(AlignerInput input) {
  if (options_.aligner_hook) options_.aligner_hook();
  const size_t frame_index = input.frame_index;
  const auto [odom_from_map, generation] = odometry_->LatestOdomFromMap();
  VLOC_ASSIGN_OR_RETURN(AlignmentOutcome outcome,
                        aligner_->Align(input, odom_from_map, generation));
  if (outcome.alignment) odometry_->SubmitAlignment(*outcome.alignment);
  outcome.alignment.reset();  // the observations are the mapper's now
  std::lock_guard<std::mutex> lock(mutex_);
  localized_ = aligner_->localized();
  ++alignments_done_;
  aligner_done_[frame_index] =
      outcome.status == AlignmentStatus::kFramePose ? outcome.cam_from_map : std::nullopt;
  alignments_.push_back(std::move(outcome));
  return Status::Ok();
}

void LocalizerPipeline::AlignerLoop() {
  while (true) {
    AlignerInput input;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;
      input = std::move(queue_.front());
      queue_.pop_front();
    }
    const Status status = AlignOne(std::move(input));
    if (!status.ok()) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (aligner_status_.ok()) aligner_status_ = status;
    }
  }
}

bool LocalizerPipeline::Select(const LocalizerFrame& frame, const tracking::FrameOutcome& outcome) {
  bool localized = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    localized = localized_;
  }
  if (!Tracked(frame.state)) return localized;  // lost: learned features alone place the frame
  if (!outcome.is_keyframe) return false;
  if (!localized) return true;
  const Eigen::Vector3d centre = frame.cam_from_odom.Inverse().translation;
  return frame.timestamp_s - last_sent_s_ >= options_.selection.min_interval_s ||
         (centre - last_sent_centre_).norm() >= options_.selection.min_distance_m;
}

Result<LocalizerFrame> LocalizerPipeline::Process(const Frame& frame) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    VLOC_RETURN_IF_ERROR(aligner_status_);
  }
  Stopwatch watch;
  VLOC_ASSIGN_OR_RETURN(const tracking::FrameOutcome outcome, odometry_->Process(frame));
  VLOC_ASSIGN_OR_RETURN(LocalizerFrame record, Record(outcome));
  if (outcome.state == tracking::FrameState::kNewMap) {
    if (started_map_) ++odometry_restarts_;  // a new map after a loss, not the first
    started_map_ = true;
  }
  record.tracking_ms = watch.ElapsedMs();
  if (Select(record, outcome)) {
    AlignerInput input;
    input.frame_index = outcome.index;
    input.timestamp_s = outcome.timestamp_s;
    if (outcome.is_keyframe) input.keyframe = outcome.reference_keyframe;
    input.cam_from_odom = outcome.cam_from_odom;
    input.image = frame.left;
    input.odometry_restarts = odometry_restarts_;
    record.sent_to_aligner = true;
    if (!(Tracked(record.state) && record.odom_from_map)) waiting_.insert(record.index);
    ++sent_;
    last_sent_s_ = record.timestamp_s;
    last_sent_centre_ = record.cam_from_odom.Inverse().translation;
    if (options_.threaded) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back(std::move(input));
        while (queue_.size() > options_.aligner_queue) {
          aligner_done_[queue_.front().frame_index] = std::nullopt;
          queue_.pop_front();
          ++dropped_;
        }
      }
      wake_.notify_all();
    } else {
      VLOC_RETURN_IF_ERROR(AlignOne(std::move(input)));
    }
  }
  undelivered_.push_back(record);
  Deliver(false);
  return record;
}

LocalizerFrame LocalizerPipeline::ProcessUnreadable(size_t index, double timestamp_s) {
  Stopwatch watch;
  const tracking::FrameOutcome outcome = odometry_->ProcessUnreadable(index, timestamp_s);
  // Not tracked, so Record neither seeds nor fails.
  LocalizerFrame record = Record(outcome).value();
  record.tracking_ms = watch.ElapsedMs();
  undelivered_.push_back(record);
  Deliver(false);
  return record;
}

void LocalizerPipeline::Deliver(bool all) {
  std::vector<AlignmentOutcome> alignments;
  std::map<size_t, std::optional<Rigid3d>> done;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (sinks_.alignment) alignments.swap(alignments_);
    done.swap(aligner_done_);
  }
  for (const AlignmentOutcome& a : alignments) sinks_.alignment(a);
  for (auto& [index, cam_from_map] : done) {
    if (waiting_.count(index) > 0) results_[index] = cam_from_map;  // else: not needed
  }
  while (!undelivered_.empty()) {
    const LocalizerFrame& f = undelivered_.front();
    std::optional<Rigid3d> map_from_cam;
    if (Tracked(f.state) && f.odom_from_map) {
      map_from_cam = f.odom_from_map->Inverse() * f.cam_from_odom.Inverse();
    } else if (waiting_.count(f.index) > 0) {
      const auto it = results_.find(f.index);
      if (it == results_.end() && !all) break;  // the aligner still has it
      if (it != results_.end()) {
        if (it->second) map_from_cam = it->second->Inverse();
        results_.erase(it);
      }
      waiting_.erase(f.index);
    }
    if (sinks_.frame) {
      sinks_.frame(f, map_from_cam);
    } else {
      frames_.push_back(f);
      if (map_from_cam) trajectory_.push_back({f.timestamp_s, *map_from_cam});
    }
    undelivered_.pop_front();
  }
}

Result<LocalizerFrame> LocalizerPipeline::Record(const tracking::FrameOutcome& outcome) {
  LocalizerFrame record;
  record.index = outcome.index;
  record.timestamp_s = outcome.timestamp_s;
  record.state = outcome.state;
  record.cam_from_odom = outcome.cam_from_odom;
  record.odom_from_map = outcome.odom_from_map;
  if (initial_poses_ && !seeded_odom_from_map_ && Tracked(record.state)) {
    // The first tracked frame: the given pose places it, and the odom frame, in the map. The
    // aligner thread has not started work (nothing is queued before the first tracked frame).
    const std::optional<Rigid3d> map_from_cam =
        NearestPose(*initial_poses_, record.timestamp_s, 0.05);
    if (!map_from_cam) {
      return InvalidArgument("initial pose: none within 0.05 s of the first tracked frame (t = " +
                             std::to_string(record.timestamp_s) + " s)");
    }
    seeded_odom_from_map_ = record.cam_from_odom.Inverse() * map_from_cam->Inverse();
    odometry_->SubmitAlignment(
        aligner_->Seed(*seeded_odom_from_map_, record.timestamp_s, record.cam_from_odom));
    std::lock_guard<std::mutex> lock(mutex_);
    localized_ = true;
  }
  if (!record.odom_from_map && outcome.odom_from_map_generation == 0) {
    record.odom_from_map = seeded_odom_from_map_;
  }
  return record;
}

int LocalizerPipeline::alignments_done() {
  std::lock_guard<std::mutex> lock(mutex_);
  return alignments_done_;
}

LocalizerResult LocalizerPipeline::Finish() {
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  LocalizerResult result;
  result.aligner_status = aligner_status_;
  result.odometry = odometry_->Finish();
  result.wall_s = result.odometry.wall_s;
  result.sent_to_aligner = sent_;
  result.dropped = dropped_;
  result.relocalizations = aligner_->relocalizations();
  result.rejected = aligner_->rejected();
  Deliver(true);
  result.trajectory = std::move(trajectory_);
  result.frames = std::move(frames_);
  result.alignments = std::move(alignments_);
  return result;
}

LearnedLocalizer::LearnedLocalizer(const PriorMap& map, const MapIndex& index,
                                   const Camera& camera, FeatureExtractor extract,
                                   const ImageLocalizationOptions& options)
    : map_(map), localizer_(map, index, options), camera_(camera), extract_(std::move(extract)) {}

Result<std::optional<Rigid3d>> LearnedLocalizer::Process(const Frame& frame,
                                                         AlignmentOutcome* outcome) {
  *outcome = AlignmentOutcome();
  outcome->frame_index = frame.index;
  outcome->timestamp_s = frame.timestamp_s;
  Stopwatch extraction;
  VLOC_ASSIGN_OR_RETURN(const FeatureSet features, extract_(frame.left));
  outcome->extraction_ms = extraction.ElapsedMs();
  outcome->keypoints = static_cast<int>(features.size());
  VLOC_RETURN_IF_ERROR(localizer_.CheckInput(camera_, features));
  Stopwatch localization;
  ImageLocalizationResult result;
  if (!last_.empty()) {
    Rigid3d prediction = last_.back().second;
    if (last_.size() == 2) {
      // Constant velocity, scaled to this frame's time step.
      const auto& [t0, p0] = last_.front();
      const auto& [t1, p1] = last_.back();
      const double s = t1 > t0 ? (frame.timestamp_s - t1) / (t1 - t0) : 1.0;
      prediction = Rigid3d::Exp(s * (p1 * p0.Inverse()).Log()) * p1;
    }
    result = localizer_.LocalizeWithPrediction(camera_, features, prediction);
  }
  if (!result.localized) {
    if (map_.global_descriptor_model().empty()) {
      return InvalidArgument("the map has no global-descriptor vocabulary (format 1.0)");
    }
    outcome->global = true;
    last_.clear();
    result = localizer_.LocalizeGlobal(
        camera_, features,
        ComputeGlobalDescriptor(map_.global_descriptor_model(), features.descriptors,
                                features.descriptor_type));
  }
  outcome->localization_ms = localization.ElapsedMs();
  outcome->inliers = result.num_inliers;
  outcome->visible_points = result.visible_points;
  if (!result.localized) {
    outcome->status = AlignmentStatus::kFailed;
    outcome->reason = result.reason;
    return std::optional<Rigid3d>();
  }
  outcome->status = AlignmentStatus::kAccepted;
  outcome->cam_from_map = result.cam_from_map;
  last_.emplace_back(frame.timestamp_s, result.cam_from_map);
  if (last_.size() > 2) last_.pop_front();
  return std::optional<Rigid3d>(result.cam_from_map.Inverse());
}

}  // namespace vloc::pipeline
