#include "vloc/eval/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vloc {
namespace {

TEST(ErrorStatistics, EvenCountByHand) {
  const ErrorStatistics s = ComputeErrorStatistics({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.sse, 30.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);  // mean of the two middle values
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population std (numpy ddof = 0), not sqrt(5/3)
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
}

TEST(ErrorStatistics, OddCountMedianIsTheMiddleValue) {
  const ErrorStatistics s = ComputeErrorStatistics({10.0, 0.5, 3.0, 7.0, 1.0});
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.mean, 4.3);
  EXPECT_DOUBLE_EQ(s.min, 0.5);
  EXPECT_DOUBLE_EQ(s.max, 10.0);
}

TEST(ErrorStatistics, SingleValue) {
  const ErrorStatistics s = ComputeErrorStatistics({0.25});
  EXPECT_EQ(s.count, 1u);
  EXPECT_DOUBLE_EQ(s.rmse, 0.25);
  EXPECT_DOUBLE_EQ(s.median, 0.25);
  EXPECT_DOUBLE_EQ(s.std, 0.0);
  EXPECT_DOUBLE_EQ(s.sse, 0.0625);
}

TEST(ErrorStatistics, LongListMatchesClosedForm) {
  // e_i = i for i = 1..n: mean (n+1)/2, sse n(n+1)(2n+1)/6, std sqrt((n^2-1)/12).
  const int n = 1001;
  std::vector<double> errors;
  for (int i = n; i >= 1; --i) errors.push_back(i);
  const ErrorStatistics s = ComputeErrorStatistics(errors);
  EXPECT_DOUBLE_EQ(s.mean, (n + 1) / 2.0);
  EXPECT_DOUBLE_EQ(s.median, (n + 1) / 2.0);
  EXPECT_DOUBLE_EQ(s.sse, n * (n + 1.0) * (2.0 * n + 1.0) / 6.0);
  EXPECT_NEAR(s.std, std::sqrt((n * 1.0 * n - 1.0) / 12.0), 1e-9);
}

TEST(ErrorStatisticsDeathTest, EmptyListIsABrokenPrecondition) {
  EXPECT_DEATH(ComputeErrorStatistics({}), "empty");
}

}  // namespace
}  // namespace vloc
