// The --inject plan: its syntax, its errors (one line naming the item), and what it says of each
// frame.

#include "vloc/pipeline/fault_injection.h"

#include <gtest/gtest.h>

namespace vloc::pipeline {
namespace {

TEST(FaultPlan, ParsesEveryKindWithFramesAndValues) {
  const Result<FaultPlan> plan = FaultPlan::Parse(
      "black:80-85,overexposed:120,frozen:130-140,drop:150-160,unreadable:170,missing:171,"
      "missing-right:175,time-jump:180=2.5,time-back:190,interrupt:195,fatal:199,slow-aligner");
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  ASSERT_EQ(plan->faults.size(), 12U);
  EXPECT_TRUE(plan->Has(FaultKind::kBlack, 80));
  EXPECT_TRUE(plan->Has(FaultKind::kBlack, 85));
  EXPECT_FALSE(plan->Has(FaultKind::kBlack, 86));
  EXPECT_TRUE(plan->Has(FaultKind::kMissingRight, 175));
  EXPECT_DOUBLE_EQ(plan->TimeOffset(179), 0.0);
  EXPECT_DOUBLE_EQ(plan->TimeOffset(180), 2.5);
  EXPECT_DOUBLE_EQ(plan->TimeOffset(190), 1.5) << "the jump, and one second back";
  EXPECT_DOUBLE_EQ(plan->TimeOffset(191), 2.5);
  EXPECT_DOUBLE_EQ(plan->AlignerSlowdown(), 10.0);
  EXPECT_DOUBLE_EQ(FaultPlan().AlignerSlowdown(), 1.0);
  EXPECT_FALSE(plan->Has(FaultKind::kSlowAligner, 0)) << "covers no frame";
}

TEST(FaultPlan, ErrorsNameTheItem) {
  const struct {
    const char* text;
    const char* message;
  } cases[] = {
      {"purple:3", "--inject: 'purple:3': unknown fault"},
      {"black", "'black': no frames"},
      {"black:x", "'black:x': frames must be N or A-B"},
      {"black:9-3", "'black:9-3': the range ends before it starts"},
      {"black:-3", "'black:-3': frames must be N or A-B"},
      {"black:3=2", "'black:3=2': only time-jump, time-back and slow-aligner take =VALUE"},
      {"time-jump:3-5", "'time-jump:3-5': takes one frame, not a range"},
      {"time-jump:3=-1", "'time-jump:3=-1': the seconds must be > 0"},
      {"slow-aligner=0.5", "'slow-aligner=0.5': the slow-down factor must be >= 1"},
      {"slow-aligner:3", "'slow-aligner:3': slow-aligner takes no frames"},
  };
  for (const auto& c : cases) {
    const Result<FaultPlan> plan = FaultPlan::Parse(c.text);
    ASSERT_FALSE(plan.ok()) << c.text;
    EXPECT_EQ(plan.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(plan.status().message().find(c.message), std::string::npos)
        << plan.status().message();
  }
}

TEST(FaultPlan, MapHolesAreKeyframeRangesAndNoFrameFault) {
  const Result<FaultPlan> plan = FaultPlan::Parse("map-hole:20-35,black:3");
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  ASSERT_EQ(plan->MapHoles().size(), 1U);
  EXPECT_EQ(plan->MapHoles()[0].first, 20U);
  EXPECT_EQ(plan->MapHoles()[0].last, 35U);
  EXPECT_FALSE(plan->Has(FaultKind::kMapHole, 25)) << "map keyframes, not frames";
  EXPECT_FALSE(plan->MapHoles()[0].OnFrames());
  EXPECT_FALSE(plan->MapHoles()[0].IsLoss());
  EXPECT_TRUE(plan->faults[1].IsLoss());
  EXPECT_FALSE(FaultPlan::Parse("map-hole").ok());
}

TEST(FaultPlan, FaultsPrintAsWritten) {
  for (const char* text : {"black:3", "frozen:4-9", "time-jump:50=2.5", "time-back:3-4=1",
                           "slow-aligner=10", "map-hole:2-7"}) {
    const Result<FaultPlan> plan = FaultPlan::Parse(text);
    ASSERT_TRUE(plan.ok()) << text;
    EXPECT_EQ(plan->faults[0].ToString(), text);
  }
}

// Frames 0-29 at 10 Hz, each with a reference pose at x = index; `localized` says which the run
// placed, `wrong` which of those 2 m off.
std::vector<RunFrame> Frames(const std::vector<bool>& localized, const std::vector<bool>& wrong) {
  std::vector<RunFrame> frames;
  for (size_t i = 0; i < localized.size(); ++i) {
    RunFrame frame;
    frame.index = i;
    frame.timestamp_s = 0.1 * static_cast<double>(i);
    frame.reference = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(double(i), 0, 0));
    if (localized[i]) {
      frame.map_from_cam = *frame.reference;
      if (wrong[i]) frame.map_from_cam->translation.y() += 2.0;
    }
    frames.push_back(frame);
  }
  return frames;
}

TEST(MeasureRecovery, FirstRightFrameAfterEachLossBeforeTheNext) {
  std::vector<bool> localized(30, true), wrong(30, false);
  // Loss 1 (black 5-7): frames 8, 9 unlocalized, 10 wrong, 11 right: recovered 0.3 s after 8.
  for (size_t i = 5; i <= 9; ++i) localized[i] = false;
  wrong[10] = true;
  // Loss 2 (drop 14-15): right at once. Loss 3 (frozen 20-21): unlocalized until loss 4
  // (unreadable 25), which recovers at 27. interrupt is no loss.
  for (size_t i = 20; i <= 26; ++i) localized[i] = false;
  const Result<FaultPlan> plan =
      FaultPlan::Parse("frozen:20-21,black:5-7,drop:14-15,unreadable:25,interrupt:12");
  ASSERT_TRUE(plan.ok());
  std::vector<RunFrame> frames = Frames(localized, wrong);
  frames.erase(frames.begin() + 14, frames.begin() + 16);  // dropped: not gone through
  const std::vector<FaultRecovery> recoveries = MeasureRecovery(*plan, frames);
  ASSERT_EQ(recoveries.size(), 4U);
  EXPECT_EQ(recoveries[0].fault.kind, FaultKind::kBlack);
  EXPECT_TRUE(recoveries[0].recovered);
  EXPECT_EQ(recoveries[0].frame, 11U);
  EXPECT_NEAR(recoveries[0].recovery_s, 0.3, 1e-9);
  EXPECT_NEAR(recoveries[0].error_m, 0.0, 1e-12);
  EXPECT_TRUE(recoveries[1].recovered);
  EXPECT_EQ(recoveries[1].frame, 16U);
  EXPECT_NEAR(recoveries[1].recovery_s, 0.0, 1e-12);
  EXPECT_FALSE(recoveries[2].recovered) << "not right again before the next loss";
  EXPECT_TRUE(recoveries[3].recovered);
  EXPECT_EQ(recoveries[3].frame, 27U);

  // Without references, the first localized frame counts.
  for (RunFrame& frame : frames) frame.reference.reset();
  EXPECT_EQ(MeasureRecovery(*plan, frames)[0].frame, 10U);
  EXPECT_DOUBLE_EQ(MeasureRecovery(*plan, frames)[0].error_m, -1.0);
}

TEST(FaultPlan, ImageFaultsBlackenAndSaturate) {
  cv::Mat image(4, 4, CV_8UC1, cv::Scalar(30));
  image.at<uchar>(0, 0) = 200;
  cv::Mat over = image.clone();
  MakeOverexposed(&over);
  EXPECT_EQ(over.at<uchar>(1, 1), 3 * 30 + 128);
  EXPECT_EQ(over.at<uchar>(0, 0), 255);
  MakeBlack(&image);
  EXPECT_EQ(cv::countNonZero(image), 0);
}

}  // namespace
}  // namespace vloc::pipeline
