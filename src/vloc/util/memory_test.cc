#include "vloc/util/memory.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>

namespace vloc {
namespace {

TEST(ResidentMemoryMb, GrowsByWhatIsTouched) {
  const double before = ResidentMemoryMb();
  ASSERT_GT(before, 0.0);
  constexpr size_t kBytes = 64u << 20;
  std::unique_ptr<char[]> block(new char[kBytes]);
  std::memset(block.get(), 1, kBytes);  // touched: resident
  const double after = ResidentMemoryMb();
  EXPECT_GE(after - before, 60.0) << before << " MiB -> " << after << " MiB";
  EXPECT_EQ(block[kBytes - 1], 1);
}

}  // namespace
}  // namespace vloc
