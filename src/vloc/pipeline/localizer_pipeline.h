#pragma once

// `vloc localize`: the hierarchical localizer of the paper (Sec. III, Fig. 2) on three threads
// (DESIGN.md, "Data flow"):
//   - Tracker, on the caller's thread, every frame (OdometryPipeline::Process);
//   - Local mapper, on its own thread, per ORB keyframe, its local BA with the prior-map term
//     through odom_from_map (tracking/local_mapper.h);
//   - Aligner, on its own thread (aligner.h), fed through a bounded queue that drops the oldest:
//     selected keyframes (by time and distance since the last one sent; every keyframe while
//     not localized), and frames while ORB tracking is lost. Its associations go to the mapper
//     (OdometryPipeline::SubmitAlignment). Tracking never waits for it.
// Every frame's pose in the map is map_from_cam = inverse(odom_from_map) * odom_from_cam, with
// the odom_from_map of the snapshot the frame was tracked against; frames before the first
// accepted localization are not localized and not in the output. A frame tracked while ORB is
// lost takes the Aligner's pose of that frame when there is one.
//
// `threaded = false`: the aligner runs inline on every selected keyframe, after the frame's
// tracking (and the mapper inline too): deterministic, for tests.
//
// The `learned` mode (LearnedLocalizer below) is the baseline without ORB: one-image
// localization of every frame, predicted from the last two poses, global when that fails.

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "vloc/dataset/sequence.h"
#include "vloc/geometry/trajectory.h"
#include "vloc/map/map_index.h"
#include "vloc/map/prior_map.h"
#include "vloc/pipeline/aligner.h"
#include "vloc/pipeline/odometry_pipeline.h"
#include "vloc/util/status.h"

namespace vloc::pipeline {

struct AlignmentSelection {
  // A keyframe goes to the aligner when this long or this far from the last one sent (and
  // every keyframe while not localized).
  double min_interval_s = 0.5;
  double min_distance_m = 2.0;
  Status Validate() const;
};

struct LocalizerOptions {
  OdometryOptions odometry;
  AlignerOptions aligner;
  AlignmentSelection selection;
  size_t aligner_queue = 1;  // waiting items; a new one drops the oldest
  bool threaded = true;
  // Tests: called on the aligner's thread before each alignment (to slow it down or hold it).
  std::function<void()> aligner_hook;
  Status Validate() const;
};

// One frame as the localizer saw it.
struct LocalizerFrame {
  size_t index = 0;
  double timestamp_s = 0.0;
  tracking::FrameState state = tracking::FrameState::kNotInitialized;
  Rigid3d cam_from_odom;
  std::optional<Rigid3d> odom_from_map;  // of the snapshot it was tracked against
  bool sent_to_aligner = false;
  double tracking_ms = 0.0;
};

// A long run's outputs as they become final, instead of gathered in the result, so that memory
// does not grow with the run (`vloc localize`). Called on the caller's thread, from Process,
// ProcessUnreadable and Finish.
struct LocalizerSinks {
  // Every frame once, in order, with its map_from_cam when localized. A frame waits only while
  // the aligner still has it (a lost frame it may place; a keyframe before the first
  // localization). Set: the result's trajectory and frames stay empty, and the odometry keeps
  // no per-frame records (OdometryPipeline::KeepRecords).
  std::function<void(const LocalizerFrame& frame, const std::optional<Rigid3d>& map_from_cam)>
      frame;
  // Every alignment as the aligner finished it. Set: the result's alignments stay empty.
  std::function<void(const AlignmentOutcome& alignment)> alignment;
};

struct LocalizerResult {
  Trajectory trajectory;  // map_from_cam of the localized frames
  std::vector<LocalizerFrame> frames;
  std::vector<AlignmentOutcome> alignments;  // in the order the aligner finished them
  int sent_to_aligner = 0;
  int dropped = 0;  // items the bounded queue dropped
  int relocalizations = 0;  // resets of odom_from_map (the first, cold start, included)
  int rejected = 0;
  OdometryResult odometry;
  double wall_s = 0.0;
  Status aligner_status;  // the aligner's first error; ok when it never failed
};

class LocalizerPipeline {
 public:
  // `map` and `index` must outlive the pipeline. `initial_poses` (baselines placed by hand):
  // map_from_cam poses ordered by time, of which the one nearest the first tracked frame (within 0.05 s) places
  // that frame, and with it the odom frame, in the map; empty: the localizer finds itself.
  static Result<std::unique_ptr<LocalizerPipeline>> Create(
      const LocalizerOptions& options, const SequenceCalibration& calibration, SensorType sensor,
      const PriorMap& map, const MapIndex& index, FeatureExtractor extract,
      std::optional<Trajectory> initial_poses = std::nullopt, LocalizerSinks sinks = {});
  ~LocalizerPipeline();
  LocalizerPipeline(const LocalizerPipeline&) = delete;
  LocalizerPipeline& operator=(const LocalizerPipeline&) = delete;

  // Tracks one frame and hands it to the aligner when selected. Errors: frames that do not fit
  // the calibration, or an aligner error (inline: this frame's; threaded: the first one the
  // aligner thread met, reported at the next frame so that the run stops).
  Result<LocalizerFrame> Process(const Frame& frame);
  // A frame whose images could not be read: a lost frame of the odometry
  // (OdometryPipeline::ProcessUnreadable), never sent to the aligner (there is no image to
  // place), so it is not localized and not in the output.
  LocalizerFrame ProcessUnreadable(size_t index, double timestamp_s);

  // Finishes the aligner's queue, then the mapper's, and assembles the result of the frames
  // processed so far. Call once. When the aligner failed (extractor error) the result is still
  // assembled, for a run that ends early to write, and holds the error in aligner_status.
  LocalizerResult Finish();

  // Alignments finished so far (for progress displays).
  int alignments_done();

 private:
  LocalizerPipeline(const LocalizerOptions& options, std::unique_ptr<OdometryPipeline> odometry,
                    std::unique_ptr<Aligner> aligner, std::optional<Trajectory> initial,
                    LocalizerSinks sinks);
  void AlignerLoop();
  // Aligns one item and hands the associations to the mapper (either thread).
  Status AlignOne(AlignerInput input);
  bool Select(const LocalizerFrame& frame, const tracking::FrameOutcome& outcome);
  // The frame's record from its odometry outcome and the seed of --initial-pose (at the first
  // tracked frame).
  Result<LocalizerFrame> Record(const tracking::FrameOutcome& outcome);
  // Hands on the alignments finished so far and the frames whose poses are final, in order
  // (`all`: every frame left, at the end); to the sinks, or to the result's fields.
  void Deliver(bool all);

  LocalizerOptions options_;
  std::unique_ptr<OdometryPipeline> odometry_;
  std::unique_ptr<Aligner> aligner_;  // touched only by the aligner thread (or inline)
  std::optional<Trajectory> initial_poses_;
  std::optional<Rigid3d> seeded_odom_from_map_;  // until the mapper's snapshots carry it
  LocalizerSinks sinks_;
  std::deque<LocalizerFrame> undelivered_;  // in order; the first waits for the aligner
  std::set<size_t> waiting_;                // frames whose output waits for the aligner's result
  std::map<size_t, std::optional<Rigid3d>> results_;  // those results (cam_from_map), taken over
  Trajectory trajectory_;                             // without a frame sink: the result's
  std::vector<LocalizerFrame> frames_;
  double last_sent_s_ = -1e18;
  Eigen::Vector3d last_sent_centre_ = Eigen::Vector3d::Zero();
  int sent_ = 0;
  bool started_map_ = false;   // the odometry has begun its first local map
  int odometry_restarts_ = 0;  // new local maps after that one (after losses)

  std::mutex mutex_;  // guards the fields below
  std::condition_variable wake_;
  std::deque<AlignerInput> queue_;
  bool stop_ = false;
  bool localized_ = false;  // the aligner holds an estimate
  int dropped_ = 0;
  int alignments_done_ = 0;
  std::vector<AlignmentOutcome> alignments_;  // finished, not yet delivered
  // Frames the aligner has finished with (aligned or dropped), and the pose it gave a lost one
  // (cam_from_map), until delivered.
  std::map<size_t, std::optional<Rigid3d>> aligner_done_;
  Status aligner_status_;
  std::thread thread_;
};

// The learned-every-frame baseline (`--mode learned`, hloc-like): no odometry.
class LearnedLocalizer {
 public:
  LearnedLocalizer(const PriorMap& map, const MapIndex& index, const Camera& camera,
                   FeatureExtractor extract, const ImageLocalizationOptions& options);
  // The frame's pose in the map, or empty when not localized; `outcome` gets the details.
  Result<std::optional<Rigid3d>> Process(const Frame& frame, AlignmentOutcome* outcome);

 private:
  const PriorMap& map_;
  ImageLocalizer localizer_;
  Camera camera_;
  FeatureExtractor extract_;
  // The last two localized poses (cam_from_map) and times: a constant-velocity prediction.
  std::deque<std::pair<double, Rigid3d>> last_;
};

}  // namespace vloc::pipeline
