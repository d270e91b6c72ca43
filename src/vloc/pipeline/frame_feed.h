#pragma once

// Reading a recording's frames for a run that must not stop at one bad frame (issue 16): a
// robot's localizer meets a truncated image, a missing file or a clock that steps back, and goes
// on. FrameFeed::Read never fails; it says what the frame is:
//   - kFrame: decoded, to be tracked;
//   - kUnreadable: an image (left, right or depth) is missing, truncated, undecodable or of the
//     wrong size (Sequence::LoadFrame's error), or the images are byte for byte those of the
//     frame before (a stalled camera driver: a real sensor's noise never repeats; uniform images
//     such as black ones excepted). The run tracks it as a lost frame without an image
//     (OdometryPipeline::ProcessUnreadable), so the odometry carries its motion on instead of
//     standing still;
//   - kOutOfOrder: its timestamp is not after that of the last frame fed (a repeated or backwards
//     timestamp). It is skipped: it is neither read nor tracked and has no pose, since a
//     trajectory must stay ordered in time (its motion model and every evaluation need that);
//   - kDropped: an injected drop, never delivered.
// `problem` is one line naming the file or the timestamps, for the warning and the log.
// With a FaultPlan (fault_injection.h) the faults are applied as the frames are read; `injected`
// names those of each frame, and the counts say how many frames each fault touched.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vloc/dataset/sequence.h"
#include "vloc/pipeline/fault_injection.h"

namespace vloc::pipeline {

enum class FeedStatus { kFrame, kUnreadable, kOutOfOrder, kDropped };
// "frame", "unreadable", "out_of_order", "dropped".
const char* FeedStatusName(FeedStatus status);

struct FedFrame {
  FeedStatus status = FeedStatus::kFrame;
  Frame frame;          // kFrame: the images; otherwise the index and timestamp only
  std::string problem;  // not kFrame: why, in one line
  std::vector<FaultKind> injected;  // the faults applied to this frame
  // Neither tracked nor in the trajectory (out of order or dropped).
  bool skipped() const { return status == FeedStatus::kOutOfOrder || status == FeedStatus::kDropped; }
  bool Injected(FaultKind kind) const;
};

struct FeedCounts {
  int unreadable = 0;
  int out_of_order = 0;
  int dropped = 0;
  int repeated = 0;  // of the unreadable: the same images as the frame before
  std::map<std::string, int> injected;  // frames per fault (FaultKindName)
};

class FrameFeed {
 public:
  // `sequence` must outlive the feed.
  explicit FrameFeed(const Sequence& sequence, FaultPlan faults = {})
      : sequence_(sequence), faults_(std::move(faults)) {}

  // Frame `index` of the sequence (< size(); indices increase from call to call).
  FedFrame Read(size_t index);

  const FeedCounts& counts() const { return counts_; }

 private:
  void ReadInto(size_t index, FedFrame* fed);
  // The image faults of frame `fed` (black, overexposed, frozen) on its decoded images.
  void ApplyImageFaults(FedFrame* fed);
  // Whether `frame`'s images are byte for byte the last delivered frame's (and not uniform).
  bool RepeatsTheLastImages(const Frame& frame) const;
  // An injected read failure of frame `index` (missing, unreadable, missing-right), if any.
  std::optional<std::string> InjectedReadFailure(size_t index, FedFrame* fed) const;

  const Sequence& sequence_;
  FaultPlan faults_;
  std::optional<double> last_timestamp_s_;  // of the last frame fed (kFrame or kUnreadable)
  Frame last_images_;  // of the last frame delivered unfrozen (frozen: delivered again)
  Frame previous_;     // the images of the last frame delivered
  FeedCounts counts_;
};

}  // namespace vloc::pipeline
