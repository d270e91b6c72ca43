#include "frame_loop.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <exception>
#include <thread>

#include "vloc/util/memory.h"
#include "vloc/util/progress.h"

namespace vloc::apps {

std::chrono::steady_clock::time_point RealtimeClock::Due(double timestamp_s) const {
  return start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(timestamp_s - first_s_));
}

bool RealtimeClock::WaitFor(double timestamp_s, double period_s) {
  if (!started_) {
    started_ = true;
    first_s_ = timestamp_s;
    start_ = std::chrono::steady_clock::now();
  }
  if (!realtime_) return false;
  const auto due = Due(timestamp_s);
  const auto now = std::chrono::steady_clock::now();
  if (now < due) {
    // In slices, so that Ctrl-C is seen during a long gap between timestamps.
    constexpr auto kSlice = std::chrono::milliseconds(50);
    while (StopSignal() == 0 && std::chrono::steady_clock::now() + kSlice < due) {
      std::this_thread::sleep_for(kSlice);
    }
    if (StopSignal() == 0) std::this_thread::sleep_until(due);
    return false;
  }
  return std::chrono::duration<double>(now - due).count() > period_s;
}

bool RealtimeClock::Behind(double timestamp_s) const {
  return realtime_ && started_ && std::chrono::steady_clock::now() > Due(timestamp_s);
}

double FramePeriod(const Sequence& sequence) {
  if (sequence.size() < 2) return 0.1;
  const double span = sequence.duration_s();
  return span > 0 ? span / static_cast<double>(sequence.size() - 1) : 0.1;
}

void LoopOutcome::Stop(const Status& error) {
  if (!completed || error.ok()) return;
  completed = false;
  stop_reason = error.message();
  status = error;
}

LoopOutcome RunFrameLoop(const FrameLoopOptions& options, const Sequence& sequence,
                         const ProcessFrame& process) {
  LoopOutcome outcome;
  outcome.memory_every_frames = options.memory_every_frames;
  pipeline::FrameFeed feed(sequence, options.faults);
  RealtimeClock clock(options.realtime);
  const double period_s = FramePeriod(sequence);
  ProgressBar progress(options.name, static_cast<long long>(options.end - options.first));
  for (size_t i = options.first; i < options.end; ++i) {
    if (StopSignal() != 0) {
      outcome.Stop(Status(StatusCode::kCancelled,
                          std::string("interrupted by ") + StopSignalName(StopSignal()) + " after " +
                              std::to_string(outcome.frames) + " of " +
                              std::to_string(options.end - options.first) + " frames"));
      break;
    }
    ++outcome.frames;
    progress.Update(static_cast<long long>(outcome.frames));
    if (options.memory_every_frames > 0 && outcome.frames % options.memory_every_frames == 0) {
      outcome.memory.push_back({outcome.frames, ResidentMemoryMb()});
    }
    if (options.skip_when_behind && i + 1 < options.end &&
        clock.Behind(sequence.timestamp_s(i + 1))) {
      ++outcome.behind_skipped;
      continue;
    }
    for (const pipeline::Fault& fault : options.faults.faults) {
      if (!fault.OnFrames() || fault.first != i) continue;
      spdlog::warn("{}: frame {}: injected {}{}", options.name, i, FaultKindName(fault.kind),
                   fault.last > fault.first ? " (to frame " + std::to_string(fault.last) + ")" : "");
    }
    const pipeline::FedFrame fed = feed.Read(i);
    if (fed.status == pipeline::FeedStatus::kUnreadable) {
      spdlog::warn("{}: {}; a lost frame", options.name, fed.problem);
    } else if (fed.status == pipeline::FeedStatus::kOutOfOrder) {
      spdlog::warn("{}: {}", options.name, fed.problem);
    }
    if (fed.Injected(pipeline::FaultKind::kFatal)) {
      outcome.Stop(Internal("frame " + std::to_string(i) + ": injected fatal error"));
      break;
    }
    if (fed.Injected(pipeline::FaultKind::kInterrupt)) std::raise(SIGINT);
    const bool late = fed.status != pipeline::FeedStatus::kOutOfOrder &&
                      clock.WaitFor(fed.frame.timestamp_s, period_s);
    if (late) ++outcome.late_frames;
    Status status;
    try {
      status = process(fed, late);
    } catch (const std::exception& error) {
      status = Internal(std::string("internal error: ") + error.what());
    }
    if (!status.ok()) {
      outcome.Stop(status.WithContext("frame " + std::to_string(i)));
      break;
    }
  }
  progress.Finish();
  if (outcome.memory.empty() || outcome.memory.back().frames != outcome.frames) {
    outcome.memory.push_back({outcome.frames, ResidentMemoryMb()});
  }
  outcome.feed = feed.counts();
  return outcome;
}

void AddRunEndJson(const LoopOutcome& outcome, nlohmann::ordered_json* stats) {
  nlohmann::ordered_json& j = *stats;
  j["completed"] = outcome.completed;
  j["stop_reason"] = outcome.stop_reason;
  j["unreadable_frames"] = outcome.feed.unreadable;
  j["repeated_frames"] = outcome.feed.repeated;
  j["out_of_order_frames"] = outcome.feed.out_of_order;
  j["dropped_frames"] = outcome.feed.dropped;
  if (!outcome.feed.injected.empty()) j["injected"] = outcome.feed.injected;
  nlohmann::ordered_json memory;
  memory["every_frames"] = outcome.memory_every_frames;
  double max_mb = 0.0;
  nlohmann::json samples = nlohmann::json::array();
  for (const MemorySample& sample : outcome.memory) {
    samples.push_back({sample.frames, std::round(sample.resident_mb * 10.0) / 10.0});
    max_mb = std::max(max_mb, sample.resident_mb);
  }
  if (!outcome.memory.empty()) {
    memory["first"] = outcome.memory.front().resident_mb;
    memory["max"] = max_mb;
    memory["last"] = outcome.memory.back().resident_mb;
  }
  memory["samples"] = std::move(samples);
  j["resident_mb"] = std::move(memory);
}

std::string CsvField(std::string text) {
  for (char& c : text) {
    if (c == ',' || c == '\n' || c == '\r') c = ';';
  }
  return text;
}

}  // namespace vloc::apps
