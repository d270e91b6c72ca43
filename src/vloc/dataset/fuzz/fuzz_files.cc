#include "vloc/dataset/fuzz/fuzz_files.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace vloc::fuzz {
namespace {

void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Removes the scratch folder when the fuzzer exits normally (a crash leaves it for inspection).
struct ScratchDir {
  std::string path;
  ~ScratchDir() {
    std::error_code error;
    std::filesystem::remove_all(path, error);
  }
};

}  // namespace

std::vector<std::string> SplitFuzzInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::string separator = kFuzzFileSeparator;
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const size_t end = bytes.find(separator, start);
    if (end == std::string::npos) {
      parts.push_back(bytes.substr(start));
      return parts;
    }
    parts.push_back(bytes.substr(start, end - start));
    start = end + separator.size();
  }
}

std::string JoinFuzzInput(const std::vector<std::string>& parts) {
  std::string joined;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) joined += kFuzzFileSeparator;
    joined += parts[i];
  }
  return joined;
}

const std::string& FuzzScratchDir(const std::string& name) {
  static const std::unique_ptr<ScratchDir> dir = [&name] {
    auto scratch = std::make_unique<ScratchDir>();
    scratch->path = (std::filesystem::temp_directory_path() /
                     ("vloc_fuzz_" + name + "_" + std::to_string(getpid())))
                        .string();
    std::filesystem::remove_all(scratch->path);
    std::filesystem::create_directories(scratch->path);
    return scratch;
  }();
  return dir->path;
}

std::string WriteFuzzFiles(const std::string& name, const std::string& subfolder,
                           const std::vector<std::string>& names, const uint8_t* data,
                           size_t size) {
  const std::filesystem::path dir = std::filesystem::path(FuzzScratchDir(name)) / subfolder;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::vector<std::string> parts = SplitFuzzInput(data, size);
  for (size_t i = 0; i < names.size() && i < parts.size(); ++i) {
    if (parts[i].empty()) continue;
    const std::string& file = names[i];
    if (!file.empty() && file.back() == '/') {
      std::filesystem::create_directories(dir / file);
    } else {
      WriteBytes(dir / file, parts[i]);
    }
  }
  return dir.string();
}

bool WriteSeedFile(const std::string& dir, const std::string& file, const std::string& bytes) {
  const std::filesystem::path path = std::filesystem::path(dir) / file;
  std::error_code error;
  std::filesystem::create_directories(path.parent_path(), error);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

bool WriteSeeds(const std::string& dir, const std::string& target,
                const std::vector<std::string>& inputs) {
  for (size_t i = 0; i < inputs.size(); ++i) {
    const std::string file = target + "/seed_" + std::to_string(i);
    if (!WriteSeedFile(dir, file, inputs[i])) {
      std::fprintf(stderr, "cannot write %s/%s\n", dir.c_str(), file.c_str());
      return false;
    }
  }
  std::printf("wrote %zu seeds to %s/%s\n", inputs.size(), dir.c_str(), target.c_str());
  return true;
}

}  // namespace vloc::fuzz
