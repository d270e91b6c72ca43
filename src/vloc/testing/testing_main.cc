// GoogleTest main for every vloc test binary: removes the temporary folders of this process when
// the tests end.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
  std::error_code error;
  std::filesystem::remove_all(std::filesystem::temp_directory_path() /
                                  ("vloc_test_" + std::to_string(getpid())),
                              error);
  return result;
}
