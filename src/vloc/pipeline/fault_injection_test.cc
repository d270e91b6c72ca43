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
