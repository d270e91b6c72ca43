// Benchmarks of the per-frame pose refinement (the tracker runs it twice a frame; with a rolling
// shutter the final solve also estimates the angular velocity) and of a local bundle adjustment
// window.

#include <benchmark/benchmark.h>

#include "vloc/optim/optim_test_util.h"
#include "vloc/optim/bundle_adjustment.h"
#include "vloc/optim/pose_refinement.h"

namespace vloc::optim {
namespace {

// Args: correspondences; 1 for the rolling-shutter model (angular velocity estimated too, rows
// read in 20 ms), 0 for a global shutter.
void BM_RefinePose(benchmark::State& state) {
  std::mt19937 rng(1);
  const PinholeIntrinsics k = test::TestIntrinsics();
  const Rigid3d cam_from_world = test::Perturb(Rigid3d::Identity(), 0.5, 0.1, rng);
  const bool rolling = state.range(1) != 0;
  std::vector<PoseCorrespondence> correspondences;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const Eigen::Vector3d& point_in_cam :
       test::PointsInFront(static_cast<int>(state.range(0)), rng)) {
    PoseCorrespondence c;
    c.point_in_world = cam_from_world.Inverse() * point_in_cam;
    c.observation = test::Observe(k, point_in_cam, 1.0, /*stereo=*/true, rng);
    if (unit(rng) < 0.2) c.observation.pixel += Eigen::Vector2d(30, -20);
    if (rolling) c.row_time_s = (c.observation.pixel.y() - k.cy) * 0.020 / 480.0;
    correspondences.push_back(c);
  }
  const Rigid3d initial = test::Perturb(cam_from_world, 0.05, 0.02, rng);
  const AngularVelocityPrior prior{Eigen::Vector3d(0.1, -0.2, 0.05), 0.2};
  for (auto _ : state) {
    benchmark::DoNotOptimize(RefinePose(k, correspondences, initial, PoseRefinementOptions(),
                                        rolling ? &prior : nullptr));
  }
}
BENCHMARK(BM_RefinePose)
    ->Args({150, 0})
    ->Args({150, 1})
    ->Args({400, 0})
    ->Args({400, 1})
    ->Unit(benchmark::kMillisecond);

// A local window as the odometry's mapper builds it: 10 free and 10 fixed keyframes 0.2 m apart,
// 2000 points each seen by 4 keyframes, stereo observations with 10 % outliers.
// Arg: 0 sparse Schur, 1 dense Schur.
void BM_LocalBundle(benchmark::State& state) {
  std::mt19937 rng(2);
  const PinholeIntrinsics k = test::TestIntrinsics();
  BundleProblem problem;
  problem.intrinsics = k;
  for (int j = 0; j < 20; ++j) {
    Rigid3d pose;
    pose.translation = Eigen::Vector3d(0.0, 0.0, -0.2 * j);
    problem.keyframes.push_back({test::Perturb(pose, 0.01, 0.002, rng), j >= 10});
  }
  std::uniform_int_distribution<int> first(0, 16);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::vector<Eigen::Vector3d> points = test::PointsInFront(2000, rng);
  for (size_t i = 0; i < points.size(); ++i) {
    const int j0 = first(rng);
    problem.points.push_back({points[i] + Eigen::Vector3d(0.0, 0.0, 0.2 * j0), false});
    for (int j = j0; j < j0 + 4; ++j) {
      const Eigen::Vector3d in_cam = problem.keyframes[j].cam_from_odom * problem.points[i].point_in_odom;
      if (in_cam.z() < 0.5) continue;
      BundleObservation o;
      o.keyframe = j;
      o.point = static_cast<int>(i);
      o.observation = test::Observe(k, in_cam, 1.0, /*stereo=*/true, rng);
      if (unit(rng) < 0.1) o.observation.pixel += Eigen::Vector2d(15, -10);
      problem.observations.push_back(o);
    }
    const double dz = 0.05 * unit(rng);  // z first, as gcc drew them: the same problem from
    const double dx = 0.02 * unit(rng);  // every compiler
    problem.points[i].point_in_odom += Eigen::Vector3d(dx, 0.0, dz);
  }
  BundleOptions options;
  options.linear_solver =
      state.range(0) == 1 ? BundleLinearSolver::kDenseSchur : BundleLinearSolver::kSparseSchur;
  for (auto _ : state) benchmark::DoNotOptimize(SolveBundle(problem, options));
}
BENCHMARK(BM_LocalBundle)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vloc::optim
