// vloc odometry: ORB visual odometry (tracking + local mapping) over a stereo or RGB-D sequence.
//
//   vloc odometry --sequence DIR --out traj.txt [--keyframes kf.txt] [--stats stats.json]
//                 [--format auto|euroc|kitti|tum|4seasons|vloc] [--max-frames N]
//                 [--features N] [--single-thread] [--log frames.csv] [--config FILE]
//                 [--realtime] [--inject FAULTS]
//
// --out: the pose of every frame, TUM format, camera-to-odom where odom is the camera of the
// first frame that could start a map. --keyframes: the keyframes' final poses, same format.
// --stats: JSON
//   { "sequence": name, "sensor": "stereo"|"rgbd", "frames": N, "fps": frames per wall second,
//     "keyframes": inserted, "keyframes_kept": not culled, "losses": N, "new_maps": N,
//     "completed": false when a signal or a fatal error ended the run (the outputs then hold
//     the frames before it), "stop_reason": why, "unreadable_frames": frames whose images could
//     not be read (tracked as lost frames), "out_of_order_frames": frames skipped for a
//     timestamp not after the previous one, "dropped_frames" (--inject drop), "injected":
//     {fault: frames} (--inject), "lost_frames": N, "tracking_ms": {median, p99, mean, max},
//     "stages_ms": { "extraction", "stereo", "tracking", "pose_optimisation", "local_ba",
//                    "mapper", "handoff_wait": {median, p99, mean, max, count} },
//     "local_ba_residual": {"rms_px", "observations", "beyond_bound"} }
// tracking_ms is the whole per-frame time on the tracking thread (extraction to keyframe
// decision); local_ba and mapper run on the mapper thread, per keyframe. local_ba_residual: every
// local BA's observations at its final estimate, summed over the run, chi-square truncated at the
// 95 % bound (optim::BundleResidualStats): RMS per residual row in octave pixels, the count, and
// those beyond the bound (counted at it).
// --config: YAML read into the options (pipeline/odometry_config.h); unknown keys are errors.

#include <cstdio>
#include <memory>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "odometry_command.h"

#include "command_table.h"
#include "frame_loop.h"
#include "latency_json.h"
#include "vloc/dataset/open_sequence.h"
#include "vloc/dataset/trajectory_io.h"
#include "vloc/pipeline/odometry_config.h"
#include "vloc/pipeline/odometry_pipeline.h"
#include "vloc/util/file.h"
#include "vloc/util/timer.h"

namespace vloc::apps {
namespace {

struct OdometryFlags {
  OdometryInputFlags input;
  std::string out_path;
  std::string keyframes_path;
  std::string stats_path;
  std::string log_path;
  bool single_thread = false;
  bool realtime = false;
  std::string inject;
};

}  // namespace

Result<OdometryInput> OpenOdometryInput(const OdometryInputFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(const SequenceFormat parsed, ParseSequenceFormatName(flags.format));
  VLOC_ASSIGN_OR_RETURN(Sequence sequence, OpenSequence(flags.sequence_dir, parsed));
  if (sequence.sensor() == SensorType::kMono) {
    return InvalidArgument(flags.sequence_dir + ": odometry needs a stereo or RGB-D sequence");
  }
  pipeline::OdometryOptions options = pipeline::OdometryOptions::ForSensor(sequence.sensor());
  if (!flags.config_path.empty()) {
    VLOC_RETURN_IF_ERROR(pipeline::LoadOdometryConfig(flags.config_path, &options));
  }
  if (flags.features < 0) return InvalidArgument("--features must be > 0");
  if (flags.features > 0) options.frame.orb.num_features = flags.features;
  size_t frames = sequence.size();
  if (flags.max_frames >= 0 && static_cast<size_t>(flags.max_frames) < frames) {
    frames = static_cast<size_t>(flags.max_frames);
  }
  return OdometryInput{std::move(sequence), std::move(options), frames};
}

void AddOdometryInputOptions(CLI::App* command, OdometryInputFlags* flags) {
  command->add_option("--format", flags->format,
                      "auto, euroc, kitti, tum, 4seasons or vloc (default auto: detect)");
  command->add_option("--max-frames", flags->max_frames, "Process at most the first N frames");
  command->add_option("--features", flags->features,
                      "ORB features per image (default: 1000 RGB-D, 1200 stereo)");
}

namespace {

// One row of --log for a frame that was not tracked (out of order, dropped), with the reason.
std::string SkippedRow(const pipeline::FedFrame& fed) {
  char line[80];
  std::snprintf(line, sizeof(line), "%zu,%.6f,%s,,,,,,,,,,,", fed.frame.index,
                fed.frame.timestamp_s, pipeline::FeedStatusName(fed.status));
  return line + CsvField(fed.problem) + "\n";
}

std::string OutcomeRow(const tracking::FrameOutcome& outcome, const std::string& reason) {
  char line[200];
  const tracking::KeyframeDecisionInput& kf = outcome.keyframe_input;
  std::snprintf(line, sizeof(line), "%zu,%.6f,%s,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,", outcome.index,
                outcome.timestamp_s, tracking::FrameStateName(outcome.state),
                outcome.track.last_frame_matches, outcome.track.local_map_in_view,
                outcome.track.local_map_matches, outcome.track.num_inliers,
                outcome.track.map_inliers, kf.reference_points, kf.close_tracked,
                kf.close_untracked, kf.mapper_queue, outcome.is_keyframe ? 1 : 0);
  return line + CsvField(reason) + "\n";
}

Status RunOdometry(const OdometryFlags& flags) {
  for (const std::string* path :
       {&flags.out_path, &flags.keyframes_path, &flags.stats_path, &flags.log_path}) {
    if (!path->empty()) VLOC_RETURN_IF_ERROR(CheckWritable(*path));
  }
  VLOC_ASSIGN_OR_RETURN(pipeline::FaultPlan faults, pipeline::FaultPlan::Parse(flags.inject));
  VLOC_ASSIGN_OR_RETURN(OdometryInput input, OpenOdometryInput(flags.input));
  const Sequence& sequence = input.sequence;
  pipeline::OdometryOptions& options = input.options;
  if (flags.single_thread) options.threaded = false;
  VLOC_ASSIGN_OR_RETURN(std::unique_ptr<pipeline::OdometryPipeline> odometry,
                        pipeline::OdometryPipeline::Create(options, sequence.calibration(),
                                                           sequence.sensor()));
  const size_t count = input.frames;
  int lost_frames = 0;
  std::string log = "index,timestamp_s,state,last_frame_matches,local_map_in_view,local_map_matches,"
                    "inliers,map_inliers,reference_points,close_tracked,close_untracked,mapper_queue,"
                    "keyframe,reason\n";
  FrameLoopOptions loop;
  loop.name = "odometry";
  loop.end = count;
  loop.realtime = flags.realtime;
  loop.faults = std::move(faults);
  InstallStopSignalHandlers();
  const LoopOutcome run =
      RunFrameLoop(loop, sequence, [&](const pipeline::FedFrame& fed, bool) -> Status {
        if (fed.skipped()) {
          log += SkippedRow(fed);
          return Status::Ok();
        }
        tracking::FrameOutcome outcome;
        if (fed.status == pipeline::FeedStatus::kUnreadable) {
          outcome = odometry->ProcessUnreadable(fed.frame.index, fed.frame.timestamp_s);
        } else {
          VLOC_ASSIGN_OR_RETURN(outcome, odometry->Process(fed.frame));
        }
        if (outcome.state == tracking::FrameState::kLost ||
            outcome.state == tracking::FrameState::kNotInitialized) {
          ++lost_frames;
        }
        log += OutcomeRow(outcome, fed.problem);
        return Status::Ok();
      });
  const pipeline::OdometryResult result = odometry->Finish();
  const size_t frames = run.frames;
  const double fps = result.wall_s > 0 ? frames / result.wall_s : 0.0;
  VLOC_RETURN_IF_ERROR(WriteTrajectory(flags.out_path, result.trajectory, TrajectoryFormat::kTum));
  if (!flags.keyframes_path.empty()) {
    VLOC_RETURN_IF_ERROR(
        WriteTrajectory(flags.keyframes_path, result.keyframes, TrajectoryFormat::kTum));
  }
  const LatencySummary frame_latency = Summarize(result.timings.frame_ms);
  std::printf("%zu frames, %.1f fps, tracking %.2f ms median / %.2f ms p99, %d keyframes "
              "(%zu kept), %d losses, %d lost frames (%d unreadable), %d skipped\n",
              frames, fps, frame_latency.median, frame_latency.p99, result.keyframes_inserted,
              result.keyframes.size(), result.losses, lost_frames, run.feed.unreadable,
              run.feed.out_of_order);
  if (!flags.log_path.empty()) VLOC_RETURN_IF_ERROR(WriteFileAtomically(flags.log_path, log));
  if (!flags.stats_path.empty()) {
    nlohmann::ordered_json j;
    j["sequence"] = sequence.info().name;
    j["sensor"] = SensorTypeName(sequence.sensor());
    j["frames"] = frames;
    j["fps"] = fps;
    AddRunEndJson(run, &j);
    j["keyframes"] = result.keyframes_inserted;
    j["keyframes_kept"] = result.keyframes.size();
    j["losses"] = result.losses;
    j["new_maps"] = result.new_maps;
    j["lost_frames"] = lost_frames;
    j["tracking_ms"] = LatencyJson(result.timings.frame_ms);
    nlohmann::ordered_json stages;
    stages["extraction"] = LatencyJson(result.timings.extraction_ms);
    stages["stereo"] = LatencyJson(result.timings.stereo_ms);
    stages["tracking"] = LatencyJson(result.timings.tracking_ms);
    stages["pose_optimisation"] = LatencyJson(result.timings.pose_optimisation_ms);
    stages["local_ba"] = LatencyJson(result.timings.local_ba_ms);
    stages["mapper"] = LatencyJson(result.timings.mapper_ms);
    stages["handoff_wait"] = LatencyJson(result.timings.handoff_wait_ms);
    j["stages_ms"] = stages;
    const optim::BundleResidualStats& residuals = result.local_ba_residuals;
    j["local_ba_residual"] = {{"rms_px", residuals.RmsPx()},
                              {"observations", residuals.observations},
                              {"beyond_bound", residuals.beyond_bound}};
    VLOC_RETURN_IF_ERROR(WriteFileAtomically(flags.stats_path, j.dump(2) + "\n"));
  }
  return run.status;
}

}  // namespace

void RegisterOdometryCommands(CLI::App& root, CommandTable& table) {
  auto flags = std::make_shared<OdometryFlags>();
  auto readout = std::make_shared<RegisteredSubcommand>();
  CLI::App* command = table.Add(root, "odometry",
                                "ORB visual odometry (tracking + local mapping) of a stereo or "
                                "RGB-D sequence; `odometry estimate-readout` estimates a "
                                "rolling-shutter readout",
                                [flags, readout]() {
                                  if (readout->command->parsed()) return readout->action();
                                  return RunOdometry(*flags);
                                });
  *readout = RegisterOdometryReadoutCommand(*command, table);
  command->add_option("--sequence", flags->input.sequence_dir, "Sequence folder")->required();
  command->add_option("--out", flags->out_path, "Trajectory of every frame (TUM)")->required();
  command->add_option("--keyframes", flags->keyframes_path, "Keyframe poses (TUM)");
  command->add_option("--config", flags->input.config_path,
                      "YAML options over the sensor's defaults (configs/odometry_*.yaml); "
                      "--features and --single-thread override it");
  command->add_option("--stats", flags->stats_path, "Statistics and latencies (JSON)");
  command->add_option("--log", flags->log_path,
                      "Per-frame CSV: index, timestamp_s, state, last_frame_matches, "
                      "local_map_in_view, local_map_matches, inliers, map_inliers, "
                      "reference_points, close_tracked, close_untracked, mapper_queue, keyframe, "
                      "reason (why a frame was unreadable or skipped)");
  AddOdometryInputOptions(command, &flags->input);
  command->add_flag("--realtime", flags->realtime,
                    "Feed frames at their timestamps' pace, as a live camera (the mapper gets the "
                    "frame period; ORB-SLAM's examples do the same)");
  command->add_flag("--single-thread", flags->single_thread,
                    "Run the local mapper inline (deterministic, slower per frame)");
  command->add_option("--inject", flags->inject,
                      "Test faults applied to frames as they are read, e.g. "
                      "black:80-85,overexposed:120,frozen:130-140,drop:150-160,unreadable:170,"
                      "missing:171,missing-right:175,time-jump:180=1,time-back:190,interrupt:195,"
                      "fatal:199 (pipeline/fault_injection.h)");
}

}  // namespace vloc::apps
