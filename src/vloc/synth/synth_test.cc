// Tests of the synthetic world on small renders: exact depth, stereo geometry, poses that
// reproduce the images, determinism, and sessions that differ.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "vloc/dataset/vloc_format.h"
#include "vloc/features/orb_extractor.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/synth/check.h"
#include "vloc/synth/session_renderer.h"
#include "vloc/synth/synth.h"
#include "vloc/testing/test_data.h"
#include "vloc/util/file.h"

namespace vloc::synth {
namespace {

// Worlds are built once per test binary (texture generation takes a second).
const World& ReferenceWorld() {
  static const World world = World::Build({1, 0});
  return world;
}

SessionSpec Spec(const std::string& name) { return MakeSessionSpec(name).value(); }

Trajectory ShortTrajectory(int frames) {
  TrajectoryOptions options;
  options.num_frames = frames;
  return MakeTrajectory(ReferenceWorld().loop(), options);
}

double MeanAbsDifference(const RgbImage& a, const RgbImage& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.data.size(); ++i) sum += std::abs(a.data[i] - b.data[i]);
  return sum / static_cast<double>(a.data.size());
}

class SynthRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto renderer = SessionRenderer::Create(ReferenceWorld(), Spec("day"), kIntrinsics, 0.12, 7);
    ASSERT_TRUE(renderer.ok()) << renderer.status().ToString();
    renderer_ = std::move(renderer).value();
  }
  StereoFrame RenderAt(const Rigid3d& world_from_cam) {
    StereoFrame frame;
    const Status status = renderer_->Render(1.0, world_from_cam, std::nullopt, std::nullopt, 0.1,
                                            true, true, &frame);
    EXPECT_TRUE(status.ok()) << status.ToString();
    return frame;
  }
  const PinholeIntrinsics kIntrinsics = DefaultIntrinsics(160, 120);
  std::unique_ptr<SessionRenderer> renderer_;
};

TEST_F(SynthRenderTest, DepthAtTheProjectionOfARayCastPointIsItsDepth) {
  const Trajectory trajectory = ShortTrajectory(40);
  int checked = 0;
  for (size_t f = 0; f < trajectory.size(); f += 13) {
    const Rigid3d& world_from_cam = trajectory[f].world_from_cam;
    const StereoFrame frame = RenderAt(world_from_cam);
    for (int v = 10; v < kIntrinsics.height; v += 25) {
      for (int u = 10; u < kIntrinsics.width; u += 25) {
        const Eigen::Vector3d ray((u - kIntrinsics.cx) / kIntrinsics.fx,
                                  (v - kIntrinsics.cy) / kIntrinsics.fy, 1.0);
        const auto hit = ReferenceWorld().RayCast(world_from_cam.translation,
                                                  world_from_cam.rotation * ray);
        if (!hit) continue;
        // The ray's direction has z = 1 in the camera, so the hit distance is the depth.
        const double rendered = frame.depth.at(u, v);
        // Skip pixels on an occlusion edge, where a neighbour differs a lot.
        const double right = frame.depth.at(u + 1, v), below = frame.depth.at(u, v + 1);
        if (std::abs(right - rendered) > 0.05 * rendered || std::abs(below - rendered) > 0.05 * rendered) continue;
        EXPECT_NEAR(rendered, hit->distance, 0.005 * hit->distance) << "pixel " << u << "," << v;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 40);
}

TEST_F(SynthRenderTest, SkyHasNoDepthAndSurfacesHavePositiveDepth) {
  // Looking out through a south opening, slightly upwards: some sky.
  Eigen::Matrix3d world_from_cam_rotation;
  world_from_cam_rotation.col(2) = Eigen::Vector3d(0, -1, 0.8).normalized();  // forward
  world_from_cam_rotation.col(0) = world_from_cam_rotation.col(2).cross(Eigen::Vector3d::UnitZ()).normalized();
  world_from_cam_rotation.col(1) = world_from_cam_rotation.col(2).cross(world_from_cam_rotation.col(0));
  const Rigid3d world_from_cam(Eigen::Quaterniond(world_from_cam_rotation), {22.5, 0.6, 1.6});
  const StereoFrame frame = RenderAt(world_from_cam);
  int sky = 0, surface = 0;
  for (float d : frame.depth.data) (d == 0.0f ? sky : surface)++;
  EXPECT_GT(sky, 0);
  EXPECT_GT(surface, 0);
}

// A small bright marker in front of the camera: its disparity between the rectified images is
// fx * baseline / depth.
TEST(SynthStereo, DisparityMatchesDepthAndBaseline) {
  const PinholeIntrinsics k = DefaultIntrinsics(320, 240);
  WorldOptions options;
  World world = World::Build(options);
  SessionSpec spec = Spec("day");
  auto renderer = SessionRenderer::Create(world, spec, k, 0.12, 3);
  ASSERT_TRUE(renderer.ok()) << renderer.status().ToString();
  // Camera facing the north wall (y = 36) from 4 m, at a wall region without posters: use image
  // correlation of a horizontal strip instead of a marker.
  Eigen::Matrix3d r;
  r.col(2) = Eigen::Vector3d(0, 1, 0);
  r.col(0) = r.col(2).cross(Eigen::Vector3d::UnitZ());
  r.col(1) = r.col(2).cross(r.col(0));
  const Rigid3d world_from_cam(Eigen::Quaterniond(r), {20.0, 34.2, 1.5});
  StereoFrame frame;
  ASSERT_TRUE((*renderer)->Render(0.0, world_from_cam, std::nullopt, std::nullopt, 0.1, true, true, &frame).ok());
  const int v = k.height / 2, u0 = k.width / 2;
  const double depth = frame.depth.at(u0, v);
  ASSERT_GT(depth, 0.5);
  const double expected = k.fx * 0.12 / depth;
  // Best integer-plus-parabola disparity of a 41 x 21 window by sum of squared differences.
  auto ssd = [&](int d) {
    double s = 0;
    for (int dv = -10; dv <= 10; ++dv) {
      for (int du = -20; du <= 20; ++du) {
        for (int c = 0; c < 3; ++c) {
          const double a = frame.left.at(u0 + du, v + dv)[c];
          const double b = frame.right.at(u0 + du - d, v + dv)[c];
          s += (a - b) * (a - b);
        }
      }
    }
    return s;
  };
  int best = 0;
  double best_cost = 1e300;
  for (int d = 0; d < 40; ++d) {
    const double c = ssd(d);
    if (c < best_cost) {
      best_cost = c;
      best = d;
    }
  }
  const double cm = ssd(best - 1), cp = ssd(best + 1);
  const double subpixel = best + 0.5 * (cm - cp) / std::max(cm - 2 * best_cost + cp, 1e-9);
  EXPECT_NEAR(subpixel, expected, 0.35) << "depth " << depth;
}

TEST_F(SynthRenderTest, SamePoseRendersIdenticalImages) {
  const Trajectory trajectory = ShortTrajectory(5);
  const StereoFrame a = RenderAt(trajectory[4].world_from_cam);
  const StereoFrame b = RenderAt(trajectory[4].world_from_cam);
  EXPECT_EQ(a.left.data, b.left.data);
  EXPECT_EQ(a.depth.data, b.depth.data);
  const StereoFrame c = RenderAt(trajectory[3].world_from_cam);
  EXPECT_NE(a.left.data, c.left.data);
}

TEST(SynthSessions, ConditionsChangeTheImageMoreThanAGain) {
  const PinholeIntrinsics k = DefaultIntrinsics(160, 120);
  const Rigid3d pose = ShortTrajectory(10)[9].world_from_cam;
  auto render = [&](const std::string& name) {
    const SessionSpec spec = Spec(name);
    const World* world = &ReferenceWorld();
    std::unique_ptr<World> changed;
    if (spec.world_variant != 0) {
      changed = std::make_unique<World>(World::Build({1, spec.world_variant}));
      world = changed.get();
    }
    auto renderer = SessionRenderer::Create(*world, spec, k, 0.12, 5);
    EXPECT_TRUE(renderer.ok());
    StereoFrame frame;
    EXPECT_TRUE((*renderer)->Render(0.0, pose, std::nullopt, std::nullopt, 0.1, false, false, &frame).ok());
    return frame.left;
  };
  const RgbImage day = render("day");
  for (const char* name : {"night", "dusk", "season", "fog"}) {
    const RgbImage other = render(name);
    EXPECT_GT(MeanAbsDifference(day, other), 8.0) << name;
  }
  EXPECT_FALSE(MakeSessionSpec("sunday").ok());
}

TEST(SynthWorld, SeedsGiveDifferentWorldsAndTheSameSeedTheSameWorld) {
  const World a = World::Build({1, 0});
  const World b = World::Build({2, 0});
  const World c = World::Build({1, 1});
  EXPECT_EQ(a.materials()[0].texture.rgb, ReferenceWorld().materials()[0].texture.rgb);
  EXPECT_NE(a.materials()[0].texture.rgb, b.materials()[0].texture.rgb);
  EXPECT_NE(a.triangle_count(), c.triangle_count() + 1000000);  // both build
  // The changed variant keeps the structure (walls, pillars) but moves cars.
  const Eigen::Vector3d origin(8.0, 8.0, 1.0);
  int same = 0, total = 0;
  for (int i = 0; i < 72; ++i) {
    const double angle = i * 3.14159265358979 / 36.0;
    const Eigen::Vector3d dir(std::cos(angle), std::sin(angle), -0.1);
    const auto ha = a.RayCast(origin, dir), hc = c.RayCast(origin, dir);
    if (!ha || !hc) continue;
    ++total;
    same += std::abs(ha->distance - hc->distance) < 1e-6;
  }
  EXPECT_GT(same, total / 4);
  EXPECT_LT(same, total);
}

TEST(SynthDataset, WritesReadableSequencesDeterministicallyWithPosesThatReproduceTheImages) {
  const std::string dir = testing::MakeTempDir("synth_dataset");
  SynthOptions options;
  options.num_frames = 3;
  options.width = 128;
  options.height = 96;
  options.sessions = {"day", "night"};
  options.show_progress = false;
  options.out_dir = JoinPath(dir, "a");
  ASSERT_TRUE(RenderSynthDataset(options).ok());
  options.out_dir = JoinPath(dir, "b");
  ASSERT_TRUE(RenderSynthDataset(options).ok());
  options.out_dir = JoinPath(dir, "c");
  options.seed = 2;
  ASSERT_TRUE(RenderSynthDataset(options).ok());
  for (const char* file : {"day/left/000002.png", "night/right/000001.png", "day/groundtruth.txt"}) {
    const auto a = ReadFile(JoinPath(dir, std::string("a/") + file));
    const auto b = ReadFile(JoinPath(dir, std::string("b/") + file));
    ASSERT_TRUE(a.ok() && b.ok()) << file;
    EXPECT_EQ(*a, *b) << file;
  }
  EXPECT_NE(*ReadFile(JoinPath(dir, "a/day/left/000002.png")),
            *ReadFile(JoinPath(dir, "c/day/left/000002.png")));

  // Read back: calibration, baseline and the pose of frame 2, re-rendered, give the same image.
  auto sequence = ReadVlocSequence(JoinPath(dir, "a/day"));
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->size(), 3u);
  EXPECT_NEAR(sequence->calibration().baseline_m, 0.12, 1e-12);
  const auto pose = sequence->ReferencePoseAt(2);
  ASSERT_TRUE(pose.has_value());
  auto frame = sequence->LoadFrame(2);
  ASSERT_TRUE(frame.ok());
  const SessionSpec spec = Spec("day");
  auto renderer = SessionRenderer::Create(ReferenceWorld(), spec, DefaultIntrinsics(128, 96),
                                          0.12, SessionSeed(1, "day"));
  ASSERT_TRUE(renderer.ok());
  StereoFrame rendered;
  ASSERT_TRUE((*renderer)->Render(sequence->timestamp_s(2), *pose, std::nullopt, std::nullopt, 0.1,
                                  false, false, &rendered).ok());
  int differing = 0;
  for (int v = 0; v < 96; ++v) {
    for (int u = 0; u < 128; ++u) {
      const auto bgr = frame->left.at<cv::Vec3b>(v, u);
      for (int c = 0; c < 3; ++c) differing += bgr[2 - c] != rendered.left.at(u, v)[c];
    }
  }
  // The pose read from groundtruth.txt (printed with 17 digits) reproduces the written image.
  EXPECT_EQ(differing, 0);

  EXPECT_FALSE(ReadSynthManifest(JoinPath(dir, "a/day")).ok());
  SynthOptions bad = options;
  bad.sessions = {"noon"};
  EXPECT_EQ(RenderSynthDataset(bad).status().code(), StatusCode::kInvalidArgument);
}

// ORB with mutual nearest neighbours and the ratio test, optionally with every match moved by
// `shift_px` in the second image (then hardly any match may count as correct).
PairMatcher OrbMatcher(double shift_px = 0.0) {
  auto orb = std::make_shared<OrbExtractor>(OrbExtractor::Create(OrbExtractorOptions()).value());
  return [orb, shift_px](const cv::Mat& a, const cv::Mat& b) -> Result<std::vector<PointMatch>> {
    VLOC_ASSIGN_OR_RETURN(const FeatureSet fa, orb->Extract(a));
    VLOC_ASSIGN_OR_RETURN(const FeatureSet fb, orb->Extract(b));
    VLOC_ASSIGN_OR_RETURN(const auto matches, MatchFeatures(fa, fb, DescriptorMatchOptions()));
    std::vector<PointMatch> points;
    for (const Match& m : matches) {
      points.push_back({fa.keypoints[m.query].x, fa.keypoints[m.query].y,
                        fb.keypoints[m.train].x + shift_px, fb.keypoints[m.train].y});
    }
    return points;
  };
}

TEST(SynthCheck, CountsCorrectMatchesWithinAndAcrossConditions) {
  const std::string dir = testing::MakeTempDir("synth_check");
  SynthOptions options;
  options.num_frames = 5;
  options.width = 320;
  options.height = 240;
  options.sessions = {"day", "night", "day_reverse"};
  options.show_progress = false;
  options.out_dir = dir;
  ASSERT_TRUE(RenderSynthDataset(options).ok());
  CheckOptions check;
  check.max_pairs_per_session = 2;
  const auto report =
      CheckDifficulty(dir, check, {{"orb", OrbMatcher(), "mutual NN, ratio 0.8"}, {"shifted", OrbMatcher(8.0), "orb, moved by 8 px"}});
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->features.size(), 2u);
  const FeatureDifficulty& orb = report->features[0];
  EXPECT_EQ(orb.same_condition.correct_matches.size(), 2u);
  // Within the day session, 1 m apart, most ORB matches are right.
  EXPECT_GT(orb.same_condition.median_correct, 40.0);
  EXPECT_GT(orb.same_condition.median_correct, 0.5 * orb.same_condition.median_total);
  // Night is the only cross-condition row (reverse sessions are skipped) and is much harder.
  ASSERT_EQ(orb.cross_condition.size(), 1u);
  EXPECT_EQ(orb.cross_condition[0].session, "night");
  EXPECT_LT(orb.cross_condition[0].ratio_to_same, 0.5);
  // The same matches moved by 8 px are wrong (but for the odd wrong match that the shift puts
  // right, in repetitive texture).
  const FeatureDifficulty& shifted = report->features[1];
  EXPECT_EQ(shifted.same_condition.median_total, orb.same_condition.median_total);
  EXPECT_LT(shifted.same_condition.median_correct, 0.1 * orb.same_condition.median_correct);
  EXPECT_NE(FormatCheckReport(*report).find("night"), std::string::npos);

  EXPECT_EQ(CheckDifficulty(JoinPath(dir, "day"), check, {{"orb", OrbMatcher(), "mutual NN, ratio 0.8"}}).status().code(),
            StatusCode::kNotFound);
  check.map_session = "dusk";
  EXPECT_EQ(CheckDifficulty(dir, check, {{"orb", OrbMatcher(), "mutual NN, ratio 0.8"}}).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(CheckDifficulty(dir, check, {}).status().code(), StatusCode::kInvalidArgument);
}

TEST(SynthTrajectory, LapsWithLateralOffsetsAndReverseDriving) {
  const DrivingLoop& loop = ReferenceWorld().loop();
  TrajectoryOptions options;
  options.fps = 10.0;
  options.speed_mps = 5.0;
  options.lap_offsets_m = {0.0, 1.0};
  const double lap_frames = LoopLength(loop) / options.speed_mps * options.fps;
  options.num_frames = static_cast<int>(2 * lap_frames) + 2;
  const Trajectory forward = MakeTrajectory(loop, options);
  // Half way through the second lap (offset blended in over its first 15 m) the camera is about
  // 1 m further left (towards the loop's centre, counter-clockwise) than one lap before.
  const size_t i = static_cast<size_t>(0.5 * lap_frames);
  const size_t j = static_cast<size_t>(1.5 * lap_frames);
  const Eigen::Vector3d centre(0.5 * (loop.x_min + loop.x_max), 0.5 * (loop.y_min + loop.y_max), 0);
  auto to_centre = [&](const Rigid3d& pose) {
    const Eigen::Vector3d d = pose.translation - centre;
    return std::hypot(d.x(), d.y());
  };
  // Same place to within the wobble (0.15 m) and the frame spacing (0.5 m along the loop).
  EXPECT_NEAR(to_centre(forward[i].world_from_cam) - to_centre(forward[j].world_from_cam), 1.0, 0.35);
  EXPECT_LT((forward[i].world_from_cam.translation - forward[j].world_from_cam.translation).norm(), 1.6);
  // Reverse: the same loop the other way round, at the same height.
  options.reversed = true;
  options.lap_offsets_m = {0.0};
  const Trajectory reverse = MakeTrajectory(loop, options);
  const Eigen::Vector3d forward_axis = forward[i].world_from_cam.rotation * Eigen::Vector3d::UnitZ();
  int opposite = 0, checked = 0;
  for (size_t k = 0; k < reverse.size(); k += 7) {
    const Rigid3d& pose = reverse[k].world_from_cam;
    if ((pose.translation - forward[i].world_from_cam.translation).norm() > 1.0) continue;
    ++checked;
    opposite += forward_axis.dot(pose.rotation * Eigen::Vector3d::UnitZ()) < -0.9;
  }
  EXPECT_GT(checked, 0);
  EXPECT_EQ(opposite, checked);
  EXPECT_NEAR(reverse[5].world_from_cam.translation.z(), 1.3, 0.05);
  EXPECT_TRUE(MakeSessionSpec("night_reverse")->reversed);
}

TEST(SynthDataset, RgbdPresetWritesSixteenBitDepthThatMatchesTheRenderedDepth) {
  auto preset = PresetOptions("small_rgbd");
  ASSERT_TRUE(preset.ok());
  EXPECT_TRUE(preset->rgbd);
  EXPECT_EQ(preset->num_frames, 200);
  auto benchmark = PresetOptions("benchmark");
  ASSERT_TRUE(benchmark.ok());
  EXPECT_GE(benchmark->num_frames * static_cast<int>(benchmark->sessions.size()), 5000);
  EXPECT_GE(benchmark->lap_offsets_m.size(), 3u);
  EXPECT_FALSE(PresetOptions("huge").ok());

  SynthOptions options = *preset;
  options.num_frames = 2;
  options.width = 128;
  options.height = 96;
  options.sessions = {"day"};
  options.show_progress = false;
  options.out_dir = testing::MakeTempDir("synth_rgbd");
  ASSERT_TRUE(RenderSynthDataset(options).ok());
  auto sequence = ReadVlocSequence(JoinPath(options.out_dir, "day"));
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  auto frame = sequence->LoadFrame(1);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  ASSERT_EQ(frame->depth.type(), CV_32FC1);
  auto renderer = SessionRenderer::Create(ReferenceWorld(), Spec("day"), DefaultIntrinsics(128, 96),
                                          0.12, SessionSeed(1, "day"));
  ASSERT_TRUE(renderer.ok());
  StereoFrame rendered;
  ASSERT_TRUE((*renderer)->Render(sequence->timestamp_s(1), *sequence->ReferencePoseAt(1),
                                  std::nullopt, std::nullopt, 0.1, false, true, &rendered).ok());
  int valid = 0;
  for (int v = 0; v < 96; ++v) {
    for (int u = 0; u < 128; ++u) {
      const float written = frame->depth.at<float>(v, u), exact = rendered.depth.at(u, v);
      if (exact <= 0.0f || exact > 65.0f) continue;
      EXPECT_NEAR(written, exact, 0.0006) << u << "," << v;  // 1 mm steps
      ++valid;
    }
  }
  EXPECT_GT(valid, 128 * 96 / 2);
}

}  // namespace
}  // namespace vloc::synth
