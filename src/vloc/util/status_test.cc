#include "vloc/util/status.h"

#include <gtest/gtest.h>

namespace vloc {
namespace {

Result<int> ParsePositive(int value) {
  if (value <= 0) return InvalidArgument("value must be positive, got " + std::to_string(value));
  return value;
}

Status UsesAssignOrReturn(int value, int* out) {
  VLOC_ASSIGN_OR_RETURN(*out, ParsePositive(value));
  return Status::Ok();
}

TEST(Status, OkAndError) {
  EXPECT_TRUE(Status::Ok().ok());
  const Status error = NotFound("a.txt: cannot open");
  EXPECT_FALSE(error.ok());
  EXPECT_EQ(error.code(), StatusCode::kNotFound);
  EXPECT_EQ(error.WithContext("map").ToString(), "map: a.txt: cannot open");
  EXPECT_EQ(ExitCodeFor(StatusCode::kParseError), 3);
  EXPECT_EQ(ExitCodeFor(StatusCode::kInvalidArgument), 2);
}

TEST(Result, ValueAndPropagation) {
  int out = 0;
  EXPECT_TRUE(UsesAssignOrReturn(4, &out).ok());
  EXPECT_EQ(out, 4);
  const Status failed = UsesAssignOrReturn(-1, &out);
  EXPECT_EQ(failed.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(out, 4);
}

TEST(ResultDeathTest, ValueOfFailedResultAborts) {
  const Result<int> failed = InvalidArgument("nope");
  EXPECT_DEATH((void)failed.value(), "value\\(\\) of a failed Result: nope");
}

}  // namespace
}  // namespace vloc
