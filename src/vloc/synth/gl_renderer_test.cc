// The renderer's colour path: sensor noise with the variance of the sensor model, motion blur
// that averages its sub-exposures (by reprojection), and the checks of RenderColor's arguments.

#include "vloc/synth/gl_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "vloc/synth/session.h"
#include "vloc/synth/session_renderer.h"

namespace vloc::synth {
namespace {

const World& TestWorld() {
  static const World world = World::Build({1, 0});
  return world;
}

class GlRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    GlRendererOptions options;
    options.width = kIntrinsics.width;
    options.height = kIntrinsics.height;
    auto renderer = GlRenderer::Create(options);
    ASSERT_TRUE(renderer.ok()) << renderer.status().ToString();
    renderer_ = std::move(renderer).value();
    ASSERT_TRUE(renderer_->LoadScene(TestWorld(), MakeSessionSpec("day")->lighting).ok());
    TrajectoryOptions trajectory;
    trajectory.num_frames = 5;
    cam_from_world_ = MakeTrajectory(TestWorld().loop(), trajectory)[4].world_from_cam.Inverse();
  }
  RgbImage Render(const std::vector<Rigid3d>& poses, const SensorModel& sensor,
                  std::uint64_t seed) {
    std::vector<RgbImage> images;
    const Status status = renderer_->RenderColor({{poses, seed}}, kIntrinsics, sensor, 1.0, &images);
    EXPECT_TRUE(status.ok()) << status.ToString();
    return images.empty() ? RgbImage() : images[0];
  }
  const PinholeIntrinsics kIntrinsics = DefaultIntrinsics(160, 120);
  std::unique_ptr<GlRenderer> renderer_;
  Rigid3d cam_from_world_;
};

TEST_F(GlRendererTest, NoiseHasTheSensorModelsVariance) {
  SensorModel sensor;
  sensor.read_noise = 4.0;
  sensor.shot_noise = 0.6;
  const RgbImage a = Render({cam_from_world_}, sensor, 1);
  const RgbImage b = Render({cam_from_world_}, sensor, 2);
  // a - b has twice the variance of one image's noise, read^2 + shot * value.
  double ratio_sum = 0.0, difference_sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    const double mean = 0.5 * (a.data[i] + b.data[i]);
    if (mean < 40 || mean > 215) continue;  // away from clamping
    const double d = static_cast<double>(a.data[i]) - b.data[i];
    ratio_sum += d * d / (2.0 * (16.0 + 0.6 * mean));
    difference_sum += d;
    ++n;
  }
  ASSERT_GT(n, 5000);
  std::printf("noise variance / model: %.3f over %d samples\n", ratio_sum / n, n);
  EXPECT_NEAR(ratio_sum / n, 1.0, 0.1);
  EXPECT_NEAR(difference_sum / n, 0.0, 0.2);
}

TEST_F(GlRendererTest, MotionBlurAveragesItsSubExposures) {
  SensorModel sensor;
  sensor.read_noise = 0.0;
  sensor.shot_noise = 0.0;
  const RgbImage one = Render({cam_from_world_}, sensor, 1);
  // Three equal sub-exposures are the image itself (the taps fall on pixel centres), up to float
  // rounding.
  const RgbImage three = Render({cam_from_world_, cam_from_world_, cam_from_world_}, sensor, 1);
  int max_difference = 0;
  for (size_t i = 0; i < one.data.size(); ++i) {
    max_difference = std::max(max_difference, std::abs(one.data[i] - three.data[i]));
  }
  EXPECT_LE(max_difference, 1);
  // Sub-exposures along a motion blur the image: less energy in horizontal gradients (averaging
  // two shifted copies halves the squared gradient where their edges do not coincide).
  const Rigid3d moved = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3, 0, 0)) *
                        cam_from_world_;
  const RgbImage blurred = Render({cam_from_world_, moved}, sensor, 1);
  auto gradient = [&](const RgbImage& image) {
    double sum = 0.0;
    for (int v = 0; v < image.height; ++v) {
      for (int u = 1; u < image.width; ++u) {
        const double g = image.at(u, v)[1] - image.at(u - 1, v)[1];
        sum += g * g;
      }
    }
    return sum;
  };
  EXPECT_LT(gradient(blurred), 0.8 * gradient(one));
}

TEST_F(GlRendererTest, RejectsBadViews) {
  std::vector<RgbImage> images;
  const SensorModel sensor;
  EXPECT_FALSE(renderer_->RenderColor({}, kIntrinsics, sensor, 1.0, &images).ok());
  EXPECT_FALSE(renderer_->RenderColor({{{}, 1}}, kIntrinsics, sensor, 1.0, &images).ok());
  const ColorView one{{cam_from_world_}, 1}, two{{cam_from_world_, cam_from_world_}, 2};
  EXPECT_FALSE(renderer_->RenderColor({one, two}, kIntrinsics, sensor, 1.0, &images).ok());
  EXPECT_FALSE(renderer_->RenderColor({one, one, one}, kIntrinsics, sensor, 1.0, &images).ok());
  const ColorView too_many{std::vector<Rigid3d>(kMaxSubExposures + 1, cam_from_world_), 1};
  EXPECT_FALSE(renderer_->RenderColor({too_many}, kIntrinsics, sensor, 1.0, &images).ok());
  EXPECT_FALSE(renderer_->RenderColor({one}, DefaultIntrinsics(80, 60), sensor, 1.0, &images).ok());
  ASSERT_TRUE(renderer_->RenderColor({one, one}, kIntrinsics, sensor, 1.0, &images).ok());
  ASSERT_EQ(images.size(), 2u);
  // The same pose in both views with another noise seed: nearly, but not exactly, equal.
  EXPECT_NE(images[0].data, images[1].data);
}

}  // namespace
}  // namespace vloc::synth
