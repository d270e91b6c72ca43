#include "vloc/eval/association.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>

namespace vloc {
namespace {

Trajectory FromStamps(const std::vector<double>& stamps) {
  Trajectory trajectory;
  for (size_t i = 0; i < stamps.size(); ++i) {
    StampedPose pose;
    pose.timestamp_s = stamps[i];
    pose.world_from_cam.translation = Eigen::Vector3d(static_cast<double>(i), 0.0, 0.0);
    trajectory.push_back(pose);
  }
  return trajectory;
}

std::vector<std::pair<size_t, size_t>> Pairs(const MatchedIndices& m) {
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t k = 0; k < m.first.size(); ++k) pairs.emplace_back(m.first[k], m.second[k]);
  return pairs;
}

using PairList = std::vector<std::pair<size_t, size_t>>;

// Binary fractions keep the differences exact, so the boundary cases are well defined.
TEST(MatchTimeIndices, KeepsDifferenceEqualToMaxAndDropsLarger) {
  const MatchedIndices m = MatchTimeIndices({1.0, 2.0, 3.0}, {1.0078125, 2.015625, 3.0}, 0.0078125);
  EXPECT_EQ(Pairs(m), (PairList{{0, 0}, {2, 2}}));
}

TEST(MatchTimeIndices, TieTakesTheFirstIndexLikeArgmin) {
  // 1.5 is 0.25 from both 1.25 and 1.75.
  const MatchedIndices m = MatchTimeIndices({1.5}, {1.0, 1.25, 1.75, 2.0}, 0.5);
  EXPECT_EQ(Pairs(m), (PairList{{0, 1}}));
}

TEST(MatchTimeIndices, DuplicateStampsTakeTheFirst) {
  const MatchedIndices m = MatchTimeIndices({2.0, 2.5}, {1.0, 2.0, 2.0, 2.0, 3.0}, 0.5);
  EXPECT_EQ(Pairs(m), (PairList{{0, 1}, {1, 1}}));
}

TEST(MatchTimeIndices, SeveralStampsMayMatchTheSameIndex) {
  const MatchedIndices m = MatchTimeIndices({0.96875, 1.0, 1.03125}, {0.0, 1.0, 2.0}, 0.0625);
  EXPECT_EQ(Pairs(m), (PairList{{0, 1}, {1, 1}, {2, 1}}));
}

TEST(MatchTimeIndices, OffsetIsAddedToTheSecondStamps) {
  const MatchedIndices m = MatchTimeIndices({10.0, 11.0}, {0.0, 1.0}, 0.001, 10.0);
  EXPECT_EQ(Pairs(m), (PairList{{0, 0}, {1, 1}}));
  EXPECT_TRUE(MatchTimeIndices({10.0, 11.0}, {0.0, 1.0}, 0.001, 0.0).first.empty());
}

// The binary search on sorted stamps must choose exactly what the exhaustive argmin chooses,
// including duplicates, ties and unsorted input.
TEST(MatchTimeIndices, SortedSearchEqualsExhaustiveArgmin) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> tick(0, 40);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<double> stamps_1(1 + trial % 17);
    std::vector<double> stamps_2(1 + trial % 23);
    for (double& s : stamps_1) s = 0.125 * tick(rng);
    for (double& s : stamps_2) s = 0.125 * tick(rng);
    if (trial % 3 != 0) std::sort(stamps_2.begin(), stamps_2.end());
    const double max_diff = 0.125 * (trial % 4);
    MatchedIndices expected;
    for (size_t i = 0; i < stamps_1.size(); ++i) {
      size_t best = 0;
      for (size_t j = 1; j < stamps_2.size(); ++j) {
        if (std::abs(stamps_2[j] - stamps_1[i]) < std::abs(stamps_2[best] - stamps_1[i])) best = j;
      }
      if (std::abs(stamps_2[best] - stamps_1[i]) <= max_diff) {
        expected.first.push_back(i);
        expected.second.push_back(best);
      }
    }
    const MatchedIndices actual = MatchTimeIndices(stamps_1, stamps_2, max_diff);
    EXPECT_EQ(actual.first, expected.first) << "trial " << trial;
    EXPECT_EQ(actual.second, expected.second) << "trial " << trial;
  }
}

TEST(AssociateTrajectories, SearchesTheShorterTrajectory) {
  // Searching the 5-pose side would pair all of 0.9375, 1.0, 1.0625 with the stamp 1.0 of the
  // 2-pose side; evo searches the shorter side, which gives one pair.
  const Trajectory dense = FromStamps({0.9375, 1.0, 1.0625, 3.0, 4.0});
  const Trajectory sparse = FromStamps({1.0, 9.0});
  const AssociationOptions options{/*max_diff_s=*/0.125, /*offset_s=*/0.0};
  const Result<AssociatedTrajectories> est_sparse = AssociateTrajectories(dense, sparse, options);
  ASSERT_TRUE(est_sparse.ok()) << est_sparse.status().ToString();
  EXPECT_EQ(est_sparse->gt_indices, (std::vector<size_t>{1}));
  EXPECT_EQ(est_sparse->est_indices, (std::vector<size_t>{0}));
  const Result<AssociatedTrajectories> gt_sparse = AssociateTrajectories(sparse, dense, options);
  ASSERT_TRUE(gt_sparse.ok());
  EXPECT_EQ(gt_sparse->gt_indices, (std::vector<size_t>{0}));
  EXPECT_EQ(gt_sparse->est_indices, (std::vector<size_t>{1}));
  EXPECT_EQ(gt_sparse->gt[0].timestamp_s, 1.0);
  EXPECT_EQ(gt_sparse->est[0].timestamp_s, 1.0);
}

TEST(AssociateTrajectories, ALongSidePoseMayBeUsedTwice) {
  const Trajectory gt = FromStamps({0.0, 0.5, 1.0, 1.5, 2.0});
  const Trajectory est = FromStamps({0.9375, 1.0625, 2.0});
  const Result<AssociatedTrajectories> pairs =
      AssociateTrajectories(gt, est, {/*max_diff_s=*/0.125, /*offset_s=*/0.0});
  ASSERT_TRUE(pairs.ok());
  EXPECT_EQ(pairs->gt_indices, (std::vector<size_t>{2, 2, 4}));
  EXPECT_EQ(pairs->est_indices, (std::vector<size_t>{0, 1, 2}));
  EXPECT_EQ(pairs->est[1].timestamp_s, 1.0625);
  EXPECT_EQ(pairs->gt[1].timestamp_s, 1.0);
}

TEST(AssociateTrajectories, EqualLengthsSearchTheEstimate) {
  // est 1.0 is as close to gt 0.75 as to gt 1.25, so the first is taken: one pair. Searching the
  // ground truth instead would pair both gt stamps with est 1.0.
  const Trajectory gt = FromStamps({0.75, 1.25});
  const Trajectory est = FromStamps({1.0, 5.0});
  const Result<AssociatedTrajectories> pairs =
      AssociateTrajectories(gt, est, {/*max_diff_s=*/0.25, /*offset_s=*/0.0});
  ASSERT_TRUE(pairs.ok());
  EXPECT_EQ(pairs->gt_indices, (std::vector<size_t>{0}));
  EXPECT_EQ(pairs->est_indices, (std::vector<size_t>{0}));
}

TEST(AssociateTrajectories, OffsetShiftsTheEstimateInBothCases) {
  const Trajectory gt = FromStamps({100.0, 101.0, 102.0});
  const Trajectory est_short = FromStamps({0.0, 1.0});
  const Trajectory est_long = FromStamps({0.0, 1.0, 2.0, 3.0});
  for (const Trajectory* est : {&est_short, &est_long}) {
    const Result<AssociatedTrajectories> pairs =
        AssociateTrajectories(gt, *est, {/*max_diff_s=*/0.01, /*offset_s=*/100.0});
    ASSERT_TRUE(pairs.ok()) << pairs.status().ToString();
    ASSERT_GE(pairs->size(), 2u);
    for (size_t k = 0; k < pairs->size(); ++k) {
      EXPECT_EQ(pairs->gt[k].timestamp_s, pairs->est[k].timestamp_s + 100.0);
    }
  }
}

TEST(AssociateTrajectories, NoMatchIsNotFound) {
  const Result<AssociatedTrajectories> pairs =
      AssociateTrajectories(FromStamps({0.0, 1.0}), FromStamps({5.0, 6.0}));
  ASSERT_FALSE(pairs.ok());
  EXPECT_EQ(pairs.status().code(), StatusCode::kNotFound);
  EXPECT_NE(pairs.status().message().find("no associated pairs"), std::string::npos);
}

TEST(AssociateTrajectories, RejectsEmptyInputAndBadOptions) {
  EXPECT_EQ(AssociateTrajectories({}, FromStamps({1.0})).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(AssociateTrajectories(FromStamps({1.0}), {}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(AssociateTrajectories(FromStamps({1.0}), FromStamps({1.0}), {-1.0, 0.0})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(AssociateTrajectories(FromStamps({1.0}), FromStamps({1.0}), {0.01, NAN})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace vloc
