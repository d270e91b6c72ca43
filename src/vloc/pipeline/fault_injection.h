#pragma once

// Faults injected into a recording's frames as they are read (`--inject` of vloc odometry and
// vloc localize): the fault suite of issue 16 on any sequence, so that tests and users can see a
// run complete, recover and say what happened. A plan is a comma-separated list of
// KIND:FRAMES[=VALUE], FRAMES one frame index N or an inclusive range A-B of the sequence's
// (0-based) indices:
//   black:A-B          left and right images all zero (depth kept): no features, lost frames
//   overexposed:A-B    intensities saturated, I' = min(255, 3 I + 128)
//   frozen:A-B         the images of the last frame read before the range (a stuck driver),
//                      with the frames' own timestamps
//   drop:A-B           frames never delivered: not tracked, not in the trajectory
//   unreadable:A-B     the left image does not decode (as a truncated file)
//   missing:A-B        the left image file is missing
//   missing-right:A-B  the right (stereo) or depth (RGB-D) image is missing
//   time-jump:N[=S]    from frame N on, timestamps are S seconds later (default 1)
//   time-back:A-B[=S]  timestamps S seconds earlier (default 1): out of order, skipped
//   interrupt:N        SIGINT is raised while frame N is processed (the Ctrl-C path)
//   fatal:N            a fatal error at frame N (the path of a run that ends early)
//   slow-aligner[=F]   (vloc localize) every alignment lasts F times as long (default 10); no
//                      frames
//   map-hole:A-B       (vloc localize) the prior map's keyframes A-B (0-based, in the map's
//                      order: a stretch of road) and every point they observe are deleted
//                      before the run: the map has a hole the run must drive through
// Parse errors are InvalidArgument naming the item.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vloc/geometry/rigid3d.h"

#include "vloc/util/status.h"

namespace vloc::pipeline {

enum class FaultKind {
  kBlack,
  kOverexposed,
  kFrozen,
  kDrop,
  kUnreadable,
  kMissing,
  kMissingRight,
  kTimeJump,
  kTimeBack,
  kInterrupt,
  kFatal,
  kSlowAligner,
  kMapHole,
};
const char* FaultKindName(FaultKind kind);  // as in the plan: "black", "missing-right", ...

struct Fault {
  FaultKind kind = FaultKind::kBlack;
  size_t first = 0;  // frames [first, last]
  size_t last = 0;
  double value = 0.0;  // seconds (time-jump, time-back) or factor (slow-aligner)
  bool Covers(size_t index) const { return index >= first && index <= last; }
  // As written in a plan: "black:10-14", "time-jump:50=2", "slow-aligner=10".
  std::string ToString() const;
  // Whether it acts on the frames [first, last] (not slow-aligner or map-hole).
  bool OnFrames() const;
  // Whether it takes the frames [first, last] away from the run, so that the run must recover
  // after them: black, overexposed, frozen, drop, unreadable, missing, missing-right, time-jump.
  bool IsLoss() const;
};

struct FaultPlan {
  std::vector<Fault> faults;

  static Result<FaultPlan> Parse(const std::string& text);
  bool empty() const { return faults.empty(); }
  // Whether a fault of `kind` covers frame `index`.
  bool Has(FaultKind kind, size_t index) const;
  // Seconds added to frame `index`'s timestamp: the time jumps at or before it, minus the
  // time-back covering it.
  double TimeOffset(size_t index) const;
  // slow-aligner's factor, 1 without it.
  double AlignerSlowdown() const;
  // The map-hole faults.
  std::vector<Fault> MapHoles() const;
  // The faults that are losses (Fault::IsLoss), in the plan's order.
  std::vector<Fault> Losses() const;
};

// How a run came back after each injected loss (Fault::IsLoss), the measure of the fault suite:
// the first frame after the fault whose pose is right again, that is within the error bounds of
// its reference pose, or, for frames without a reference, localized at all. Searched until the
// next loss begins (a later recovery is not this fault's).
struct RunFrame {
  size_t index = 0;
  double timestamp_s = 0.0;
  std::optional<Rigid3d> map_from_cam;  // the run's pose, when localized
  std::optional<Rigid3d> reference;     // map_from_cam, ground truth
};
struct RecoveryBounds {
  double max_error_m = 0.5;
  double max_error_deg = 5.0;
};
struct FaultRecovery {
  Fault fault;
  bool recovered = false;
  size_t frame = 0;         // recovered: the first right frame after the fault
  double recovery_s = 0.0;  // its timestamp minus that of the first frame after the fault
  double error_m = -1.0;    // its position error (-1 without a reference)
};
// `frames`: the frames the run went through, in order (skipped ones left out).
std::vector<FaultRecovery> MeasureRecovery(const FaultPlan& plan, const std::vector<RunFrame>& frames,
                                           const RecoveryBounds& bounds = {});

// The image faults: black and overexposed, in place (8-bit images of any channel count).
void MakeBlack(cv::Mat* image);
void MakeOverexposed(cv::Mat* image);

}  // namespace vloc::pipeline
