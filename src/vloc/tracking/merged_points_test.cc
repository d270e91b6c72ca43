#include <gtest/gtest.h>

#include "vloc/tracking/local_mapper.h"

namespace vloc::tracking {
namespace {

TEST(MergedPointsTest, ResolvesChainsAndForgetsOldMerges) {
  MergedPoints merged;
  const PointId a(1), b(2), c(3), d(4);
  merged.Add(a, b, /*keyframe=*/10);
  merged.Add(b, c, /*keyframe=*/20);  // b, a's point, went into c later
  EXPECT_EQ(merged.Resolve(a), c);
  EXPECT_EQ(merged.Resolve(b), c);
  EXPECT_EQ(merged.Resolve(d), d);  // never merged
  merged.ForgetBefore(15);          // the first merge is forgotten, the second kept
  EXPECT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged.Resolve(a), a);
  EXPECT_EQ(merged.Resolve(b), c);
  merged.ForgetBefore(21);
  EXPECT_EQ(merged.size(), 0u);
  EXPECT_EQ(merged.Resolve(b), b);
}

}  // namespace
}  // namespace vloc::tracking
