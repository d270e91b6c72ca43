#include "vloc/tracking/keyframe_decision.h"

#include <gtest/gtest.h>

namespace vloc::tracking {
namespace {

KeyframeDecisionInput Tracking(int tracked, int reference) {
  KeyframeDecisionInput in;
  in.frames_since_keyframe = 5;
  in.reference_points = reference;
  in.tracked = tracked;
  in.inliers = tracked;
  in.close_tracked = 200;
  in.close_untracked = 10;
  return in;
}

TEST(KeyframeDecisionTest, FollowsOrbSlamRules) {
  const KeyframeDecisionOptions options;
  EXPECT_FALSE(NeedNewKeyframe(Tracking(400, 450), options)) << "tracks most reference points";
  EXPECT_TRUE(NeedNewKeyframe(Tracking(300, 450), options)) << "below 75 %, mapper idle";
  KeyframeDecisionInput busy = Tracking(300, 450);
  busy.mapper_queue = 3;
  EXPECT_FALSE(NeedNewKeyframe(busy, options)) << "queue full: tracking never waits";
  busy.mapper_queue = 1;
  EXPECT_FALSE(NeedNewKeyframe(busy, options)) << "busy mapper: only when c1a or c1c hold";
  busy.tracked = 100;  // below 25 % of the reference (c1c)
  busy.inliers = 100;
  EXPECT_TRUE(NeedNewKeyframe(busy, options));
  KeyframeDecisionInput few = Tracking(10, 450);
  EXPECT_FALSE(NeedNewKeyframe(few, options)) << "too few inliers for a keyframe";
  few.inliers = 80;  // sees no map point, but tracks the last frame's depth points
  EXPECT_TRUE(NeedNewKeyframe(few, options));
  KeyframeDecisionInput close = Tracking(400, 450);
  close.close_tracked = 50;
  close.close_untracked = 100;
  EXPECT_TRUE(NeedNewKeyframe(close, options)) << "needs close points";
}

TEST(KeyframeDecisionTest, ValidatesOptions) {
  KeyframeDecisionOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.ref_ratio = 0.0;
  EXPECT_FALSE(options.Validate().ok());
  options = KeyframeDecisionOptions();
  options.min_frames = 40;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace vloc::tracking
