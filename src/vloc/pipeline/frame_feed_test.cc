// FrameFeed on a small stereo recording with a truncated left image, a missing right image and a
// repeated timestamp: each is reported with the file or the timestamps, and the frames around
// them are read.

#include "vloc/pipeline/frame_feed.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vloc/testing/test_data.h"

namespace vloc::pipeline {
namespace {

std::string WritePng(const std::string& path, int value) {
  cv::Mat image(48, 64, CV_8UC1, cv::Scalar(value));
  cv::circle(image, {32, 24}, 10, cv::Scalar(255 - value), -1);
  EXPECT_TRUE(cv::imwrite(path, image)) << path;
  return path;
}

// Frames t = 0, 0.1, 0.2, 0.2, 0.3: frame 1's left image cut in half, frame 2's right image
// missing, frame 3 at frame 2's time.
Sequence MakeSequence(const std::string& dir) {
  std::vector<FrameRecord> records;
  const std::vector<double> times = {0.0, 0.1, 0.2, 0.2, 0.3};
  for (size_t i = 0; i < times.size(); ++i) {
    FrameRecord r;
    r.timestamp_s = times[i];
    r.left_path = WritePng(dir + "/left" + std::to_string(i) + ".png", 40 + 10 * static_cast<int>(i));
    r.right_path = dir + "/right" + std::to_string(i) + ".png";
    if (i != 2) WritePng(r.right_path, 60);
    records.push_back(r);
  }
  std::ifstream in(records[1].left_path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(records[1].left_path, std::ios::binary | std::ios::trunc)
      << bytes.substr(0, bytes.size() / 2);

  SequenceInfo info;
  info.name = "feed";
  info.sensor = SensorType::kStereo;
  SequenceCalibration calibration;
  calibration.camera = Camera::Pinhole(64, 48, 40.0, 40.0, 31.5, 23.5);
  calibration.right_camera = calibration.camera;
  calibration.baseline_m = 0.1;
  Result<Sequence> sequence = Sequence::Create(info, calibration, records, {});
  EXPECT_TRUE(sequence.ok()) << sequence.status().ToString();
  return std::move(sequence).value();
}

TEST(FrameFeed, BadFramesAreReportedAndTheOthersRead) {
  const std::string dir = testing::MakeTempDir("frame_feed");
  const Sequence sequence = MakeSequence(dir);
  FrameFeed feed(sequence);

  const FedFrame first = feed.Read(0);
  EXPECT_EQ(first.status, FeedStatus::kFrame);
  EXPECT_FALSE(first.frame.left.empty());
  EXPECT_FALSE(first.frame.right.empty());

  const FedFrame truncated = feed.Read(1);
  EXPECT_EQ(truncated.status, FeedStatus::kUnreadable);
  EXPECT_EQ(truncated.frame.index, 1U);
  EXPECT_DOUBLE_EQ(truncated.frame.timestamp_s, 0.1);
  EXPECT_NE(truncated.problem.find("left1.png: truncated PNG"), std::string::npos)
      << truncated.problem;

  const FedFrame missing = feed.Read(2);
  EXPECT_EQ(missing.status, FeedStatus::kUnreadable);
  EXPECT_NE(missing.problem.find("right2.png: image not found"), std::string::npos)
      << missing.problem;

  // Frame 2 was unreadable but had a valid time: frame 3 repeats it.
  const FedFrame repeated = feed.Read(3);
  EXPECT_EQ(repeated.status, FeedStatus::kOutOfOrder);
  EXPECT_TRUE(repeated.frame.left.empty()) << "a skipped frame is not read";
  EXPECT_NE(repeated.problem.find("timestamp 0.200000 s is not after the previous frame's "
                                  "0.200000 s"),
            std::string::npos)
      << repeated.problem;

  EXPECT_EQ(feed.Read(4).status, FeedStatus::kFrame);
  EXPECT_EQ(feed.counts().unreadable, 2);
  EXPECT_EQ(feed.counts().out_of_order, 1);
  for (const FedFrame& fed : {truncated, missing, repeated}) {
    EXPECT_EQ(fed.problem.find('\n'), std::string::npos) << "one line: " << fed.problem;
  }
}

// Injected faults on the readable frames 0 and 4, and time faults that put frame 4 before 0.
TEST(FrameFeed, InjectedFaultsAreAppliedAndCounted) {
  const std::string dir = testing::MakeTempDir("frame_feed_faults");
  const Sequence sequence = MakeSequence(dir);
  {
    const Result<FaultPlan> plan = FaultPlan::Parse("overexposed:0,frozen:4,drop:1-2");
    ASSERT_TRUE(plan.ok()) << plan.status().ToString();
    FrameFeed feed(sequence, *plan);
    const FedFrame first = feed.Read(0);
    ASSERT_EQ(first.status, FeedStatus::kFrame);
    EXPECT_TRUE(first.Injected(FaultKind::kOverexposed));
    EXPECT_EQ(first.frame.left.at<uchar>(0, 0), 3 * 40 + 128);
    EXPECT_EQ(feed.Read(1).status, FeedStatus::kDropped);
    EXPECT_EQ(feed.Read(2).status, FeedStatus::kDropped);
    // Frame 3 repeats frame 2's time, but frame 2 was never delivered.
    const FedFrame third = feed.Read(3);
    ASSERT_EQ(third.status, FeedStatus::kFrame) << third.problem;
    // Frozen: frame 3's images again, which the feed sees as a stalled camera: a lost frame at
    // its own time, not a frame of a camera standing still.
    const FedFrame frozen = feed.Read(4);
    EXPECT_EQ(frozen.status, FeedStatus::kUnreadable);
    EXPECT_EQ(frozen.problem, "frame 4: the same images as the frame before (a stalled camera)");
    EXPECT_TRUE(frozen.Injected(FaultKind::kFrozen));
    EXPECT_DOUBLE_EQ(frozen.frame.timestamp_s, 0.3) << "its own time";
    EXPECT_EQ(feed.counts().repeated, 1);
    EXPECT_EQ(feed.counts().unreadable, 1);
    EXPECT_EQ(feed.counts().dropped, 2);
    EXPECT_EQ(feed.counts().injected.at("drop"), 2);
    EXPECT_EQ(feed.counts().injected.at("frozen"), 1);
  }
  {
    const Result<FaultPlan> plan =
        FaultPlan::Parse("missing:0,missing-right:3,time-jump:3=5,time-back:4=10,black:1");
    ASSERT_TRUE(plan.ok()) << plan.status().ToString();
    FrameFeed feed(sequence, *plan);
    const FedFrame missing = feed.Read(0);
    EXPECT_EQ(missing.status, FeedStatus::kUnreadable);
    EXPECT_NE(missing.problem.find("left0.png: image not found (injected)"), std::string::npos)
        << missing.problem;
    EXPECT_EQ(feed.Read(1).status, FeedStatus::kUnreadable) << "truncated: black needs an image";
    feed.Read(2);
    const FedFrame jumped = feed.Read(3);
    EXPECT_DOUBLE_EQ(jumped.frame.timestamp_s, 5.2);
    EXPECT_NE(jumped.problem.find("right3.png: image not found (injected)"), std::string::npos)
        << jumped.problem;
    const FedFrame back = feed.Read(4);
    EXPECT_EQ(back.status, FeedStatus::kOutOfOrder);
    EXPECT_DOUBLE_EQ(back.frame.timestamp_s, 5.3 - 10.0);
    EXPECT_EQ(feed.counts().unreadable, 4);
    EXPECT_EQ(feed.counts().out_of_order, 1);
  }
}

}  // namespace
}  // namespace vloc::pipeline
