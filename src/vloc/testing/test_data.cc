#include "vloc/testing/test_data.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "vloc/util/resources.h"

namespace vloc::testing {
namespace {

std::string Existing(const std::string& dir, const std::string& relative) {
  if (dir.empty()) return {};
  std::error_code error;
  const std::filesystem::path path = std::filesystem::path(dir) / relative;
  if (!std::filesystem::exists(path, error)) return {};
  return std::filesystem::absolute(path, error).lexically_normal().string();
}

}  // namespace

std::string DataPath(const std::string& relative) {
  return Existing(ResolveDataDir(), relative);
}

std::string ModelPath(const std::string& relative) {
  return Existing(ResolveModelDir(), relative);
}

std::string MakeTempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("vloc_test_" + std::to_string(getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string WriteTextFile(const std::string& dir, const std::string& name,
                          const std::string& contents) {
  const std::filesystem::path path = std::filesystem::path(dir) / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << contents;
  return path.string();
}

}  // namespace vloc::testing
