#include "vloc/pipeline/odometry_pipeline.h"

#include <map>
#include <utility>

namespace vloc::pipeline {

using tracking::FrameOutcome;
using tracking::KeyframeId;
using tracking::KeyframeRequest;
using tracking::LocalMapSnapshot;

Status OdometryOptions::Validate() const {
  VLOC_RETURN_IF_ERROR(frame.Validate());
  VLOC_RETURN_IF_ERROR(tracker.Validate());
  VLOC_RETURN_IF_ERROR(mapper.Validate());
  if (handoff_frames < 0) return InvalidArgument("odometry: handoff_frames must be >= 0");
  if (tracker.tracker.scale_levels != frame.orb.num_levels ||
      tracker.tracker.scale_factor != static_cast<float>(frame.orb.scale_factor)) {
    return InvalidArgument("odometry: tracker scale levels/factor must equal the ORB extractor's");
  }
  return Status::Ok();
}

OdometryOptions OdometryOptions::ForSensor(SensorType sensor) {
  OdometryOptions options;
  if (sensor == SensorType::kStereo) {
    options.frame.orb.num_features = 1200;
    options.tracker.tracker.last_frame_radius_px = 7.0F;
    options.tracker.tracker.local_map_radius_px = 4.0F;
  } else {
    options.frame.orb.num_features = 1000;
    options.tracker.tracker.last_frame_radius_px = 15.0F;
    options.tracker.tracker.local_map_radius_px = 16.0F;
    // Kinect depth of the last frame's keypoints is the noisier source: on fr1_rpy, tracking on
    // the map points alone from 50 inliers instead of 150 gave ATE 0.0225 instead of 0.0263 m
    // (median of six hand-off settings).
    options.tracker.tracker.min_map_inliers_alone = 50;
  }
  return options;
}

namespace {

std::vector<float> LevelScales(const tracking::FrameBuilder& builder) {
  std::vector<float> scales(builder.extractor().options().num_levels);
  for (size_t l = 0; l < scales.size(); ++l) {
    scales[l] = builder.extractor().LevelScale(static_cast<int>(l));
  }
  return scales;
}

}  // namespace

OdometryPipeline::OdometryPipeline(const OdometryOptions& options, tracking::FrameBuilder builder)
    : options_(options),
      builder_(std::move(builder)),
      tracker_(options.tracker, builder_.camera()),
      mapper_(options.mapper, builder_.camera(), LevelScales(builder_)) {
  if (options_.threaded) thread_ = std::thread([this] { MapperLoop(); });
}

Result<std::unique_ptr<OdometryPipeline>> OdometryPipeline::Create(
    const OdometryOptions& options, const SequenceCalibration& calibration, SensorType sensor) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  VLOC_ASSIGN_OR_RETURN(tracking::FrameBuilder builder,
                        tracking::FrameBuilder::Create(options.frame, calibration, sensor));
  return std::unique_ptr<OdometryPipeline>(new OdometryPipeline(options, std::move(builder)));
}

OdometryPipeline::~OdometryPipeline() {
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
}

void OdometryPipeline::Publish(std::shared_ptr<const LocalMapSnapshot> snapshot) {
  std::lock_guard<std::mutex> lock(mutex_);
  snapshot_ = std::move(snapshot);
}

bool OdometryPipeline::TakeAlignments() {
  std::deque<tracking::KeyframeAlignment> alignments;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    alignments.swap(alignments_);
  }
  for (tracking::KeyframeAlignment& alignment : alignments) {
    mapper_.AddAlignment(std::move(alignment));
  }
  return !alignments.empty();
}

void OdometryPipeline::SubmitAlignment(tracking::KeyframeAlignment alignment) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    alignments_.push_back(std::move(alignment));
  }
  if (options_.threaded) {
    wake_.notify_all();
  } else if (TakeAlignments() && options_.handoff_frames == 0) {
    Publish(mapper_.Snapshot());
  }
}

std::pair<std::optional<Rigid3d>, uint64_t> OdometryPipeline::LatestOdomFromMap() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (snapshot_ == nullptr) return {std::nullopt, 0};
  return {snapshot_->odom_from_map, snapshot_->odom_from_map_generation};
}

void OdometryPipeline::MapperLoop() {
  while (true) {
    KeyframeRequest request;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !queue_.empty() || !alignments_.empty(); });
      if (queue_.empty() && alignments_.empty()) return;  // stop_ and nothing left
      if (queue_.empty()) {
        // Only alignments: the mapper takes them, and a reset reaches tracking at once.
        lock.unlock();
        TakeAlignments();
        if (options_.handoff_frames == 0) Publish(mapper_.Snapshot());
        continue;
      }
      request = std::move(queue_.front());
      queue_.pop_front();
      ++in_process_;
      abort_bundle_ = !queue_.empty();
    }
    // A deterministic hand-off needs the whole BA (an abort depends on timing).
    const bool abort =
        options_.mapper.abort_bundle_for_new_keyframe && options_.handoff_frames == 0;
    const KeyframeId id = request.id;
    TakeAlignments();
    const tracking::MapperStats stats =
        mapper_.Process(std::move(request), abort ? &abort_bundle_ : nullptr);
    auto snapshot = mapper_.Snapshot();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (options_.handoff_frames > 0) {
        done_[id] = std::move(snapshot);
      } else {
        snapshot_ = std::move(snapshot);
      }
      --in_process_;
      if (keep_records_) {
        mapper_local_ba_ms_.push_back(stats.local_ba_ms);
        mapper_total_ms_.push_back(stats.total_ms);
      }
      local_ba_residuals_.Add(stats.bundle_residuals);
    }
    wake_.notify_all();
  }
}

void OdometryPipeline::HandOff(size_t index) {
  if (options_.handoff_frames == 0) return;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!handoffs_.empty() && handoffs_.front().second <= index) {
    const KeyframeId id = handoffs_.front().first;
    Stopwatch wait;
    wake_.wait(lock, [&] { return done_.count(id) > 0; });
    if (keep_records_) handoff_wait_ms_.push_back(wait.ElapsedMs());
    snapshot_ = done_[id];
    done_.erase(done_.begin(), done_.upper_bound(id));
    handoffs_.pop_front();
  }
}

Result<FrameOutcome> OdometryPipeline::Process(const Frame& frame) {
  Stopwatch frame_watch;
  tracking::FrameTimings frame_timings;
  VLOC_ASSIGN_OR_RETURN(tracking::TrackingFrame tracking_frame,
                        builder_.Build(frame, &frame_timings));
  return Track(std::move(tracking_frame), &frame_timings, frame_watch);
}

FrameOutcome OdometryPipeline::ProcessUnreadable(size_t index, double timestamp_s) {
  const Stopwatch frame_watch;
  tracking::TrackingFrame empty;
  empty.index = index;
  empty.timestamp_s = timestamp_s;
  empty.grid = std::make_shared<const KeypointGrid>(empty.features.keypoints,
                                                    options_.frame.grid_cell_px);
  empty.level_sigma = LevelScales(builder_);
  return Track(std::move(empty), nullptr, frame_watch);
}

FrameOutcome OdometryPipeline::Track(tracking::TrackingFrame tracking_frame,
                                     const tracking::FrameTimings* frame_timings,
                                     const Stopwatch& frame_watch) {
  const size_t index = tracking_frame.index;
  Stopwatch track_watch;
  HandOff(index);
  std::shared_ptr<const LocalMapSnapshot> snapshot;
  int queue = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    snapshot = snapshot_;
    // With a deterministic hand-off the mapper counts as busy with the keyframes not handed off
    // yet, whatever it is doing.
    queue = options_.handoff_frames > 0 ? static_cast<int>(handoffs_.size())
                                        : static_cast<int>(queue_.size()) + in_process_;
  }
  std::optional<KeyframeRequest> request;
  FrameOutcome outcome = tracker_.Track(std::move(tracking_frame), snapshot.get(), queue, &request);
  if (snapshot != nullptr) {
    outcome.odom_from_map = snapshot->odom_from_map;
    outcome.odom_from_map_generation = snapshot->odom_from_map_generation;
  }
  const double track_ms = track_watch.ElapsedMs();
  if (request.has_value()) {
    ++keyframes_inserted_;
    if (options_.handoff_frames > 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      handoffs_.emplace_back(request->id, index + options_.handoff_frames);
    }
    if (options_.threaded) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back(std::move(*request));
        if (in_process_ > 0) abort_bundle_ = true;
      }
      wake_.notify_all();
    }
  }
  if (frame_timings != nullptr && keep_records_) {
    timings_.frame_ms.push_back(frame_watch.ElapsedMs());
    timings_.extraction_ms.push_back(frame_timings->extraction_ms);
    timings_.stereo_ms.push_back(frame_timings->stereo_ms);
    timings_.tracking_ms.push_back(track_ms);
    timings_.pose_optimisation_ms.push_back(outcome.track.pose_optimisation_ms);
  }
  // Inline mapping runs after the frame's timing: it stands for the other core.
  if (request.has_value() && !options_.threaded) {
    const KeyframeId id = request->id;
    TakeAlignments();
    const tracking::MapperStats stats = mapper_.Process(std::move(*request));
    if (keep_records_) {
      mapper_local_ba_ms_.push_back(stats.local_ba_ms);
      mapper_total_ms_.push_back(stats.total_ms);
    }
    local_ba_residuals_.Add(stats.bundle_residuals);
    if (options_.handoff_frames > 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_[id] = mapper_.Snapshot();
    } else {
      Publish(mapper_.Snapshot());
    }
  }
  if (keep_records_) outcomes_.push_back(outcome);
  return outcome;
}

void OdometryPipeline::KeepRecords(bool keep) {
  // The mapper reads its flag after taking a keyframe from the queue, under mutex_.
  std::lock_guard<std::mutex> lock(mutex_);
  keep_records_ = keep;
  mapper_.KeepRetiredPoses(keep);
}

OdometryResult OdometryPipeline::Finish() {
  if (thread_.joinable()) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  OdometryResult result;
  result.wall_s = wall_.ElapsedMs() / 1000.0;
  result.losses = tracker_.losses();
  result.new_maps = tracker_.new_maps();
  result.keyframes_inserted = keyframes_inserted_;
  result.timings = timings_;
  result.timings.local_ba_ms = mapper_local_ba_ms_;
  result.timings.mapper_ms = mapper_total_ms_;
  result.timings.handoff_wait_ms = handoff_wait_ms_;
  result.local_ba_residuals = local_ba_residuals_;
  std::map<KeyframeId, Rigid3d> keyframe_poses;
  for (const tracking::KeyframePose& kf :
       keep_records_ ? mapper_.AllKeyframePoses() : std::vector<tracking::KeyframePose>()) {
    keyframe_poses[kf.id] = kf.cam_from_odom;
    if (!kf.culled) result.keyframes.push_back({kf.timestamp_s, kf.cam_from_odom.Inverse()});
  }
  for (const FrameOutcome& outcome : outcomes_) {
    Rigid3d cam_from_odom = outcome.cam_from_odom;
    auto it = keyframe_poses.find(outcome.reference_keyframe);
    if (outcome.reference_keyframe.valid() && it != keyframe_poses.end()) {
      cam_from_odom = outcome.cam_from_reference * it->second;
    }
    result.trajectory.push_back({outcome.timestamp_s, cam_from_odom.Inverse()});
  }
  result.outcomes = std::move(outcomes_);
  return result;
}

}  // namespace vloc::pipeline
