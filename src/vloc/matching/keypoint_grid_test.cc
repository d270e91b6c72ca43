#include "vloc/matching/keypoint_grid.h"

#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <random>

namespace vloc {
namespace {

std::vector<Keypoint> RandomKeypoints(int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> x(0.0F, 640.0F);
  std::uniform_real_distribution<float> y(0.0F, 480.0F);
  std::uniform_int_distribution<int> octave(0, 7);
  std::vector<Keypoint> keypoints(n);
  for (Keypoint& kp : keypoints) {
    kp.x = x(rng);
    kp.y = y(rng);
    kp.octave = octave(rng);
  }
  return keypoints;
}

TEST(KeypointGridTest, AgreesWithBruteForce) {
  std::mt19937 rng(7);
  const std::vector<Keypoint> keypoints = RandomKeypoints(2000, rng);
  std::uniform_real_distribution<float> x(-50.0F, 700.0F);
  std::uniform_real_distribution<float> y(-50.0F, 530.0F);
  std::uniform_real_distribution<float> radius(0.0F, 60.0F);
  std::uniform_int_distribution<int> octave(-1, 8);
  for (const float cell : {5.0F, 16.0F, 100.0F}) {
    const KeypointGrid grid(keypoints, cell);
    ASSERT_EQ(grid.size(), keypoints.size());
    std::vector<int> found;
    for (int q = 0; q < 300; ++q) {
      const float qx = x(rng), qy = y(rng), r = radius(rng);
      int lo = octave(rng), hi = octave(rng);
      if (lo > hi) std::swap(lo, hi);
      grid.Query(qx, qy, r, lo, hi, &found);
      std::vector<int> expected;
      for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
        const float dx = keypoints[i].x - qx, dy = keypoints[i].y - qy;
        if (dx * dx + dy * dy <= r * r && keypoints[i].octave >= lo && keypoints[i].octave <= hi) {
          expected.push_back(i);
        }
      }
      ASSERT_EQ(found, expected) << "cell " << cell << " query " << q;
    }
  }
}

TEST(KeypointGridTest, HandlesEmptyAndNonFiniteAndFarApartKeypoints) {
  std::vector<int> found = {1, 2};
  const KeypointGrid empty({}, 10.0F);
  empty.Query(0, 0, 100, INT_MIN, INT_MAX, &found);
  EXPECT_TRUE(found.empty());

  std::vector<Keypoint> keypoints(3);
  keypoints[0].x = std::nanf("");
  keypoints[1].x = 1e7F;  // far away: the grid must not allocate 1e6 cells a side
  keypoints[2].x = 5.0F;
  const KeypointGrid grid(keypoints, 1.0F);
  grid.Query(5.0F, 0.0F, 1.0F, INT_MIN, INT_MAX, &found);
  EXPECT_EQ(found, std::vector<int>({2}));
  grid.Query(1e7F, 0.0F, 0.5F, INT_MIN, INT_MAX, &found);
  EXPECT_EQ(found, std::vector<int>({1}));
  grid.Query(std::nanf(""), 0.0F, 1e9F, INT_MIN, INT_MAX, &found);
  EXPECT_TRUE(found.empty());
}

}  // namespace
}  // namespace vloc
