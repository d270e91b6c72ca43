#pragma once

// The frame loop that `vloc odometry` and `vloc localize` share (issue 16, "Reliability"):
//   - frames are read through pipeline::FrameFeed, so a frame that cannot be read is a lost
//     frame (one warning line naming the file and problem) and a frame whose timestamp is not
//     after the last one is skipped (one warning line), and the run goes on;
//   - --realtime paces frames at their timestamps (RealtimeClock);
//   - the run ends early at SIGINT / SIGTERM (Ctrl-C; the handler only sets a flag that the loop
//     reads between frames) or at a fatal error of a frame; the command then still writes what
//     it computed, with "completed": false and the reason in its stats (AddRunEndJson), and
//     returns LoopOutcome::status: kCancelled for a signal (exit code 128 + the signal's
//     number, stop_signal.h), the error's own otherwise.

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stop_signal.h"
#include "vloc/dataset/sequence.h"
#include "vloc/pipeline/frame_feed.h"
#include "vloc/util/status.h"

namespace vloc::apps {

// Feeding frames as a live camera delivers them: frame i is not processed before its timestamp,
// counted from the first frame's (ORB-SLAM's examples wait the same way).
class RealtimeClock {
 public:
  explicit RealtimeClock(bool realtime) : realtime_(realtime) {}
  // Sleeps until `timestamp_s` is due (or a stop signal arrives); true when it is already more
  // than `period_s` past.
  bool WaitFor(double timestamp_s, double period_s);
  // Whether `timestamp_s` is already past (always false when not real time).
  bool Behind(double timestamp_s) const;

 private:
  std::chrono::steady_clock::time_point Due(double timestamp_s) const;

  bool realtime_;
  bool started_ = false;
  double first_s_ = 0.0;
  std::chrono::steady_clock::time_point start_;
};

// The mean frame interval of the sequence (0.1 s when it cannot tell).
double FramePeriod(const Sequence& sequence);

struct FrameLoopOptions {
  std::string name;  // of the progress bar
  size_t first = 0;  // frames [first, end) of the sequence
  size_t end = 0;
  bool realtime = false;
  // Real time: a frame that is already past when the one before finished is skipped, unread
  // (the learned-every-frame mode, which cannot keep up).
  bool skip_when_behind = false;
  pipeline::FaultPlan faults;  // --inject; each fault is logged at its first frame
  // The process's resident memory is sampled every this many frames (and after the last).
  size_t memory_every_frames = 100;
};

struct MemorySample {
  size_t frames = 0;  // gone through when sampled
  double resident_mb = 0.0;
};

struct LoopOutcome {
  size_t frames = 0;  // frames of [first, end) gone through, skipped ones included
  int late_frames = 0;     // real time: frames that started more than a frame period late
  int behind_skipped = 0;  // skip_when_behind: frames skipped to keep up
  pipeline::FeedCounts feed;
  bool completed = true;
  std::string stop_reason;  // why the run ended early; empty when completed
  Status status;            // what the command returns once it has written its outputs
  std::vector<MemorySample> memory;
  size_t memory_every_frames = 0;
  // Ends the run early (when it has not ended yet): a fatal error after the loop, e.g. a
  // pipeline's Finish.
  void Stop(const Status& error);
};

// Runs `process` on every frame the feed reads in [first, end), in order: decoded, unreadable
// out of order or dropped (FedFrame::status; the loop has logged the problem). An error of
// `process`, an exception it throws, a stop signal or an injected fatal error ends the loop; the
// outcome says why. An injected interrupt raises SIGINT before its frame is processed.
using ProcessFrame = std::function<Status(const pipeline::FedFrame& fed, bool late)>;
LoopOutcome RunFrameLoop(const FrameLoopOptions& options, const Sequence& sequence,
                         const ProcessFrame& process);

// The run's end and its frame problems in the stats: "completed", "stop_reason",
// "unreadable_frames" ("repeated_frames" of them the same images as the frame before),
// "out_of_order_frames", "dropped_frames", with --inject "injected":
// {fault: frames it touched}, and "resident_mb": {"every_frames", "first", "max", "last",
// "samples": [[frames, MiB], ...]}.
void AddRunEndJson(const LoopOutcome& outcome, nlohmann::ordered_json* stats);

// `text` as one CSV field: commas and line breaks become ';'.
std::string CsvField(std::string text);

}  // namespace vloc::apps
