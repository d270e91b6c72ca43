// Benchmarks of the per-frame pose refinement (the tracker runs it twice a frame) and of a
// local bundle adjustment window.

#include <benchmark/benchmark.h>

#include "vloc/optim/optim_test_util.h"
#include "vloc/optim/pose_refinement.h"

namespace vloc::optim {
namespace {

void BM_RefinePose(benchmark::State& state) {
  std::mt19937 rng(1);
  const PinholeIntrinsics k = test::TestIntrinsics();
  const Rigid3d cam_from_world = test::Perturb(Rigid3d::Identity(), 0.5, 0.1, rng);
  std::vector<PoseCorrespondence> correspondences;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const Eigen::Vector3d& point_in_cam :
       test::PointsInFront(static_cast<int>(state.range(0)), rng)) {
    PoseCorrespondence c;
    c.point_in_world = cam_from_world.Inverse() * point_in_cam;
    c.observation = test::Observe(k, point_in_cam, 1.0, /*stereo=*/true, rng);
    if (unit(rng) < 0.2) c.observation.pixel += Eigen::Vector2d(30, -20);
    correspondences.push_back(c);
  }
  const Rigid3d initial = test::Perturb(cam_from_world, 0.05, 0.02, rng);
  for (auto _ : state) {
    benchmark::DoNotOptimize(RefinePose(k, correspondences, initial));
  }
}
BENCHMARK(BM_RefinePose)->Arg(150)->Arg(400)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vloc::optim
