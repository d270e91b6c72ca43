// The localizer pipeline's threading: an Aligner held on its first keyframe does not hold up
// tracking (every frame is tracked and placed while it waits, and the bounded queue drops the
// keyframes it could not take); and its inline mode.

#include "vloc/pipeline/localizer_pipeline.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "vloc/map/synthetic_map.h"
#include "vloc/tracking/synthetic_scene.h"

namespace vloc::pipeline {
namespace {

// An extractor of the synthetic map's kind that finds nothing: every alignment fails, so the
// output is the odometry placed by the initial pose.
FeatureSet NoFeatures() {
  FeatureSet features;
  features.descriptors = cv::Mat(0, 64, CV_32F);
  features.descriptor_type = DescriptorType::kFloat;
  features.model = "xfeat";
  return features;
}

// Position RMSE of `trajectory` against world_from_cam[first], world_from_cam[first + 1], ...
double Rmse(const Trajectory& trajectory, const std::vector<Rigid3d>& world_from_cam,
            size_t first = 0) {
  double sum_sq = 0;
  for (size_t k = 0; k < trajectory.size(); ++k) {
    sum_sq += (trajectory[k].world_from_cam.translation - world_from_cam[first + k].translation)
                  .squaredNorm();
  }
  return std::sqrt(sum_sq / static_cast<double>(trajectory.size()));
}

class LocalizerPipelineTest : public ::testing::Test {
 protected:
  LocalizerPipelineTest()
      : scene_(tracking::testing::SyntheticCamera{}),
        map_(MakeSyntheticMap(SyntheticMapOptions{})),
        index_(map_) {}

  LocalizerOptions Options(bool threaded) const {
    LocalizerOptions options;
    options.odometry = OdometryOptions::ForSensor(SensorType::kRgbd);
    options.odometry.frame.orb.num_features = 800;
    options.threaded = threaded;
    options.selection.min_interval_s = 0.0;  // every keyframe to the aligner
    return options;
  }

  Trajectory Truth() const {
    Trajectory truth;
    for (size_t k = 0; k < poses_.size(); ++k) truth.push_back({0.1 * static_cast<double>(k), poses_[k]});
    return truth;
  }

  std::unique_ptr<LocalizerPipeline> Create(const LocalizerOptions& options,
                                            FeatureExtractor extract,
                                            LocalizerSinks sinks = {}) const {
    auto pipeline =
        LocalizerPipeline::Create(options, scene_.Calibration(SensorType::kRgbd), SensorType::kRgbd,
                                  map_, index_, std::move(extract), Truth(), std::move(sinks));
    EXPECT_TRUE(pipeline.ok()) << pipeline.status().ToString();
    return pipeline.ok() ? std::move(*pipeline) : nullptr;
  }
  // Feeds the first `count` frames of the scene, the first `black` of them black, frame
  // `unreadable` as a frame whose images could not be read.
  void Feed(LocalizerPipeline* pipeline, size_t count, size_t black = 0,
            size_t unreadable = static_cast<size_t>(-1)) const {
    for (size_t k = 0; k < count; ++k) {
      if (k == unreadable) {
        pipeline->ProcessUnreadable(k, 0.1 * static_cast<double>(k));
        continue;
      }
      Frame frame =
          scene_.MakeFrame(k, 0.1 * static_cast<double>(k), poses_[k], SensorType::kRgbd);
      if (k < black) {
        frame.left.setTo(0);
        frame.depth.setTo(0);
      }
      ASSERT_TRUE(pipeline->Process(frame).ok()) << "frame " << k;
    }
  }

  // Feeds frames 0 to last_black, those from first_black on black (lost once tracked: the
  // aligner gets them). No frame after them: the restart that follows a loss would send the
  // aligner to global localization, which the synthetic map (no vocabulary) cannot do.
  void FeedWithBlackRun(LocalizerPipeline* pipeline, size_t first_black, size_t last_black) const {
    for (size_t k = 0; k <= last_black; ++k) {
      Frame frame = scene_.MakeFrame(k, 0.1 * static_cast<double>(k), poses_[k], SensorType::kRgbd);
      if (k >= first_black && k <= last_black) {
        frame.left.setTo(0);
        frame.depth.setTo(0);
      }
      const Result<LocalizerFrame> record = pipeline->Process(frame);
      ASSERT_TRUE(record.ok()) << "frame " << k << ": " << record.status().ToString();
    }
  }

  struct Delivered {
    std::vector<LocalizerFrame> frames;
    Trajectory trajectory;
    int alignments = 0;
  };
  LocalizerSinks SinksInto(Delivered* out) const {
    LocalizerSinks sinks;
    sinks.frame = [out](const LocalizerFrame& f, const std::optional<Rigid3d>& map_from_cam) {
      out->frames.push_back(f);
      if (map_from_cam) out->trajectory.push_back({f.timestamp_s, *map_from_cam});
    };
    sinks.alignment = [out](const AlignmentOutcome&) { ++out->alignments; };
    return sinks;
  }

  tracking::testing::SyntheticScene scene_;
  PriorMap map_;
  MapIndex index_;
  const std::vector<Rigid3d> poses_ = tracking::testing::SmoothTrajectory(30);
};

TEST_F(LocalizerPipelineTest, AHeldAlignerNeverHoldsUpTracking) {
  std::mutex mutex;
  std::condition_variable released_cv;
  bool released = false;
  std::atomic<int> entered{0};
  LocalizerOptions options = Options(/*threaded=*/true);
  options.aligner_hook = [&] {
    ++entered;
    std::unique_lock<std::mutex> lock(mutex);
    released_cv.wait(lock, [&] { return released; });
  };
  std::atomic<int> extracted{0};
  const std::unique_ptr<LocalizerPipeline> pipeline =
      Create(options, [&](const cv::Mat&) -> Result<FeatureSet> {
        ++extracted;
        return NoFeatures();
      });
  ASSERT_NE(pipeline, nullptr);
  Feed(pipeline.get(), poses_.size());
  // Every frame was tracked while the aligner sat on its first item.
  EXPECT_EQ(pipeline->alignments_done(), 0);
  EXPECT_EQ(extracted.load(), 0);
  EXPECT_LE(entered.load(), 1);
  {
    std::lock_guard<std::mutex> lock(mutex);
    released = true;
  }
  released_cv.notify_all();
  const LocalizerResult result = pipeline->Finish();
  ASSERT_TRUE(result.aligner_status.ok()) << result.aligner_status.ToString();
  ASSERT_EQ(result.frames.size(), poses_.size());
  EXPECT_GE(result.sent_to_aligner, 3) << "keyframes must reach the aligner for the test to bite";
  EXPECT_GT(result.dropped, 0) << "the bounded queue drops what the held aligner cannot take";
  EXPECT_LE(result.alignments.size(), 2U);  // the held item and the one queued behind it
  for (const AlignmentOutcome& a : result.alignments) EXPECT_EQ(a.status, AlignmentStatus::kFailed);
  // Placed by the initial pose, the output is the odometry in the map's frame.
  ASSERT_EQ(result.trajectory.size(), poses_.size());
  EXPECT_LT(Rmse(result.trajectory, poses_), 0.01);
}

TEST_F(LocalizerPipelineTest, InlineAlignerSeesEverySelectedKeyframe) {
  int extracted = 0;
  const std::unique_ptr<LocalizerPipeline> pipeline =
      Create(Options(/*threaded=*/false), [&](const cv::Mat&) -> Result<FeatureSet> {
        ++extracted;
        return NoFeatures();
      });
  ASSERT_NE(pipeline, nullptr);
  Feed(pipeline.get(), poses_.size());
  const LocalizerResult result = pipeline->Finish();
  ASSERT_TRUE(result.aligner_status.ok()) << result.aligner_status.ToString();
  EXPECT_EQ(result.dropped, 0);
  EXPECT_EQ(static_cast<int>(result.alignments.size()), result.sent_to_aligner);
  EXPECT_EQ(extracted, result.sent_to_aligner);
  EXPECT_EQ(result.sent_to_aligner, result.odometry.keyframes_inserted);
}

// The first two frames are black: tracking starts at frame 2, and the initial poses place that
// frame (the odom origin), not frame 0; the untracked frames are not localized.
TEST_F(LocalizerPipelineTest, InitialPosePlacesTheFirstTrackedFrame) {
  const std::unique_ptr<LocalizerPipeline> pipeline = Create(
      Options(/*threaded=*/false), [](const cv::Mat&) -> Result<FeatureSet> { return NoFeatures(); });
  ASSERT_NE(pipeline, nullptr);
  Feed(pipeline.get(), poses_.size(), /*black=*/2);
  const LocalizerResult result = pipeline->Finish();
  ASSERT_TRUE(result.aligner_status.ok()) << result.aligner_status.ToString();
  ASSERT_EQ(result.trajectory.size(), poses_.size() - 2);
  EXPECT_NEAR(result.trajectory.front().timestamp_s, 0.2, 1e-9);
  EXPECT_LT(Rmse(result.trajectory, poses_, /*first=*/2), 0.01);
}

// The aligner thread's error stops the run at the next frame, and Finish still assembles the
// frames tracked until then (a run that ends early writes them).
TEST_F(LocalizerPipelineTest, AnExtractorErrorEndsTheRunWithIt) {
  const std::unique_ptr<LocalizerPipeline> pipeline =
      Create(Options(/*threaded=*/true),
             [](const cv::Mat&) -> Result<FeatureSet> { return DataLoss("model exploded"); });
  ASSERT_NE(pipeline, nullptr);
  Status status;
  size_t processed = 0;
  for (size_t k = 0; k < poses_.size() && status.ok(); ++k) {
    const Frame frame =
        scene_.MakeFrame(k, 0.1 * static_cast<double>(k), poses_[k], SensorType::kRgbd);
    const Result<LocalizerFrame> record = pipeline->Process(frame);
    status = record.status();
    if (record.ok()) ++processed;
    // The first keyframe goes to the aligner at frame 0; give its thread time to fail.
    if (k == 0) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_FALSE(status.ok()) << "the run must stop at the aligner's error";
  EXPECT_NE(status.message().find("model exploded"), std::string::npos) << status.ToString();
  EXPECT_LT(processed, poses_.size());
  const LocalizerResult result = pipeline->Finish();
  ASSERT_FALSE(result.aligner_status.ok());
  EXPECT_NE(result.aligner_status.message().find("model exploded"), std::string::npos);
  EXPECT_EQ(result.frames.size(), processed);
  EXPECT_EQ(result.trajectory.size(), processed) << "placed by the initial pose";
}

// An unreadable frame mid-run is a lost frame: not localized and never sent to the aligner;
// the frames after it are tracked again and placed.
TEST_F(LocalizerPipelineTest, AnUnreadableFrameIsLostAndTrackingGoesOn) {
  const std::unique_ptr<LocalizerPipeline> pipeline = Create(
      Options(/*threaded=*/false), [](const cv::Mat&) -> Result<FeatureSet> { return NoFeatures(); });
  ASSERT_NE(pipeline, nullptr);
  constexpr size_t kUnreadable = 12;
  Feed(pipeline.get(), poses_.size(), /*black=*/0, kUnreadable);
  const LocalizerResult result = pipeline->Finish();
  ASSERT_TRUE(result.aligner_status.ok()) << result.aligner_status.ToString();
  ASSERT_EQ(result.frames.size(), poses_.size());
  EXPECT_EQ(result.frames[kUnreadable].state, tracking::FrameState::kLost);
  EXPECT_FALSE(result.frames[kUnreadable].sent_to_aligner);
  EXPECT_NE(result.frames[kUnreadable + 1].state, tracking::FrameState::kLost);
  EXPECT_EQ(result.odometry.losses, 1);
  ASSERT_EQ(result.trajectory.size(), poses_.size() - 1);
  for (const StampedPose& pose : result.trajectory) {
    EXPECT_GT(std::abs(pose.timestamp_s - 0.1 * kUnreadable), 1e-9) << "not localized";
  }
}

// With sinks the outputs leave the pipeline as they become final: the same frames and poses as
// the result would hold (aligner and mapper inline, so both runs are the same run), and nothing
// kept.
TEST_F(LocalizerPipelineTest, SinksGetWhatTheResultWouldHold) {
  const auto no_features = [](const cv::Mat&) -> Result<FeatureSet> { return NoFeatures(); };
  LocalizerOptions options = Options(/*threaded=*/false);
  options.odometry.threaded = false;
  const std::unique_ptr<LocalizerPipeline> batch = Create(options, no_features);
  ASSERT_NE(batch, nullptr);
  FeedWithBlackRun(batch.get(), 12, 14);
  const LocalizerResult expected = batch->Finish();

  Delivered delivered;
  const std::unique_ptr<LocalizerPipeline> streamed =
      Create(options, no_features, SinksInto(&delivered));
  ASSERT_NE(streamed, nullptr);
  FeedWithBlackRun(streamed.get(), 12, 14);
  const LocalizerResult result = streamed->Finish();
  EXPECT_TRUE(result.frames.empty());
  EXPECT_TRUE(result.trajectory.empty());
  EXPECT_TRUE(result.alignments.empty());
  EXPECT_TRUE(result.odometry.outcomes.empty()) << "the odometry keeps no per-frame records";
  EXPECT_TRUE(result.odometry.trajectory.empty());

  ASSERT_EQ(delivered.frames.size(), expected.frames.size());
  for (size_t k = 0; k < expected.frames.size(); ++k) {
    EXPECT_EQ(delivered.frames[k].index, expected.frames[k].index);
    EXPECT_EQ(delivered.frames[k].state, expected.frames[k].state);
    EXPECT_EQ(delivered.frames[k].sent_to_aligner, expected.frames[k].sent_to_aligner);
  }
  ASSERT_EQ(delivered.frames.size(), 15u);
  EXPECT_EQ(delivered.frames[13].state, tracking::FrameState::kLost);
  EXPECT_TRUE(delivered.frames[13].sent_to_aligner) << "a lost frame waits for the aligner";
  ASSERT_EQ(delivered.trajectory.size(), expected.trajectory.size());
  for (size_t k = 0; k < expected.trajectory.size(); ++k) {
    EXPECT_EQ(delivered.trajectory[k].timestamp_s, expected.trajectory[k].timestamp_s);
    EXPECT_TRUE(delivered.trajectory[k].world_from_cam.translation ==
                expected.trajectory[k].world_from_cam.translation);
  }
  EXPECT_EQ(delivered.alignments, static_cast<int>(expected.alignments.size()));
  EXPECT_EQ(delivered.alignments, streamed->alignments_done());
}

// Threaded, with the aligner held while lost frames wait for it: once it lets go, every frame
// comes out once and in order, and every alignment.
TEST_F(LocalizerPipelineTest, SinksGetEveryFrameOnceInOrderWhileTheAlignerLags) {
  std::mutex mutex;
  std::condition_variable released_cv;
  bool released = false;
  LocalizerOptions options = Options(/*threaded=*/true);
  options.aligner_hook = [&] {
    std::unique_lock<std::mutex> lock(mutex);
    released_cv.wait(lock, [&] { return released; });
  };
  Delivered delivered;
  const std::unique_ptr<LocalizerPipeline> pipeline = Create(
      options, [](const cv::Mat&) -> Result<FeatureSet> { return NoFeatures(); },
      SinksInto(&delivered));
  ASSERT_NE(pipeline, nullptr);
  FeedWithBlackRun(pipeline.get(), 12, 14);
  EXPECT_EQ(delivered.alignments, 0) << "the aligner is held";
  {
    std::lock_guard<std::mutex> lock(mutex);
    released = true;
  }
  released_cv.notify_all();
  const LocalizerResult result = pipeline->Finish();
  ASSERT_TRUE(result.aligner_status.ok()) << result.aligner_status.ToString();
  ASSERT_EQ(delivered.frames.size(), 15u);
  for (size_t k = 0; k < delivered.frames.size(); ++k) EXPECT_EQ(delivered.frames[k].index, k);
  EXPECT_EQ(delivered.alignments, pipeline->alignments_done());
  EXPECT_EQ(delivered.alignments + result.dropped, result.sent_to_aligner);
  // Every alignment fails: the tracked frames are placed by the initial pose, the lost ones not.
  EXPECT_EQ(delivered.trajectory.size(), 12u);
}

}  // namespace
}  // namespace vloc::pipeline
