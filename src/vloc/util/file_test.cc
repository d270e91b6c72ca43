#include "vloc/util/file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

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

// Names of the entries of `dir`, sorted.
std::vector<std::string> ListFolder(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(WriteFileAtomically, WritesAndLeavesNoTemporary) {
  const std::string dir = testing::MakeTempDir("file_atomic");
  const std::string path = dir + "/out.bin";
  ASSERT_TRUE(WriteFileAtomically(path, "hello").ok());
  EXPECT_EQ(*ReadFile(path), "hello");
  ASSERT_TRUE(WriteFileAtomically(path, "replaced").ok());
  EXPECT_EQ(*ReadFile(path), "replaced");
  ASSERT_TRUE(WriteFileAtomically(path, "").ok());
  EXPECT_EQ(*ReadFile(path), "");
  EXPECT_EQ(ListFolder(dir), std::vector<std::string>{"out.bin"});
}

TEST(WriteFileAtomically, NewFileGetsTheUmaskPermissions) {
  const std::string dir = testing::MakeTempDir("file_mode");
  const mode_t previous = umask(022);
  const Status written = WriteFileAtomically(dir + "/out.txt", "x");
  umask(previous);
  ASSERT_TRUE(written.ok()) << written.ToString();
  const auto permissions = std::filesystem::status(dir + "/out.txt").permissions();
  EXPECT_EQ(static_cast<int>(permissions & std::filesystem::perms::all), 0644);
}

TEST(WriteFileAtomically, FailuresNameThePathInOneLineAndRemoveTheTemporary) {
  const std::string dir = testing::MakeTempDir("file_atomic_fail");
  const Status missing = WriteFileAtomically(dir + "/none/out.bin", "x");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find(dir + "/none/out.bin: cannot write"), std::string::npos)
      << missing.ToString();
  // Renaming over a folder that is not empty fails after the temporary was written.
  const std::string folder = dir + "/sub";
  std::filesystem::create_directory(folder);
  testing::WriteTextFile(folder, "keep.txt", "k");
  const Status over_folder = WriteFileAtomically(folder, "x");
  ASSERT_FALSE(over_folder.ok());
  EXPECT_EQ(over_folder.message().rfind(folder + ": ", 0), 0u) << over_folder.ToString();
  EXPECT_EQ(over_folder.message().find('\n'), std::string::npos);
  EXPECT_EQ(ListFolder(dir), std::vector<std::string>{"sub"});
  EXPECT_EQ(ListFolder(folder), std::vector<std::string>{"keep.txt"});
}

TEST(WriteFileAtomically, AStaleTemporaryOfAKilledWriterChangesNothing) {
  const std::string dir = testing::MakeTempDir("file_stale");
  const std::string path = dir + "/out.bin";
  // What a writer killed before its rename leaves: a hidden, partly written temporary.
  const std::string stale = testing::WriteTextFile(dir, ".out.bin.AbC123.tmp", "half");
  ASSERT_TRUE(WriteFileAtomically(path, "complete").ok());
  EXPECT_EQ(*ReadFile(path), "complete");
  EXPECT_EQ(*ReadFile(stale), "half");  // another writer's file: not ours to remove
  EXPECT_EQ(ListFolder(dir), (std::vector<std::string>{".out.bin.AbC123.tmp", "out.bin"}));
}

TEST(StreamedFile, PublishesTheWholeFileAtCommitAndLeavesTheOldOneUntilThen) {
  const std::string dir = testing::MakeTempDir("file_streamed");
  const std::string path = dir + "/traj.txt";
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  Result<StreamedFile> file = StreamedFile::Open(path);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  std::string expected;
  for (int i = 0; i < 20000; ++i) {  // past the buffer, so that some of it is on disk
    const std::string line = "line " + std::to_string(i) + "\n";
    ASSERT_TRUE(file->Append(line).ok());
    expected += line;
  }
  EXPECT_EQ(*ReadFile(path), "old");
  ASSERT_EQ(ListFolder(dir).size(), 2u);  // the file and the hidden temporary
  ASSERT_TRUE(file->Commit().ok());
  EXPECT_EQ(*ReadFile(path), expected);
  EXPECT_EQ(ListFolder(dir), std::vector<std::string>{"traj.txt"});
  EXPECT_FALSE(file->Append("more").ok());
  EXPECT_FALSE(file->Commit().ok());
}

TEST(StreamedFile, NotCommittedLeavesNothingBehind) {
  const std::string dir = testing::MakeTempDir("file_streamed_discard");
  {
    Result<StreamedFile> file = StreamedFile::Open(dir + "/log.csv");
    ASSERT_TRUE(file.ok());
    ASSERT_TRUE(file->Append(std::string(1 << 17, 'x')).ok());
    StreamedFile moved = std::move(file).value();  // the moved-from one owns nothing
  }
  EXPECT_TRUE(ListFolder(dir).empty());
  const Result<StreamedFile> missing = StreamedFile::Open(dir + "/none/log.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find(dir + "/none/log.csv: cannot write"),
            std::string::npos);
}

TEST(WriteFileAtomically, ConcurrentWritersOfOnePathEachLeaveACompleteFile) {
  const std::string dir = testing::MakeTempDir("file_concurrent");
  const std::string path = dir + "/out.bin";
  // Large enough that the writes overlap; each writer's bytes are distinct.
  const std::string contents[2] = {std::string(1 << 20, 'a'), std::string(1 << 19, 'b')};
  constexpr int kWrites = 20;
  std::atomic<int> failures{0};
  std::atomic<bool> done{false};
  std::vector<std::thread> writers;
  for (const std::string& mine : contents) {
    writers.emplace_back([&path, &mine, &failures] {
      for (int i = 0; i < kWrites; ++i) {
        if (!WriteFileAtomically(path, mine).ok()) ++failures;
      }
    });
  }
  int reads = 0;
  int torn_reads = 0;
  std::thread reader([&] {
    while (!done) {
      const auto read = ReadFile(path);
      if (!read.ok()) continue;  // before the first rename
      ++reads;
      if (*read != contents[0] && *read != contents[1]) ++torn_reads;
    }
  });
  for (std::thread& writer : writers) writer.join();
  done = true;
  reader.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(torn_reads, 0) << "of " << reads << " reads";
  const auto last = ReadFile(path);
  ASSERT_TRUE(last.ok());
  EXPECT_TRUE(*last == contents[0] || *last == contents[1]) << last->size() << " bytes";
  EXPECT_EQ(ListFolder(dir), std::vector<std::string>{"out.bin"});
}

}  // namespace
}  // namespace vloc
