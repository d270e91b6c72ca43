#include "vloc/util/file.h"

#include <gtest/gtest.h>

#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

TEST(ReadTextLines, SkipsBlankAndCommentLinesKeepingNumbers) {
  const std::string dir = testing::MakeTempDir("file_lines");
  const std::string path = testing::WriteTextFile(dir, "a.txt", "# header\n\n1 2 3\r\n  4 5\n");
  const auto lines = ReadTextLines(path);
  ASSERT_TRUE(lines.ok()) << lines.status().ToString();
  ASSERT_EQ(lines->size(), 2u);
  EXPECT_EQ((*lines)[0].number, 3);
  EXPECT_EQ((*lines)[0].text, "1 2 3");
  EXPECT_EQ((*lines)[1].number, 4);
}

TEST(CheckWritable, SaysWhyAPathCannotBeWritten) {
  const std::string dir = testing::MakeTempDir("file_writable");
  EXPECT_TRUE(CheckWritable(dir + "/out.txt").ok());
  const Status folder = CheckWritable(dir);
  EXPECT_NE(folder.message().find("is a folder"), std::string::npos) << folder.ToString();
  const Status missing = CheckWritable(dir + "/none/out.txt");
  EXPECT_NE(missing.message().find("/none: the folder does not exist"), std::string::npos)
      << missing.ToString();
  testing::WriteTextFile(dir, "plain", "x");
  const Status under_file = CheckWritable(dir + "/plain/out.txt");
  EXPECT_EQ(under_file.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(under_file.message().find("/plain is a file, not a folder"), std::string::npos)
      << under_file.ToString();
}

TEST(ReadTextLines, MissingFileNamesThePath) {
  const auto lines = ReadTextLines("/nonexistent/vloc/file.txt");
  ASSERT_FALSE(lines.ok());
  EXPECT_EQ(lines.status().code(), StatusCode::kNotFound);
  EXPECT_NE(lines.status().message().find("/nonexistent/vloc/file.txt"), std::string::npos);
}

TEST(ReadTextLines, BinaryContentIsAParseError) {
  const std::string dir = testing::MakeTempDir("file_binary");
  const std::string path = testing::WriteTextFile(dir, "b.txt", std::string("1 2\0\x01", 5));
  EXPECT_EQ(ReadTextLines(path).status().code(), StatusCode::kParseError);
}

TEST(ParseNumbers, StrictWholeField) {
  double d = 0;
  EXPECT_TRUE(ParseDouble("1.5e3", &d));
  EXPECT_DOUBLE_EQ(d, 1500.0);
  EXPECT_FALSE(ParseDouble("1.5x", &d));
  EXPECT_FALSE(ParseDouble("", &d));
  long long i = 0;
  EXPECT_TRUE(ParseInt64("1403715273262142976", &i));
  EXPECT_EQ(i, 1403715273262142976LL);
  EXPECT_FALSE(ParseInt64("12.5", &i));
}

TEST(SplitFields, DropsEmptyFields) {
  const auto fields = SplitFields("a, b,,c  d", " ,");
  ASSERT_EQ(fields.size(), 4u);
  EXPECT_EQ(fields[3], "d");
}

TEST(WriteFileAtomically, WritesAndLeavesNoTemporary) {
  const std::string dir = testing::MakeTempDir("file_atomic");
  const std::string path = dir + "/out.bin";
  ASSERT_TRUE(WriteFileAtomically(path, "hello").ok());
  EXPECT_EQ(*ReadFile(path), "hello");
  EXPECT_FALSE(FileExists(path + ".tmp"));
  EXPECT_FALSE(WriteFileAtomically("/nonexistent/dir/out.bin", "x").ok());
}

}  // namespace
}  // namespace vloc
