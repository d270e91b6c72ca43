// vloc localize: the hierarchical localizer over a stereo or RGB-D recording, in a prior map
// (pipeline/localizer_pipeline.h; DESIGN.md, "Data flow" and "Evaluating a localizer").
//
//   vloc localize --map MAP --sequence DIR --out traj.txt [--mode M] [--stats FILE] [--log FILE]
//                 [--config FILE] [--realtime] [--initial-pose first-groundtruth|FILE]
//                 [--inject FAULTS] [--passes N] [--groundtruth-out FILE]
//
// Modes, all on the same parts:
//   hierarchical (default)  ORB tracking every frame, local mapper with the prior-map term,
//                           aligner on selected keyframes; finds itself in the map.
//   handcrafted             the same with an ORB prior map (the paper's baseline).
//   learned                 one-image localization of every frame it can process, no ORB.
//   odometry                ORB odometry alone placed by --initial-pose: pure drift.
// --out: map_from_cam of every localized frame (TUM), in the map's frame.
// --stats: JSON with mode, frames, localized_frames, fps, relocalizations, keyframes_aligned,
// associations_rejected, tracking_ms and aligner_ms {median, p99, ...}, and more; completed,
// stop_reason, unreadable_frames, out_of_order_frames as vloc odometry's (frame_loop.h).
// --log: CSV, one row per frame ("frame") and per alignment ("alignment").
// --passes N: the recording driven back and forth N times (Sequence::BackAndForth), a soak run;
// --groundtruth-out writes the reference poses of the frames as played, for vloc eval.
// With --inject losses the stats say how the run recovered after each ("fault_recovery",
// pipeline::MeasureRecovery: right again = within 0.5 m and 5 degrees of the reference pose,
// which is taken to be in the map's frame, as for a map built from the recording's poses).
// The stats' "resident_mb" samples the process's memory every 100 frames.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <map>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "command_table.h"
#include "frame_loop.h"
#include "latency_json.h"
#include "extractor_by_name.h"
#include "vloc/dataset/open_sequence.h"
#include "vloc/dataset/trajectory_io.h"
#include "vloc/map/map_index.h"
#include "vloc/map/map_io.h"
#include "vloc/pipeline/localizer_pipeline.h"
#include "vloc/pipeline/odometry_config.h"
#include "vloc/util/file.h"
#include "vloc/util/timer.h"

namespace vloc::apps {
namespace {

struct LocalizeFlags {
  std::string map_path;
  std::string sequence_dir;
  std::string out_path;
  std::string mode = "hierarchical";
  std::string stats_path;
  std::string log_path;
  std::string config_path;
  std::string initial_pose;
  long long max_frames = -1;
  long long first_frame = 0;
  bool realtime = false;
  bool single_thread = false;
  ExtractorFlags features;
  pipeline::AlignmentSelection selection;
  ImageLocalizationOptions localization;
  double gate_chi2 = pipeline::AlignerOptions().gate_chi2;
  pipeline::FaultPlan faults;  // --inject, parsed
  std::string inject;
  int passes = 1;
  std::string groundtruth_out;
};

// slow-aligner: every extraction of the learned features lasts `factor` times as long.
ExtractorFunction Slowed(ExtractorFunction extract, double factor) {
  return [extract = std::move(extract), factor](const cv::Mat& image) -> Result<FeatureSet> {
    const auto start = std::chrono::steady_clock::now();
    Result<FeatureSet> features = extract(image);
    std::this_thread::sleep_for((std::chrono::steady_clock::now() - start) * (factor - 1.0));
    return features;
  };
}

// The poses --initial-pose gives (map_from_cam): the sequence's ground truth, or a TUM file.
// The one nearest the first tracked frame places the run in the map.
Result<std::optional<Trajectory>> InitialPoses(const LocalizeFlags& flags,
                                               const Sequence& sequence) {
  if (flags.initial_pose.empty()) return std::optional<Trajectory>();
  if (flags.initial_pose == "first-groundtruth") {
    if (sequence.reference_poses().empty()) {
      return InvalidArgument(flags.sequence_dir +
                             ": --initial-pose first-groundtruth, but the sequence has no "
                             "ground-truth poses");
    }
    return std::optional<Trajectory>(sequence.reference_poses());
  }
  VLOC_ASSIGN_OR_RETURN(Trajectory trajectory, ReadTrajectory(flags.initial_pose));
  if (trajectory.empty()) return InvalidArgument(flags.initial_pose + ": no pose in the file");
  std::stable_sort(trajectory.begin(), trajectory.end(),
                   [](const StampedPose& a, const StampedPose& b) {
                     return a.timestamp_s < b.timestamp_s;
                   });  // NearestPose looks it up by time
  return std::optional<Trajectory>(std::move(trajectory));
}

// The alignments of a run, counted as they finish.
struct AlignmentTally {
  int count = 0;
  int keyframes = 0;
  int accepted = 0;
  int failed = 0;
  int global = 0;
  std::vector<double> ms;  // extraction and localization of each

  void Add(const pipeline::AlignmentOutcome& a) {
    ++count;
    ms.push_back(a.extraction_ms + a.localization_ms);
    if (a.keyframe.valid()) ++keyframes;
    if (a.status == pipeline::AlignmentStatus::kAccepted ||
        a.status == pipeline::AlignmentStatus::kReset) {
      ++accepted;
    }
    if (a.status == pipeline::AlignmentStatus::kFailed) ++failed;
    if (a.global) ++global;
  }
};

// What a run writes, as it goes: the localized poses (--out) and the log rows (--log) go to
// their files, published whole when the run has ended (StreamedFile), so that a long run's
// memory does not grow with it. A write error is kept and returned by Commit.
class RunWriter {
 public:
  static Result<RunWriter> Open(const std::string& out_path, const std::string& log_path) {
    VLOC_ASSIGN_OR_RETURN(StreamedFile trajectory, StreamedFile::Open(out_path));
    std::optional<StreamedFile> log;
    if (!log_path.empty()) {
      VLOC_ASSIGN_OR_RETURN(log, StreamedFile::Open(log_path));
      (void)log->Append(kLogHeader);
    }
    (void)trajectory.Append(TumHeader());
    return RunWriter(std::move(trajectory), std::move(log));
  }

  void Pose(const StampedPose& map_from_cam) {
    (void)trajectory_.Append(FormatTumLine(map_from_cam));
    if (localized_ == 0) first_localized_s_ = map_from_cam.timestamp_s;
    ++localized_;
  }
  void Row(const std::string& row) {
    if (log_) (void)log_->Append(row);
  }
  Status Commit() {
    VLOC_RETURN_IF_ERROR(trajectory_.Commit());
    return log_ ? log_->Commit() : Status::Ok();
  }
  size_t localized() const { return localized_; }
  double first_localized_s() const { return first_localized_s_; }

  static constexpr const char* kLogHeader =
      "kind,index,timestamp_s,state,tracking_inliers,sent_to_aligner,global,keypoints,"
      "map_inliers,visible_points,chi2,correction_m,correction_deg,time_ms,reason\n";

 private:
  RunWriter(StreamedFile trajectory, std::optional<StreamedFile> log)
      : trajectory_(std::move(trajectory)), log_(std::move(log)) {}

  StreamedFile trajectory_;
  std::optional<StreamedFile> log_;
  size_t localized_ = 0;
  double first_localized_s_ = 0.0;
};

struct Run {
  int frames = 0;
  double wall_s = 0.0;
  std::vector<double> tracking_ms;
  AlignmentTally alignments;
  int relocalizations = 0;
  int rejected = 0;
  int sent = 0;
  int dropped = 0;
  LoopOutcome loop;  // frames gone through, late and skipped ones, how the run ended
  // With injected losses (for MeasureRecovery): every frame the run went through (not
  // skipped), with its pose in the run and its reference pose.
  bool measure_recovery = false;
  std::vector<pipeline::RunFrame> gone_through;
};

// The poses of `trajectory` and the reference poses of the run's frames, for MeasureRecovery.
void AddPoses(const Sequence& sequence, const Trajectory& trajectory, Run* run) {
  std::map<double, Rigid3d> poses;
  for (const StampedPose& pose : trajectory) poses[pose.timestamp_s] = pose.world_from_cam;
  for (pipeline::RunFrame& frame : run->gone_through) {
    const auto it = poses.find(frame.timestamp_s);
    if (it != poses.end()) frame.map_from_cam = it->second;
    frame.reference = sequence.ReferencePoseAt(frame.index);
  }
}

// The --log row of a frame the tracker saw, or of one skipped: kind "frame", the tracker's state
// (or "out_of_order", "dropped"), and the reason it was unreadable or skipped.
std::string FrameRow(const pipeline::FedFrame& fed, const char* state, const std::string& columns) {
  char line[64];
  std::snprintf(line, sizeof(line), "frame,%zu,%.6f,%s,", fed.frame.index, fed.frame.timestamp_s,
                state);
  return line + columns + CsvField(fed.problem) + "\n";
}

std::string AlignmentRow(const pipeline::AlignmentOutcome& a) {
  char line[512];
  const std::string reason = CsvField(a.reason);
  std::snprintf(line, sizeof(line), "alignment,%zu,%.6f,%s,,,%d,%d,%d,%d,%.2f,%.3f,%.2f,%.1f,%s\n",
                a.frame_index, a.timestamp_s, pipeline::AlignmentStatusName(a.status),
                a.global ? 1 : 0, a.keypoints, a.inliers, a.visible_points, a.chi2,
                a.correction_m, a.correction_deg, a.extraction_ms + a.localization_ms,
                reason.c_str());
  return line;
}

Result<Run> RunTracked(const LocalizeFlags& flags, const Sequence& sequence, size_t first,
                       size_t end, const PriorMap* map, const MapIndex* index,
                       ExtractorFunction extract, const std::optional<Trajectory>& initial,
                       RunWriter* writer) {
  pipeline::OdometryOptions odometry = pipeline::OdometryOptions::ForSensor(sequence.sensor());
  if (!flags.config_path.empty()) {
    VLOC_RETURN_IF_ERROR(pipeline::LoadOdometryConfig(flags.config_path, &odometry));
  }
  if (flags.single_thread) odometry.threaded = false;
  Run run;
  run.measure_recovery = !flags.faults.Losses().empty();
  FrameLoopOptions loop_options;
  loop_options.name = flags.mode == "odometry" ? "odometry" : "localize";
  loop_options.first = first;
  loop_options.end = end;
  loop_options.realtime = flags.realtime;
  loop_options.faults = flags.faults;
  if (flags.mode == "odometry") {
    VLOC_ASSIGN_OR_RETURN(
        std::unique_ptr<pipeline::OdometryPipeline> pipe,
        pipeline::OdometryPipeline::Create(odometry, sequence.calibration(), sequence.sensor()));
    run.loop = RunFrameLoop(loop_options, sequence, [&](const pipeline::FedFrame& fed, bool) -> Status {
      if (fed.skipped()) {
        writer->Row(FrameRow(fed, pipeline::FeedStatusName(fed.status), ",,,,,,,,,,"));
        return Status::Ok();
      }
      if (run.measure_recovery) {
        run.gone_through.push_back({fed.frame.index, fed.frame.timestamp_s, {}, {}});
      }
      tracking::FrameOutcome outcome;
      if (fed.status == pipeline::FeedStatus::kUnreadable) {
        outcome = pipe->ProcessUnreadable(fed.frame.index, fed.frame.timestamp_s);
      } else {
        VLOC_ASSIGN_OR_RETURN(outcome, pipe->Process(fed.frame));
      }
      writer->Row(FrameRow(fed, tracking::FrameStateName(outcome.state),
                           std::to_string(outcome.track.num_inliers) + ",0,,,,,,,,,"));
      return Status::Ok();
    });
    const pipeline::OdometryResult result = pipe->Finish();
    // odom is the first tracked frame's camera; the initial pose at that frame places it in the
    // map. Frames before it were not tracked and are not localized.
    size_t start = 0;
    while (start < result.outcomes.size() &&
           result.outcomes[start].state == tracking::FrameState::kNotInitialized) {
      ++start;
    }
    if (start < result.outcomes.size()) {
      const tracking::FrameOutcome& first_tracked = result.outcomes[start];
      const std::optional<Rigid3d> map_from_cam =
          NearestPose(*initial, first_tracked.timestamp_s, 0.05);
      if (!map_from_cam) {
        return InvalidArgument(flags.initial_pose + ": no pose within 0.05 s of the first tracked "
                               "frame (t = " + std::to_string(first_tracked.timestamp_s) + " s)");
      }
      const Rigid3d map_from_odom = *map_from_cam * result.trajectory[start].world_from_cam.Inverse();
      Trajectory trajectory;
      for (size_t i = start; i < result.trajectory.size(); ++i) {
        const StampedPose& p = result.trajectory[i];
        trajectory.push_back({p.timestamp_s, map_from_odom * p.world_from_cam});
        writer->Pose(trajectory.back());
      }
      if (run.measure_recovery) AddPoses(sequence, trajectory, &run);
    }
    run.tracking_ms = result.timings.frame_ms;
    run.wall_s = result.wall_s;
    run.frames = static_cast<int>(run.loop.frames);
    return run;
  }

  pipeline::LocalizerOptions options;
  options.odometry = odometry;
  options.aligner.localization = flags.localization;
  options.aligner.gate_chi2 = flags.gate_chi2;
  options.selection = flags.selection;
  options.threaded = !flags.single_thread;
  // The outputs leave the pipeline as they become final (nothing of them kept in memory): each
  // localized pose to --out, each alignment to the tally and the log.
  pipeline::LocalizerSinks sinks;
  sinks.frame = [&](const pipeline::LocalizerFrame& f, const std::optional<Rigid3d>& map_from_cam) {
    if (map_from_cam) writer->Pose({f.timestamp_s, *map_from_cam});
    if (run.measure_recovery) {
      run.gone_through.push_back(
          {f.index, f.timestamp_s, map_from_cam, sequence.ReferencePoseAt(f.index)});
    }
  };
  sinks.alignment = [&](const pipeline::AlignmentOutcome& a) {
    run.alignments.Add(a);
    writer->Row(AlignmentRow(a));
  };
  VLOC_ASSIGN_OR_RETURN(
      std::unique_ptr<pipeline::LocalizerPipeline> pipe,
      pipeline::LocalizerPipeline::Create(options, sequence.calibration(), sequence.sensor(), *map,
                                          *index, std::move(extract), initial, std::move(sinks)));
  run.loop = RunFrameLoop(loop_options, sequence, [&](const pipeline::FedFrame& fed, bool) -> Status {
    if (fed.skipped()) {
      writer->Row(FrameRow(fed, pipeline::FeedStatusName(fed.status), ",,,,,,,,,,"));
      return Status::Ok();
    }
    pipeline::LocalizerFrame f;
    if (fed.status == pipeline::FeedStatus::kUnreadable) {
      f = pipe->ProcessUnreadable(fed.frame.index, fed.frame.timestamp_s);
    } else {
      VLOC_ASSIGN_OR_RETURN(f, pipe->Process(fed.frame));
      run.tracking_ms.push_back(f.tracking_ms);
    }
    char columns[64];
    std::snprintf(columns, sizeof(columns), ",%d,,,,,,,,%.2f,", f.sent_to_aligner ? 1 : 0,
                  f.tracking_ms);
    writer->Row(FrameRow(fed, tracking::FrameStateName(f.state), columns));
    return Status::Ok();
  });
  pipeline::LocalizerResult result = pipe->Finish();
  run.loop.Stop(result.aligner_status.WithContext("aligner"));
  run.frames = static_cast<int>(run.loop.frames);
  run.wall_s = result.wall_s;
  run.relocalizations = result.relocalizations;
  run.rejected = result.rejected;
  run.sent = result.sent_to_aligner;
  run.dropped = result.dropped;
  return run;
}

Result<Run> RunLearned(const LocalizeFlags& flags, const Sequence& sequence, size_t first,
                       size_t end, const PriorMap& map, const MapIndex& index,
                       ExtractorFunction extract, RunWriter* writer) {
  const SequenceCalibration& calibration = sequence.calibration();
  pipeline::LearnedLocalizer localizer(map, index, calibration.camera, std::move(extract),
                                       flags.localization);
  Run run;
  run.measure_recovery = !flags.faults.Losses().empty();
  FrameLoopOptions loop_options;
  loop_options.name = "learned";
  loop_options.first = first;
  loop_options.end = end;
  loop_options.realtime = flags.realtime;
  loop_options.skip_when_behind = true;
  loop_options.faults = flags.faults;
  Stopwatch wall;
  run.loop =
      RunFrameLoop(loop_options, sequence, [&](const pipeline::FedFrame& fed, bool) -> Status {
        std::optional<Rigid3d> reference;
        if (run.measure_recovery) reference = sequence.ReferencePoseAt(fed.frame.index);
        // One-image localization has no motion to carry a lost frame on: a frame without an image
        // is only logged.
        if (fed.status != pipeline::FeedStatus::kFrame) {
          if (!fed.skipped() && run.measure_recovery) {
            run.gone_through.push_back({fed.frame.index, fed.frame.timestamp_s, {}, reference});
          }
          writer->Row(FrameRow(fed,
                               fed.status == pipeline::FeedStatus::kUnreadable
                                   ? "lost"
                                   : pipeline::FeedStatusName(fed.status),
                               ",,,,,,,,,,"));
          return Status::Ok();
        }
        pipeline::AlignmentOutcome outcome;
        Stopwatch watch;
        VLOC_ASSIGN_OR_RETURN(const std::optional<Rigid3d> map_from_cam,
                              localizer.Process(fed.frame, &outcome));
        run.tracking_ms.push_back(watch.ElapsedMs());
        if (map_from_cam) writer->Pose({fed.frame.timestamp_s, *map_from_cam});
        if (run.measure_recovery) {
          run.gone_through.push_back(
              {fed.frame.index, fed.frame.timestamp_s, map_from_cam, reference});
        }
        writer->Row(AlignmentRow(outcome));
        run.alignments.Add(outcome);
        return Status::Ok();
      });
  run.frames = static_cast<int>(run.loop.frames);
  run.wall_s = wall.ElapsedMs() / 1000.0;
  return run;
}

Status RunLocalize(LocalizeFlags flags) {
  const std::string& mode = flags.mode;
  if (mode != "hierarchical" && mode != "handcrafted" && mode != "learned" && mode != "odometry") {
    return InvalidArgument("--mode must be hierarchical, handcrafted, learned or odometry, not '" +
                           mode + "'");
  }
  if (mode == "odometry" && flags.initial_pose.empty()) {
    return InvalidArgument("--mode odometry needs --initial-pose (odometry cannot find the map)");
  }
  if (mode != "odometry" && flags.map_path.empty()) {
    return InvalidArgument("--mode " + mode + " needs --map");
  }
  VLOC_ASSIGN_OR_RETURN(flags.faults, pipeline::FaultPlan::Parse(flags.inject));
  VLOC_RETURN_IF_ERROR(CheckWritable(flags.out_path));
  if (!flags.stats_path.empty()) VLOC_RETURN_IF_ERROR(CheckWritable(flags.stats_path));
  if (!flags.log_path.empty()) VLOC_RETURN_IF_ERROR(CheckWritable(flags.log_path));
  if (!flags.groundtruth_out.empty()) VLOC_RETURN_IF_ERROR(CheckWritable(flags.groundtruth_out));
  VLOC_ASSIGN_OR_RETURN(Sequence sequence, OpenSequence(flags.sequence_dir));
  if (flags.passes != 1) {
    Result<Sequence> played = sequence.BackAndForth(flags.passes);
    if (!played.ok()) return played.status().WithContext("--passes");
    sequence = std::move(played).value();
  }
  if (!flags.groundtruth_out.empty()) {
    if (sequence.reference_poses().empty()) {
      return InvalidArgument(flags.sequence_dir + ": --groundtruth-out, but the sequence has no "
                             "ground-truth poses");
    }
    VLOC_RETURN_IF_ERROR(
        WriteTrajectory(flags.groundtruth_out, sequence.reference_poses(), TrajectoryFormat::kTum));
  }
  if (mode != "learned" && sequence.sensor() == SensorType::kMono) {
    return InvalidArgument(flags.sequence_dir + ": --mode " + mode +
                           " needs a stereo or RGB-D sequence (mono: --mode learned)");
  }
  if (flags.first_frame < 0 || static_cast<size_t>(flags.first_frame) >= sequence.size()) {
    return InvalidArgument("--first-frame " + std::to_string(flags.first_frame) + " is outside " +
                           flags.sequence_dir + "'s " + std::to_string(sequence.size()) + " frames");
  }
  const size_t first = static_cast<size_t>(flags.first_frame);
  size_t end = sequence.size();
  if (flags.max_frames >= 0 && first + static_cast<size_t>(flags.max_frames) < end) {
    end = first + static_cast<size_t>(flags.max_frames);
  }

  VLOC_ASSIGN_OR_RETURN(const std::optional<Trajectory> initial, InitialPoses(flags, sequence));
  PriorMap map;
  std::unique_ptr<MapIndex> index;
  ExtractorFunction extract;
  if (mode != "odometry") {
    VLOC_ASSIGN_OR_RETURN(map, LoadMap(flags.map_path));
    if (map.points().empty() || map.keyframes().empty()) {
      return InvalidArgument(flags.map_path + ": the map is empty");
    }
    for (const pipeline::Fault& hole : flags.faults.MapHoles()) {
      const size_t points = map.points().size();
      Result<PriorMap> holed = WithoutKeyframes(map, hole.first, hole.last);
      if (!holed.ok()) {
        return holed.status().WithContext("--inject " + hole.ToString() + ": " + flags.map_path);
      }
      map = std::move(holed).value();
      spdlog::warn("localize: injected {}: {} keyframes and {} of {} points deleted from the map",
                   hole.ToString(), hole.last - hole.first + 1, points - map.points().size(),
                   points);
    }
    const std::string& model = map.metadata().feature_model;
    if (mode == "handcrafted" && model != "orb") {
      return InvalidArgument(flags.map_path + " holds " + model +
                             " features; --mode handcrafted needs an ORB map (vloc map build "
                             "--features orb)");
    }
    if (flags.features.name.empty()) flags.features.name = model;
    if (flags.features.name != model) {
      return InvalidArgument(flags.map_path + " holds " + model + " features, not " +
                             flags.features.name + " (--features)");
    }
    VLOC_RETURN_IF_ERROR(flags.localization.Validate());
    index = std::make_unique<MapIndex>(map);
    VLOC_ASSIGN_OR_RETURN(extract, MakeExtractorByName(flags.features));
    if (flags.faults.AlignerSlowdown() > 1.0) {
      extract = Slowed(std::move(extract), flags.faults.AlignerSlowdown());
    }
  }

  InstallStopSignalHandlers();
  VLOC_ASSIGN_OR_RETURN(RunWriter writer, RunWriter::Open(flags.out_path, flags.log_path));
  Result<Run> run = mode == "learned"
                        ? RunLearned(flags, sequence, first, end, map, *index, extract, &writer)
                        : RunTracked(flags, sequence, first, end, index ? &map : nullptr,
                                     index.get(), extract, initial, &writer);
  if (!run.ok()) return run.status();  // nothing written: the writer removes its temporaries
  VLOC_RETURN_IF_ERROR(writer.Commit());
  const std::vector<pipeline::FaultRecovery> recoveries =
      pipeline::MeasureRecovery(flags.faults, run->gone_through);

  const AlignmentTally& alignments = run->alignments;
  const int aligned = alignments.keyframes, accepted = alignments.accepted;
  const int failed = alignments.failed, global = alignments.global;
  const LatencySummary tracking = Summarize(run->tracking_ms);
  const LatencySummary aligner = Summarize(alignments.ms);
  const double fps = run->wall_s > 0 ? run->frames / run->wall_s : 0.0;
  const double first_localized_s =
      writer.localized() == 0
          ? -1.0
          : writer.first_localized_s() - sequence.frame_record(first).timestamp_s;
  std::printf("%-22s %s\n", "mode", mode.c_str());
  std::printf("%-22s %zu of %d (first after %.1f s)\n", "localized frames", writer.localized(),
              run->frames, first_localized_s);
  std::printf("%-22s %.1f\n", "frames per second", fps);
  std::printf("%-22s %.1f median, %.1f p99\n",
              mode == "learned" ? "frame ms" : "tracking ms", tracking.median, tracking.p99);
  if (mode != "odometry") {
    std::printf("%-22s %d (%d keyframes, %d global), %d accepted, %d rejected, %d failed\n",
                "alignments", alignments.count, aligned, global, accepted, run->rejected, failed);
    std::printf("%-22s %.1f median, %.1f p99\n", "aligner ms", aligner.median, aligner.p99);
  }
  if (mode == "hierarchical" || mode == "handcrafted") {
    std::printf("%-22s %d\n", "relocalizations", run->relocalizations);
  }
  if (flags.realtime) {
    std::printf("%-22s %d late, %d skipped\n", "real time", run->loop.late_frames,
                run->loop.behind_skipped);
  }
  std::vector<double> recovery_s;
  for (const pipeline::FaultRecovery& r : recoveries) {
    if (r.recovered) recovery_s.push_back(r.recovery_s);
  }
  const LatencySummary recovery = Summarize(recovery_s);
  if (!recoveries.empty()) {
    std::printf("%-22s %zu of %zu losses, %.1f s median, %.1f s max\n", "recovered",
                recovery_s.size(), recoveries.size(), recovery.median, recovery.max);
  }
  if (!flags.stats_path.empty()) {
    nlohmann::ordered_json j;
    j["mode"] = mode;
    j["sequence"] = sequence.info().name;
    j["map"] = flags.map_path;
    j["features"] = flags.features.name;
    j["frames"] = run->frames;
    j["localized_frames"] = writer.localized();
    j["first_localized_s"] = first_localized_s;
    j["fps"] = fps;
    j["relocalizations"] = run->relocalizations;
    j["keyframes_aligned"] = aligned;
    j["alignments"] = alignments.count;
    j["alignments_accepted"] = accepted;
    j["alignments_failed"] = failed;
    j["alignments_global"] = global;
    j["associations_rejected"] = run->rejected;
    j["aligner_items_sent"] = run->sent;
    j["aligner_items_dropped"] = run->dropped;
    j["aligner_rate_hz"] = run->wall_s > 0 ? alignments.count / run->wall_s : 0.0;
    j["realtime"] = flags.realtime;
    j["late_frames"] = run->loop.late_frames;
    j["skipped_frames"] = run->loop.behind_skipped;
    AddRunEndJson(run->loop, &j);
    if (!recoveries.empty()) {
      nlohmann::ordered_json f;
      f["losses"] = recoveries.size();
      f["recovered"] = recovery_s.size();
      f["rate"] = static_cast<double>(recovery_s.size()) / static_cast<double>(recoveries.size());
      f["recovery_s"] = {{"median", recovery.median}, {"max", recovery.max}};
      nlohmann::ordered_json items = nlohmann::ordered_json::array();
      for (const pipeline::FaultRecovery& r : recoveries) {
        nlohmann::ordered_json item;
        item["fault"] = r.fault.ToString();
        item["recovered"] = r.recovered;
        if (r.recovered) {
          item["frame"] = r.frame;
          item["recovery_s"] = r.recovery_s;
          if (r.error_m >= 0) item["error_m"] = r.error_m;
        }
        items.push_back(std::move(item));
      }
      f["items"] = std::move(items);
      j["fault_recovery"] = std::move(f);
    }
    j["tracking_ms"] = LatencyJson(run->tracking_ms);
    j["aligner_ms"] = LatencyJson(alignments.ms);
    VLOC_RETURN_IF_ERROR(WriteFileAtomically(flags.stats_path, j.dump(2) + "\n"));
  }
  return run->loop.status;
}

}  // namespace

void RegisterLocalizeCommand(CLI::App& root, CommandTable& table) {
  auto flags = std::make_shared<LocalizeFlags>();
  CLI::App* c = table.Add(root, "localize",
                          "Localize a stereo or RGB-D recording in a prior map: ORB tracking every "
                          "frame, learned features on a few keyframes (the paper's hierarchical "
                          "localizer), or a baseline",
                          [flags]() { return RunLocalize(*flags); });
  c->add_option("--map", flags->map_path, "Prior map (.vmap; not needed for --mode odometry)");
  c->add_option("--sequence", flags->sequence_dir, "Sequence folder")->required();
  c->add_option("--out", flags->out_path, "map_from_cam of every localized frame (TUM)")->required();
  c->add_option("--mode", flags->mode,
                "hierarchical (default), handcrafted (ORB map), learned (one-image localization "
                "every frame), odometry (drift, needs --initial-pose)");
  c->add_option("--stats", flags->stats_path, "Statistics and latencies (JSON)");
  c->add_option("--log", flags->log_path,
                "CSV, one row per frame and per alignment: kind, index, timestamp_s, state, "
                "tracking_inliers, sent_to_aligner, global, keypoints, map_inliers, visible_points, "
                "chi2, correction_m, correction_deg, time_ms, reason");
  c->add_option("--config", flags->config_path,
                "YAML odometry options over the sensor's defaults (as vloc odometry --config)");
  c->add_flag("--realtime", flags->realtime,
              "Feed frames at their timestamps' pace; report the frames that started late");
  c->add_option("--initial-pose", flags->initial_pose,
                "first-groundtruth (the sequence's), or a TUM file of map_from_cam poses: the one "
                "at the first tracked frame places the run (baselines; hierarchical finds itself "
                "without)");
  c->add_option("--first-frame", flags->first_frame,
                "Start at this frame (0-based; a cold start anywhere in the recording)");
  c->add_option("--max-frames", flags->max_frames, "Process at most N frames");
  c->add_flag("--single-thread", flags->single_thread,
              "Mapper and aligner inline (deterministic, slower)");
  c->add_option("--align-interval", flags->selection.min_interval_s,
                "Aligner: a keyframe at least this often, seconds")
      ->capture_default_str();
  c->add_option("--align-distance", flags->selection.min_distance_m,
                "Aligner: a keyframe at least every this many metres driven")
      ->capture_default_str();
  c->add_option("--gate-chi2", flags->gate_chi2,
                "Aligner: chi-square bound of an association against odom_from_map (6 DOF)")
      ->capture_default_str();
  c->add_option("--inject", flags->inject,
                "Test faults applied to frames as they are read (as vloc odometry --inject), "
                "slow-aligner[=F]: learned features F times slower (default 10), and "
                "map-hole:A-B: the map's keyframes A-B and their points deleted");
  c->add_option("--passes", flags->passes,
                "Drive the recording back and forth this many times (a soak run; default 1)");
  c->add_option("--groundtruth-out", flags->groundtruth_out,
                "Write the reference poses of the frames as played (with --passes) here (TUM)");
  AddExtractorOptions(c, &flags->features,
                      "Learned features of the aligner (default: the map's; must equal it)");
}

}  // namespace vloc::apps
