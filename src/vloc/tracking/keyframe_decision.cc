#include "vloc/tracking/keyframe_decision.h"

namespace vloc::tracking {

Status KeyframeDecisionOptions::Validate() const {
  if (max_frames < 1 || min_frames < 0 || min_frames > max_frames) {
    return InvalidArgument("keyframes: need max_frames >= 1 and 0 <= min_frames <= max_frames");
  }
  if (!(ref_ratio > 0.0 && ref_ratio <= 1.0)) {
    return InvalidArgument("keyframes: ref_ratio must be in (0, 1]");
  }
  if (min_tracked < 0 || close_tracked_max < 0 || close_untracked_min < 0 || max_queue < 1) {
    return InvalidArgument("keyframes: counts must be >= 0 and max_queue >= 1");
  }
  return Status::Ok();
}

bool NeedNewKeyframe(const KeyframeDecisionInput& in, const KeyframeDecisionOptions& options) {
  const bool idle = in.mapper_queue == 0;
  const bool need_close = in.close_tracked < options.close_tracked_max &&
                          in.close_untracked > options.close_untracked_min;
  const bool c1a = in.frames_since_keyframe >= options.max_frames;
  const bool c1b = in.frames_since_keyframe >= options.min_frames && idle;
  const bool c1c = in.tracked < 0.25 * in.reference_points || need_close;
  const bool c2 = (in.tracked < options.ref_ratio * in.reference_points || need_close) &&
                  in.inliers > options.min_tracked;
  if (!((c1a || c1b || c1c) && c2)) return false;
  return idle || in.mapper_queue < options.max_queue;
}

}  // namespace vloc::tracking
