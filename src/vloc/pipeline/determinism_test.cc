// Determinism (issue 16): the same frames and options give the same trajectory, to the bit, when
// the pipelines run single-threaded (odometry, and the localizer with real alignments against a
// prior map of the scene); threaded odometry, whose mapper hands its results over whenever it
// finishes, stays within a stated distance of the single-threaded run.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "vloc/features/orb_extractor.h"
#include "vloc/map/map_index.h"
#include "vloc/mapping/keyframe_depth.h"
#include "vloc/mapping/map_builder.h"
#include "vloc/pipeline/localizer_pipeline.h"
#include "vloc/pipeline/pipeline_test_util.h"

namespace vloc::pipeline {
namespace {

using testing::OdometryRun;
using testing::RenderFrames;
using testing::RunOdometry;
using testing::SceneOdometryOptions;

// Counts the fields in which two runs differ, bit for bit (== would take 0.0 for -0.0), and
// names the first.
class Differences {
 public:
  void Bits(const std::string& what, double a, double b) {
    if (std::memcmp(&a, &b, sizeof(double)) != 0) Note(what);
  }
  void Pose(const std::string& what, const Rigid3d& a, const Rigid3d& b) {
    for (int i = 0; i < 4; ++i) Bits(what, a.rotation.coeffs()[i], b.rotation.coeffs()[i]);
    for (int i = 0; i < 3; ++i) Bits(what, a.translation[i], b.translation[i]);
  }
  void Pose(const std::string& what, const std::optional<Rigid3d>& a,
            const std::optional<Rigid3d>& b) {
    Equal(what + " set", a.has_value(), b.has_value());
    if (a && b) Pose(what, *a, *b);
  }
  template <typename T>
  void Equal(const std::string& what, const T& a, const T& b) {
    if (!(a == b)) Note(what);
  }
  void Trajectories(const std::string& what, const Trajectory& a, const Trajectory& b) {
    Equal(what + " size", a.size(), b.size());
    for (size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
      const std::string at = what + "[" + std::to_string(k) + "]";
      Bits(at + " time", a[k].timestamp_s, b[k].timestamp_s);
      Pose(at, a[k].world_from_cam, b[k].world_from_cam);
    }
  }

  int count() const { return count_; }
  const std::string& first() const { return first_; }

 private:
  void Note(const std::string& what) {
    if (count_++ == 0) first_ = what;
  }
  int count_ = 0;
  std::string first_;
};

// Everything an odometry run reports but its latencies.
void CompareOdometry(const OdometryResult& a, const OdometryResult& b, Differences* d) {
  d->Trajectories("trajectory", a.trajectory, b.trajectory);
  d->Trajectories("keyframes", a.keyframes, b.keyframes);
  d->Equal("outcomes", a.outcomes.size(), b.outcomes.size());
  for (size_t k = 0; k < std::min(a.outcomes.size(), b.outcomes.size()); ++k) {
    const tracking::FrameOutcome& x = a.outcomes[k];
    const tracking::FrameOutcome& y = b.outcomes[k];
    const std::string at = "frame " + std::to_string(k) + " ";
    d->Equal(at + "index", x.index, y.index);
    d->Bits(at + "time", x.timestamp_s, y.timestamp_s);
    d->Equal(at + "state", x.state, y.state);
    d->Pose(at + "cam_from_odom", x.cam_from_odom, y.cam_from_odom);
    d->Equal(at + "reference keyframe", x.reference_keyframe, y.reference_keyframe);
    d->Pose(at + "cam_from_reference", x.cam_from_reference, y.cam_from_reference);
    d->Equal(at + "is_keyframe", x.is_keyframe, y.is_keyframe);
    d->Equal(at + "last-frame matches", x.track.last_frame_matches, y.track.last_frame_matches);
    d->Equal(at + "local-map matches", x.track.local_map_matches, y.track.local_map_matches);
    d->Equal(at + "inliers", x.track.num_inliers, y.track.num_inliers);
    d->Equal(at + "map inliers", x.track.map_inliers, y.track.map_inliers);
    d->Equal(at + "wide search", x.track.used_wide_search, y.track.used_wide_search);
    d->Equal(at + "mapper queue", x.keyframe_input.mapper_queue, y.keyframe_input.mapper_queue);
    d->Pose(at + "odom_from_map", x.odom_from_map, y.odom_from_map);
    d->Equal(at + "generation", x.odom_from_map_generation, y.odom_from_map_generation);
  }
  d->Equal("losses", a.losses, b.losses);
  d->Equal("new maps", a.new_maps, b.new_maps);
  d->Equal("keyframes inserted", a.keyframes_inserted, b.keyframes_inserted);
  d->Equal("local BA observations", a.local_ba_residuals.observations,
           b.local_ba_residuals.observations);
  d->Bits("local BA chi2", a.local_ba_residuals.truncated_chi2,
          b.local_ba_residuals.truncated_chi2);
}

// Everything a localizer run reports but its latencies.
void CompareLocalizer(const LocalizerResult& a, const LocalizerResult& b, Differences* d) {
  d->Trajectories("map trajectory", a.trajectory, b.trajectory);
  d->Equal("frames", a.frames.size(), b.frames.size());
  for (size_t k = 0; k < std::min(a.frames.size(), b.frames.size()); ++k) {
    const std::string at = "frame " + std::to_string(k) + " ";
    d->Equal(at + "state", a.frames[k].state, b.frames[k].state);
    d->Pose(at + "cam_from_odom", a.frames[k].cam_from_odom, b.frames[k].cam_from_odom);
    d->Pose(at + "odom_from_map", a.frames[k].odom_from_map, b.frames[k].odom_from_map);
    d->Equal(at + "sent", a.frames[k].sent_to_aligner, b.frames[k].sent_to_aligner);
  }
  d->Equal("alignments", a.alignments.size(), b.alignments.size());
  for (size_t i = 0; i < std::min(a.alignments.size(), b.alignments.size()); ++i) {
    const AlignmentOutcome& x = a.alignments[i];
    const AlignmentOutcome& y = b.alignments[i];
    const std::string at = "alignment " + std::to_string(i) + " ";
    d->Equal(at + "frame", x.frame_index, y.frame_index);
    d->Equal(at + "status", x.status, y.status);
    d->Equal(at + "global", x.global, y.global);
    d->Equal(at + "reason", x.reason, y.reason);
    d->Pose(at + "cam_from_map", x.cam_from_map, y.cam_from_map);
    d->Equal(at + "keypoints", x.keypoints, y.keypoints);
    d->Equal(at + "inliers", x.inliers, y.inliers);
    d->Equal(at + "visible points", x.visible_points, y.visible_points);
    d->Bits(at + "chi2", x.chi2, y.chi2);
    d->Bits(at + "correction", x.correction_m, y.correction_m);
    d->Equal(at + "associations", x.alignment.has_value(), y.alignment.has_value());
    if (x.alignment && y.alignment) {
      d->Equal(at + "observations", x.alignment->observations.size(),
               y.alignment->observations.size());
      d->Pose(at + "reset", x.alignment->reset_odom_from_map, y.alignment->reset_odom_from_map);
    }
  }
  d->Equal("sent", a.sent_to_aligner, b.sent_to_aligner);
  d->Equal("dropped", a.dropped, b.dropped);
  d->Equal("relocalizations", a.relocalizations, b.relocalizations);
  d->Equal("rejected", a.rejected, b.rejected);
  CompareOdometry(a.odometry, b.odometry, d);
}

// Largest distance between the camera centres of two trajectories of the same frames.
double MaxCentreDistance(const Trajectory& a, const Trajectory& b) {
  EXPECT_EQ(a.size(), b.size());
  double largest = 0;
  for (size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    largest = std::max(largest,
                       (a[k].world_from_cam.translation - b[k].world_from_cam.translation).norm());
  }
  return largest;
}

class DeterminismTest : public ::testing::Test {
 protected:
  DeterminismTest() : scene_(tracking::testing::SyntheticCamera{}) {}
  tracking::testing::SyntheticScene scene_;
  const std::vector<Rigid3d> poses_ = tracking::testing::SmoothTrajectory(30);
  const std::vector<Frame> frames_ = RenderFrames(scene_, poses_);
};

// Two runs, and a third with OpenCV on one thread: its parallel_for_ (image resizing, blurring,
// FAST) splits work by rows, and the result must not depend on how many threads it has, or a run
// on another machine would differ.
TEST_F(DeterminismTest, SingleThreadedOdometryRepeatsBitForBit) {
  const OdometryOptions options = SceneOdometryOptions(/*threaded=*/false);
  const OdometryRun first = RunOdometry(scene_, frames_, options);
  const OdometryRun second = RunOdometry(scene_, frames_, options);
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const OdometryRun opencv_single = RunOdometry(scene_, frames_, options);
  cv::setNumThreads(opencv_threads);
  ASSERT_EQ(first.result.outcomes.size(), poses_.size());
  EXPECT_GE(first.result.keyframes_inserted, 2) << "the local map must grow for the test to bite";
  Differences repeated;
  CompareOdometry(first.result, second.result, &repeated);
  EXPECT_EQ(repeated.count(), 0) << "first difference: " << repeated.first();
  Differences one_thread;
  CompareOdometry(first.result, opencv_single.result, &one_thread);
  EXPECT_EQ(one_thread.count(), 0)
      << "OpenCV on " << opencv_threads << " threads and on one: " << one_thread.first();
}

// A prior map of the scene in ORB features (so that the localizer's extractor is plain ORB): every
// third pose of the test drive moved 3 cm sideways, with the scene's exact depth, built by vloc's
// own triangulator.
PriorMap SceneMap(const tracking::testing::SyntheticScene& scene,
                  const std::vector<Rigid3d>& world_from_cam, const OrbExtractor& orb) {
  std::vector<MappingKeyframe> keyframes;
  const Rigid3d sideways(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.03, 0, 0));
  for (size_t k = 0; k < world_from_cam.size(); k += 3) {
    const Rigid3d map_from_cam = world_from_cam[k] * sideways;
    cv::Mat gray;
    cv::Mat depth;
    scene.Render(map_from_cam, &gray, &depth);
    MappingKeyframe keyframe;
    keyframe.timestamp_s = 0.1 * static_cast<double>(k);
    keyframe.name = "map_" + std::to_string(k);
    keyframe.cam_from_map = map_from_cam.Inverse();
    auto features = orb.Extract(gray);
    if (!features.ok()) {
      ADD_FAILURE() << features.status().ToString();
      continue;
    }
    keyframe.features = std::move(*features);
    keyframe.depth_m = DepthFromImage(depth, keyframe.features.keypoints);
    keyframes.push_back(std::move(keyframe));
  }
  MapBuildOptions options;
  options.triangulator = MapTriangulator::kBuiltin;
  options.subpixel_refinement = false;
  // A small vocabulary for ten keyframes, without PCA.
  options.global_descriptor.clusters = 16;
  options.global_descriptor.output_dims = 0;
  auto map = BuildMap(scene.Calibration(SensorType::kRgbd).camera, keyframes, options);
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  return map.ok() ? std::move(*map) : PriorMap(MapMetadata{});
}

TEST_F(DeterminismTest, SingleThreadedLocalizerRepeatsBitForBitWithItsAlignments) {
  auto orb = OrbExtractor::Create({});
  ASSERT_TRUE(orb.ok()) << orb.status().ToString();
  const PriorMap map = SceneMap(scene_, poses_, *orb);
  ASSERT_GT(map.points().size(), 100u);
  const MapIndex index(map);
  LocalizerOptions options;
  options.odometry = SceneOdometryOptions(/*threaded=*/false);
  options.threaded = false;
  options.selection.min_interval_s = 0.0;  // every keyframe to the aligner
  const auto run = [&] {
    auto pipeline = LocalizerPipeline::Create(
        options, scene_.Calibration(SensorType::kRgbd), SensorType::kRgbd, map, index,
        [&](const cv::Mat& image) { return orb->Extract(image); });
    EXPECT_TRUE(pipeline.ok()) << pipeline.status().ToString();
    if (!pipeline.ok()) return LocalizerResult{};
    for (const Frame& frame : frames_) {
      const auto record = (*pipeline)->Process(frame);
      EXPECT_TRUE(record.ok()) << "frame " << frame.index << ": " << record.status().ToString();
    }
    return (*pipeline)->Finish();
  };
  const LocalizerResult first = run();
  const LocalizerResult second = run();
  ASSERT_TRUE(first.aligner_status.ok()) << first.aligner_status.ToString();
  // The alignments must succeed for the test to bite: global localization, the cold start's
  // confirmation and the prior-map term in the local BA all run.
  const auto accepted = std::count_if(
      first.alignments.begin(), first.alignments.end(), [](const AlignmentOutcome& a) {
        return a.status == AlignmentStatus::kAccepted || a.status == AlignmentStatus::kReset;
      });
  EXPECT_GE(accepted, 2) << first.alignments.size() << " alignments";
  std::printf(
      "[ measured ] map of %zu points; %zu alignments, %d accepted or reset; %zu of %zu "
      "frames localized\n",
      map.points().size(), first.alignments.size(), static_cast<int>(accepted),
      first.trajectory.size(), first.frames.size());
  EXPECT_FALSE(first.trajectory.empty()) << "the localizer never placed itself in the map";
  Differences differences;
  CompareLocalizer(first, second, &differences);
  EXPECT_EQ(differences.count(), 0) << "first difference: " << differences.first();
}

// Threaded odometry with the default hand-off (tracking takes the mapper's newest snapshot and
// never waits) tracks against local maps that depend on when the mapper finishes, so it is not
// bit-identical to the single-threaded run (handoff_frames > 0 makes it so:
// odometry_pipeline_test.cc). Tolerance: over this 30-frame, 0.65 m drive the largest
// camera-centre difference to the single-threaded trajectory measured 1.6 to 12 mm in 77 threaded
// runs on 2 cores at load averages 1 to 7 (mostly 3.8 mm), where the single-threaded run's own
// largest error to the ground truth is 6.3 mm. 3 cm is about three times the largest measured.
constexpr double kThreadedToleranceM = 0.03;

TEST_F(DeterminismTest, ThreadedOdometryStaysWithinToleranceOfSingleThreaded) {
  const OdometryRun reference = RunOdometry(scene_, frames_, SceneOdometryOptions(false));
  double largest_m = 0;
  for (int i = 0; i < 2; ++i) {
    const OdometryRun threaded = RunOdometry(scene_, frames_, SceneOdometryOptions(true));
    const double difference_m =
        MaxCentreDistance(reference.result.trajectory, threaded.result.trajectory);
    std::printf("[ measured ] threaded run %d: largest camera-centre difference %.2g m\n", i,
                difference_m);
    largest_m = std::max(largest_m, difference_m);
  }
  EXPECT_LT(largest_m, kThreadedToleranceM);
}

}  // namespace
}  // namespace vloc::pipeline
