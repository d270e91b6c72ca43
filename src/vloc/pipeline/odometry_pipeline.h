#pragma once

// The ORB odometry pipeline (`vloc odometry`, DESIGN.md: Tracker + Local mapper): frames are
// tracked on the caller's thread; keyframes go to the local mapper on its own thread through a
// queue, and the mapper publishes immutable snapshots of the local map that tracking picks up at
// the next frame. Tracking never waits for the mapper (at most keyframes.max_queue keyframes
// wait; further keyframe requests are declined by the keyframe decision). With
// mapper.abort_bundle_for_new_keyframe a keyframe that arrives while the mapper runs a local BA
// stops that BA early (ORB-SLAM's abort flag).
//
// With `threaded = false` the mapper runs inline after every keyframe: deterministic, for tests.
//
// handoff_frames = N > 0 makes the threaded pipeline deterministic: the mapper's result for a
// keyframe inserted at frame f is handed to tracking exactly at frame f + N (tracking waits for
// it there if the mapper is late, and does not see it earlier), and the keyframe decision counts
// the mapper as busy with the keyframes not handed off yet, whatever it is doing. Threaded and single-thread runs then give the same
// trajectory; with the mapper on the other core the wait is rare when N frames last longer than
// one keyframe's mapping. N = 0: tracking never waits and takes the newest snapshot.
//
// Output poses are cam_from_odom, odom being the first good frame's camera. Trajectory() gives
// every frame's pose relative to its reference keyframe composed with that keyframe's final
// (bundle-adjusted) pose, as ORB-SLAM writes its trajectories; the poses as tracked live are in
// the FrameOutcome of each Process call.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "vloc/dataset/sequence.h"
#include "vloc/geometry/trajectory.h"
#include "vloc/tracking/local_mapper.h"
#include "vloc/tracking/odometry_tracker.h"
#include "vloc/tracking/tracking_frame.h"
#include "vloc/util/status.h"
#include "vloc/util/timer.h"

namespace vloc::pipeline {

struct OdometryOptions {
  tracking::FrameBuilderOptions frame;
  tracking::OdometryTrackerOptions tracker;
  tracking::LocalMapperOptions mapper;
  bool threaded = true;
  int handoff_frames = 0;  // see the header comment; 0: newest snapshot, never wait
  Status Validate() const;
  // Defaults by sensor (ORB-SLAM2's settings): stereo 1200 features and a 7 px last-frame radius,
  // RGB-D 1000 features and 15 px.
  static OdometryOptions ForSensor(SensorType sensor);
};

// Latency samples per stage, in milliseconds.
struct OdometryTimings {
  std::vector<double> frame_ms;         // whole tracking of a frame (extraction to decision)
  std::vector<double> extraction_ms;
  std::vector<double> stereo_ms;        // stereo matching or depth lookup
  std::vector<double> tracking_ms;      // matching and pose optimisation
  std::vector<double> pose_optimisation_ms;
  std::vector<double> local_ba_ms;      // per keyframe, mapper thread
  std::vector<double> mapper_ms;        // whole mapper step per keyframe
  std::vector<double> handoff_wait_ms;  // handoff_frames > 0: tracking's waits for the mapper
};

struct OdometryResult {
  Trajectory trajectory;  // every processed frame, world = odom
  Trajectory keyframes;   // keyframes that were not culled, final poses
  std::vector<tracking::FrameOutcome> outcomes;
  int losses = 0;
  int new_maps = 0;
  int keyframes_inserted = 0;
  double wall_s = 0.0;
  OdometryTimings timings;
  // Every local BA's fit at its final estimate, summed over the run: a ground-truth-free measure
  // of how consistent the tracked keypoints are (readout_estimation.h minimises it).
  optim::BundleResidualStats local_ba_residuals;
};

class OdometryPipeline {
 public:
  static Result<std::unique_ptr<OdometryPipeline>> Create(const OdometryOptions& options,
                                                          const SequenceCalibration& calibration,
                                                          SensorType sensor);
  ~OdometryPipeline();
  OdometryPipeline(const OdometryPipeline&) = delete;
  OdometryPipeline& operator=(const OdometryPipeline&) = delete;

  // Tracks one frame. Fails only on frames that do not fit the calibration.
  Result<tracking::FrameOutcome> Process(const Frame& frame);
  // A frame whose images could not be read (missing, truncated, undecodable): tracked as a frame
  // without features, which is what a black frame gives, so it takes the lost-frame path (a
  // loss, its pose the last motion carried on; never a keyframe) and keeps its place in the
  // trajectory. Its latencies are not sampled.
  tracking::FrameOutcome ProcessUnreadable(size_t index, double timestamp_s);

  // Prior-map associations of a keyframe (the localizer's aligner, from any thread): they join
  // the local mapper's next local BA (inline: at once). Never blocks on the mapper's work.
  void SubmitAlignment(tracking::KeyframeAlignment alignment);

  // The newest snapshot's drift transform (empty before the first alignment), and its
  // generation (LocalMapSnapshot::odom_from_map_generation).
  std::pair<std::optional<Rigid3d>, uint64_t> LatestOdomFromMap();

  const tracking::TrackingCamera& camera() const { return builder_.camera(); }
  // The local mapper's map: after Finish, or between frames when not threaded.
  const tracking::LocalMap& local_map() const { return mapper_.map(); }

  // false: no per-frame or per-keyframe records are kept (the result's outcomes, trajectory,
  // keyframes and latency samples stay empty; its counts are kept), so that a long run's memory
  // stays bounded; the caller takes each frame's outcome from Process. Before the first frame.
  void KeepRecords(bool keep);

  // Waits for the mapper to finish its queue, stops it and assembles the result. Call once.
  OdometryResult Finish();

 private:
  OdometryPipeline(const OdometryOptions& options, tracking::FrameBuilder builder);
  void MapperLoop();
  // Mapper thread (or inline): hands the waiting alignments to the mapper. True when any.
  bool TakeAlignments();
  void Publish(std::shared_ptr<const tracking::LocalMapSnapshot> snapshot);
  // handoff_frames > 0: before tracking frame `index`, takes the snapshots of the keyframes due
  // by then (waiting for the mapper when it has not finished one).
  void HandOff(size_t index);
  // Tracks a built frame; the frame's latencies are sampled when `timings` is given.
  tracking::FrameOutcome Track(tracking::TrackingFrame tracking_frame,
                               const tracking::FrameTimings* timings, const Stopwatch& frame_watch);

  OdometryOptions options_;
  tracking::FrameBuilder builder_;
  tracking::OdometryTracker tracker_;
  tracking::LocalMapper mapper_;  // touched only by the mapper thread (or inline)
  std::vector<tracking::FrameOutcome> outcomes_;
  OdometryTimings timings_;
  bool keep_records_ = true;
  int keyframes_inserted_ = 0;
  Stopwatch wall_;

  std::mutex mutex_;  // guards the fields below
  std::condition_variable wake_;
  std::deque<tracking::KeyframeRequest> queue_;
  std::deque<tracking::KeyframeAlignment> alignments_;
  int in_process_ = 0;
  bool stop_ = false;
  std::atomic<bool> abort_bundle_{false};  // a keyframe waits: the running local BA stops early
  std::shared_ptr<const tracking::LocalMapSnapshot> snapshot_;
  // handoff_frames > 0: the mapper's snapshot after each keyframe, until handed off, and the
  // keyframes waiting to be handed off with the frame index they are due at.
  std::map<tracking::KeyframeId, std::shared_ptr<const tracking::LocalMapSnapshot>> done_;
  std::deque<std::pair<tracking::KeyframeId, size_t>> handoffs_;
  std::vector<double> handoff_wait_ms_;
  std::vector<double> mapper_local_ba_ms_;
  std::vector<double> mapper_total_ms_;
  optim::BundleResidualStats local_ba_residuals_;
  std::thread thread_;
};

}  // namespace vloc::pipeline
