#pragma once

// Reading a recording's frames for a run that must not stop at one bad frame (issue 16): a
// robot's localizer meets a truncated image, a missing file or a clock that steps back, and goes
// on. FrameFeed::Read never fails; it says what the frame is:
//   - kFrame: decoded, to be tracked;
//   - kUnreadable: an image (left, right or depth) is missing, truncated, undecodable or of the
//     wrong size (Sequence::LoadFrame's error). The run tracks it as a lost frame without an
//     image (OdometryPipeline::ProcessUnreadable), so the odometry keeps a pose for it;
//   - kOutOfOrder: its timestamp is not after that of the last frame fed (a repeated or backwards
//     timestamp). It is skipped: it is neither read nor tracked and has no pose, since a
//     trajectory must stay ordered in time (its motion model and every evaluation need that).
// `problem` is one line naming the file or the timestamps, for the warning and the log.

#include <optional>
#include <string>

#include "vloc/dataset/sequence.h"

namespace vloc::pipeline {

enum class FeedStatus { kFrame, kUnreadable, kOutOfOrder };
const char* FeedStatusName(FeedStatus status);  // "frame", "unreadable", "out_of_order"

struct FedFrame {
  FeedStatus status = FeedStatus::kFrame;
  Frame frame;          // kFrame: the images; otherwise the index and timestamp only
  std::string problem;  // not kFrame: why, in one line
};

struct FeedCounts {
  int unreadable = 0;
  int out_of_order = 0;
};

class FrameFeed {
 public:
  // `sequence` must outlive the feed.
  explicit FrameFeed(const Sequence& sequence) : sequence_(sequence) {}

  // Frame `index` of the sequence (< size(); indices increase from call to call).
  FedFrame Read(size_t index);

  const FeedCounts& counts() const { return counts_; }

 private:
  const Sequence& sequence_;
  std::optional<double> last_timestamp_s_;  // of the last frame fed (kFrame or kUnreadable)
  FeedCounts counts_;
};

}  // namespace vloc::pipeline
