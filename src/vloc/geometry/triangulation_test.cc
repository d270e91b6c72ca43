#include "vloc/geometry/triangulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "vloc/testing/random.h"

namespace vloc {
namespace {

constexpr double kDegToRad = 0.017453292519943295769;

Eigen::Vector3d RandomVector(std::mt19937& rng, double sigma) {
  std::normal_distribution<double> normal(0.0, sigma);
  return {normal(rng), normal(rng), normal(rng)};
}

// A camera at `centre` looking roughly at `target` (optical axis z towards it, within ~10 deg)
// with a random roll, as cam_from_world.
Rigid3d CameraLookingAt(std::mt19937& rng, const Eigen::Vector3d& centre,
                        const Eigen::Vector3d& target) {
  const Eigen::Vector3d axis = (target - centre).normalized() + RandomVector(rng, 0.1);
  const Eigen::Quaterniond world_from_cam_rotation =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis) *
      Eigen::Quaterniond(Eigen::AngleAxisd(std::uniform_real_distribution<double>(-3, 3)(rng),
                                           Eigen::Vector3d::UnitZ()));
  const Rigid3d world_from_cam(world_from_cam_rotation, centre);
  return world_from_cam.Inverse();
}

struct Scene {
  Eigen::Vector3d point_in_world;
  std::vector<Rigid3d> cams_from_world;
  std::vector<Eigen::Vector3d> rays_in_cam;        // exact, arbitrary positive length
  std::vector<Eigen::Vector2d> points_normalized;  // exact
};

// A point in a box far from the origin (to exercise conditioning), seen by `num_views` cameras
// 2-10 units away with baselines of ~1 unit.
Scene RandomScene(std::mt19937& rng, int num_views) {
  Scene scene;
  scene.point_in_world = Eigen::Vector3d(100.0, -50.0, 20.0) + RandomVector(rng, 10.0);
  const Eigen::Vector3d direction = RandomVector(rng, 1.0).normalized();
  const double distance = std::uniform_real_distribution<double>(2.0, 10.0)(rng);
  const Eigen::Vector3d mean_centre = scene.point_in_world + distance * direction;
  std::uniform_real_distribution<double> length(0.1, 5.0);
  for (int i = 0; i < num_views; ++i) {
    const Eigen::Vector3d centre = mean_centre + RandomVector(rng, 0.7);
    const Rigid3d cam_from_world = CameraLookingAt(rng, centre, scene.point_in_world);
    const Eigen::Vector3d point_in_cam = cam_from_world * scene.point_in_world;
    scene.cams_from_world.push_back(cam_from_world);
    scene.rays_in_cam.push_back(length(rng) * point_in_cam.normalized());
    scene.points_normalized.push_back(point_in_cam.hnormalized());
  }
  return scene;
}

TEST(TriangulationOptions, Validate) {
  EXPECT_TRUE(TriangulationOptions{}.Validate().ok());
  TriangulationOptions options;
  options.min_parallax_deg = -1.0;
  EXPECT_EQ(options.Validate().code(), StatusCode::kInvalidArgument);
  options.min_parallax_deg = 180.0;
  EXPECT_FALSE(options.Validate().ok());
  options.min_parallax_deg = 2.0;
  options.max_ray_error_deg = 0.0;
  EXPECT_FALSE(options.Validate().ok());
  EXPECT_NE(options.Validate().message().find("max_ray_error_deg"), std::string::npos);
  options.max_ray_error_deg = std::nan("");
  EXPECT_FALSE(options.Validate().ok());
}

TEST(Triangulation, LinearRecoversNoiselessPoints) {
  std::mt19937 rng(201);
  TriangulationOptions options;
  options.min_parallax_deg = 0.5;
  int num_checked = 0;
  for (int i = 0; i < 1000; ++i) {
    const Scene scene = RandomScene(rng, 2 + i % 6);
    for (const TriangulationResult& result :
         {TriangulateLinear(scene.cams_from_world, scene.rays_in_cam, options),
          TriangulateLinearNormalized(scene.cams_from_world, scene.points_normalized, options)}) {
      ASSERT_NE(result.status, TriangulationStatus::kDegenerate);
      if (result.parallax_deg < options.min_parallax_deg) {
        EXPECT_EQ(result.status, TriangulationStatus::kLowParallax);
        continue;
      }
      ++num_checked;
      EXPECT_TRUE(result.ok()) << TriangulationStatusName(result.status);
      EXPECT_TRUE(result.in_front_of_all);
      double expected_min_depth = std::numeric_limits<double>::infinity();
      for (const Rigid3d& cam_from_world : scene.cams_from_world) {
        expected_min_depth =
            std::min(expected_min_depth, (cam_from_world * scene.point_in_world).norm());
      }
      EXPECT_NEAR(result.min_depth, expected_min_depth, 1e-8);
      EXPECT_LT(result.max_ray_error_deg, 1e-7);
      EXPECT_LT((result.point_in_world - scene.point_in_world).norm(), 1e-8);
    }
  }
  EXPECT_GT(num_checked, 1800);
}

TEST(Triangulation, MidpointRecoversNoiselessPoints) {
  std::mt19937 rng(203);
  TriangulationOptions options;
  options.min_parallax_deg = 0.5;
  for (int i = 0; i < 1000; ++i) {
    const Scene scene = RandomScene(rng, 2);
    const Rigid3d& cam1 = scene.cams_from_world[0];
    const Rigid3d& cam2 = scene.cams_from_world[1];
    for (const TriangulationResult& result :
         {TriangulateMidpoint(cam1, scene.rays_in_cam[0], cam2, scene.rays_in_cam[1], options),
          TriangulateMidpointNormalized(cam1, scene.points_normalized[0], cam2,
                                        scene.points_normalized[1], options)}) {
      ASSERT_NE(result.status, TriangulationStatus::kDegenerate);
      if (result.parallax_deg < options.min_parallax_deg) continue;
      EXPECT_TRUE(result.ok()) << TriangulationStatusName(result.status);
      EXPECT_LT((result.point_in_world - scene.point_in_world).norm(), 1e-8);
    }
  }
}

TEST(Triangulation, ParallaxIsTheLargestRayAngle) {
  // Three cameras on a line at x = -1, 0, 3 looking at a point at distance 10 on the z axis.
  const Eigen::Vector3d point_in_world(0.0, 0.0, 10.0);
  std::vector<Rigid3d> cams_from_world;
  std::vector<Eigen::Vector3d> rays_in_cam;
  for (double x : {-1.0, 0.0, 3.0}) {
    cams_from_world.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-x, 0.0, 0.0));
    rays_in_cam.push_back(cams_from_world.back() * point_in_world);
  }
  const TriangulationResult result = TriangulateLinear(cams_from_world, rays_in_cam);
  const double expected_deg = (std::atan(0.1) + std::atan(0.3)) / kDegToRad;
  EXPECT_NEAR(result.parallax_deg, expected_deg, 1e-9);
  EXPECT_NEAR(result.min_depth, std::hypot(10.0, 0.0), 1e-9);
  EXPECT_TRUE(result.ok());
}

TEST(Triangulation, PointBehindACameraIsFlagged) {
  std::mt19937 rng(207);
  for (int i = 0; i < 300; ++i) {
    Scene scene = RandomScene(rng, 2 + i % 4);
    // Turn one camera around (rotate 180 deg about its y axis): its ray now points away, and a
    // consistent observation of the point needs the point behind it.
    const size_t flipped = i % scene.cams_from_world.size();
    const Rigid3d flip(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())),
                       Eigen::Vector3d::Zero());
    scene.cams_from_world[flipped] = flip * scene.cams_from_world[flipped];
    scene.rays_in_cam[flipped] = -(flip * scene.rays_in_cam[flipped]);
    const TriangulationResult linear = TriangulateLinear(scene.cams_from_world, scene.rays_in_cam);
    if (linear.parallax_deg >= 1.0) {
      EXPECT_EQ(linear.status, TriangulationStatus::kBehindCamera);
      EXPECT_FALSE(linear.in_front_of_all);
      EXPECT_LT(linear.min_depth, 0.0);
      // The point itself is still found: the rays are lines, not half-lines, for the solver.
      EXPECT_LT((linear.point_in_world - scene.point_in_world).norm(), 1e-8);
    }
    if (scene.cams_from_world.size() == 2) {
      const TriangulationResult midpoint =
          TriangulateMidpoint(scene.cams_from_world[0], scene.rays_in_cam[0],
                              scene.cams_from_world[1], scene.rays_in_cam[1]);
      EXPECT_EQ(midpoint.status, TriangulationStatus::kBehindCamera);
    }
  }
}

TEST(Triangulation, PointBehindBothCamerasIsFlagged) {
  std::mt19937 rng(209);
  for (int i = 0; i < 200; ++i) {
    const Scene scene = RandomScene(rng, 2);
    // Rays reversed: the lines still meet at the point, but it is behind both cameras.
    const std::vector<Eigen::Vector3d> reversed = {-scene.rays_in_cam[0], -scene.rays_in_cam[1]};
    const TriangulationResult result = TriangulateLinear(scene.cams_from_world, reversed);
    EXPECT_EQ(result.status, TriangulationStatus::kBehindCamera);
    EXPECT_LT(result.min_depth, 0.0);
    const TriangulationResult midpoint = TriangulateMidpoint(scene.cams_from_world[0], reversed[0],
                                                             scene.cams_from_world[1], reversed[1]);
    EXPECT_EQ(midpoint.status, TriangulationStatus::kBehindCamera);
  }
}

TEST(Triangulation, SmallParallaxIsFlagged) {
  std::mt19937 rng(211);
  TriangulationOptions options;
  options.min_parallax_deg = 2.0;
  for (int i = 0; i < 300; ++i) {
    // Baseline 0.1 at distance 20-60: parallax about 0.1-0.3 deg.
    const Eigen::Vector3d point_in_world = RandomVector(rng, 5.0);
    const Eigen::Vector3d direction = RandomVector(rng, 1.0).normalized();
    const double distance = std::uniform_real_distribution<double>(20.0, 60.0)(rng);
    std::vector<Rigid3d> cams_from_world;
    std::vector<Eigen::Vector3d> rays_in_cam;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d centre =
          point_in_world + distance * direction + RandomVector(rng, 0.05);
      cams_from_world.push_back(CameraLookingAt(rng, centre, point_in_world));
      rays_in_cam.push_back(cams_from_world.back() * point_in_world);
    }
    const TriangulationResult linear = TriangulateLinear(cams_from_world, rays_in_cam, options);
    const TriangulationResult midpoint = TriangulateMidpoint(
        cams_from_world[0], rays_in_cam[0], cams_from_world[1], rays_in_cam[1], options);
    for (const TriangulationResult& result : {linear, midpoint}) {
      EXPECT_EQ(result.status, TriangulationStatus::kLowParallax);
      EXPECT_LT(result.parallax_deg, options.min_parallax_deg);
      EXPECT_GT(result.parallax_deg, 0.0);
      EXPECT_TRUE(result.in_front_of_all);
    }
  }
}

TEST(Triangulation, ParallelRaysAndPureRotationAreDegenerate) {
  const Rigid3d cam1 = Rigid3d::Identity();
  const Rigid3d cam2(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-1.0, 0.0, 0.0));
  const Eigen::Vector3d ray(0.1, 0.2, 1.0);
  EXPECT_EQ(TriangulateLinear({cam1, cam2}, {ray, ray}).status, TriangulationStatus::kDegenerate);
  EXPECT_EQ(TriangulateMidpoint(cam1, ray, cam2, ray).status, TriangulationStatus::kDegenerate);
  // Same centre, different orientation: no baseline.
  const Rigid3d rotated(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())),
                        Eigen::Vector3d::Zero());
  const Eigen::Vector3d other_ray(-0.2, 0.0, 1.0);
  EXPECT_EQ(TriangulateLinear({cam1, rotated}, {ray, other_ray}).status,
            TriangulationStatus::kDegenerate);
  EXPECT_EQ(TriangulateMidpoint(cam1, ray, rotated, other_ray).status,
            TriangulationStatus::kDegenerate);
}

TEST(Triangulation, NoisyErrorIsBoundedAndFlaggedByRayError) {
  std::mt19937 rng(213);
  std::normal_distribution<double> noise(0.0, 1e-3);  // ~0.5 px at a 500 px focal length
  TriangulationOptions options;
  options.max_ray_error_deg = 0.5;
  std::vector<double> linear_errors, midpoint_errors;
  for (int i = 0; i < 500; ++i) {
    Scene scene = RandomScene(rng, 2 + i % 5);
    for (Eigen::Vector2d& point : scene.points_normalized) {
      point += testing::DrawVector<2>(noise, rng);
    }
    const TriangulationResult linear =
        TriangulateLinearNormalized(scene.cams_from_world, scene.points_normalized, options);
    if (linear.parallax_deg < options.min_parallax_deg) continue;
    // First-order bound: depth error ~ depth^2 / baseline * angular noise; with depth <= ~12,
    // baseline >= ~0.2 (parallax >= 1 deg) and noise ~1e-3 that is ~0.7; allow margin for tails.
    const double depth = linear.min_depth;
    const double bound = 10.0 * 1e-3 * depth / (options.min_parallax_deg * kDegToRad) + 1e-3;
    linear_errors.push_back((linear.point_in_world - scene.point_in_world).norm());
    EXPECT_LT(linear_errors.back(), bound);
    EXPECT_TRUE(linear.ok()) << TriangulationStatusName(linear.status);
    EXPECT_LT(linear.max_ray_error_deg, 0.5);
    EXPECT_GT(linear.max_ray_error_deg, 0.0);
    if (scene.cams_from_world.size() == 2) {
      const TriangulationResult midpoint = TriangulateMidpointNormalized(
          scene.cams_from_world[0], scene.points_normalized[0], scene.cams_from_world[1],
          scene.points_normalized[1], options);
      midpoint_errors.push_back((midpoint.point_in_world - scene.point_in_world).norm());
      EXPECT_LT(midpoint_errors.back(), bound);
    }
  }
  ASSERT_GT(linear_errors.size(), 300u);
  ASSERT_GT(midpoint_errors.size(), 50u);
  std::sort(linear_errors.begin(), linear_errors.end());
  std::sort(midpoint_errors.begin(), midpoint_errors.end());
  const double linear_median = linear_errors[linear_errors.size() / 2];
  const double midpoint_median = midpoint_errors[midpoint_errors.size() / 2];
  EXPECT_LT(linear_median, 0.05);
  EXPECT_LT(midpoint_median, 0.05);
  EXPECT_GT(linear_median, 0.0);

  // An outlier observation in one view is caught by the ray-error check.
  Scene scene = RandomScene(rng, 3);
  scene.points_normalized[1] += Eigen::Vector2d(0.1, -0.05);  // ~6 deg off
  const TriangulationResult outlier =
      TriangulateLinearNormalized(scene.cams_from_world, scene.points_normalized, options);
  EXPECT_EQ(outlier.status, TriangulationStatus::kLargeError);
  EXPECT_GT(outlier.max_ray_error_deg, options.max_ray_error_deg);
}

TEST(Triangulation, CheckTriangulatedPointAgreesWithSolver) {
  std::mt19937 rng(217);
  for (int i = 0; i < 200; ++i) {
    const Scene scene = RandomScene(rng, 3);
    const TriangulationResult solved = TriangulateLinear(scene.cams_from_world, scene.rays_in_cam);
    const TriangulationResult checked =
        CheckTriangulatedPoint(scene.cams_from_world, scene.rays_in_cam, scene.point_in_world);
    EXPECT_EQ(solved.status, checked.status);
    EXPECT_NEAR(solved.parallax_deg, checked.parallax_deg, 1e-9);
    EXPECT_NEAR(solved.min_depth, checked.min_depth, 1e-8);
  }
}

TEST(TriangulationDeathTest, PreconditionsAreChecked) {
  const Rigid3d cam = Rigid3d::Identity();
  const Eigen::Vector3d ray(0.0, 0.0, 1.0);
  EXPECT_DEATH(TriangulateLinear({cam}, {ray}), "two views");
  EXPECT_DEATH(TriangulateLinear({cam, cam}, {ray}), "");
  EXPECT_DEATH(TriangulateMidpoint(cam, ray, cam, Eigen::Vector3d::Zero()), "zero-length");
  TriangulationOptions bad;
  bad.min_parallax_deg = -1.0;
  EXPECT_DEATH(TriangulateLinear({cam, cam}, {ray, ray}, bad), "min_parallax_deg");
}

}  // namespace
}  // namespace vloc
