// vloc_colmap_fuzz_seed OUT_DIR: writes the seed corpora of vloc_colmap_text_fuzzer and
// vloc_colmap_binary_fuzzer (OUT_DIR/<target>/seed_N): small models with each supported camera
// model, images with and without 2D points and points with tracks, as the three files joined by
// kFuzzFileSeparator. Text seeds come from WriteColmapModelText; binary ones are written here in
// COLMAP's layout (https://colmap.github.io/format.html), little-endian.

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "vloc/dataset/fuzz/fuzz_files.h"
#include "vloc/mapping/colmap_model.h"
#include "vloc/util/file.h"

namespace {

template <typename T>
void Put(std::string* out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

std::string CamerasText(int variant) {
  switch (variant) {
    case 0:
      return "# Camera list\n1 PINHOLE 64 48 50 51 32.5 24.5\n";
    case 1:
      return "1 SIMPLE_RADIAL 64 48 50 32 24 0.01\n2 OPENCV 64 48 50 51 32 24 0.01 0.001 0 0\n";
    default:
      return "1 OPENCV_FISHEYE 64 48 30 30 32 24 0.01 0.001 0 0\n2 SIMPLE_PINHOLE 64 48 50 32 24\n";
  }
}

const char* kImagesText =
    "# Image list\n1 1 0 0 0 0.1 0.2 0.3 1 left/000000.png\n10.5 20.5 1 30 40 -1\n"
    "2 0.99 0.01 0.02 0.03 0.4 0.5 0.6 1 left/000001 name with spaces.png\n\n";
const char* kPointsText = "# 3D points\n1 0.1 0.2 3.0 128 128 128 0.5 1 0 2 1\n";

// cameras.bin, images.bin and points3D.bin of a two-image model.
std::vector<std::string> BinaryModel(int model_id, const std::vector<double>& params) {
  std::string cameras, images, points;
  Put<uint64_t>(&cameras, 1);
  Put<int32_t>(&cameras, 1);
  Put<int32_t>(&cameras, model_id);
  Put<uint64_t>(&cameras, 64);
  Put<uint64_t>(&cameras, 48);
  for (const double p : params) Put<double>(&cameras, p);
  Put<uint64_t>(&images, 2);
  for (int32_t id = 1; id <= 2; ++id) {
    Put<int32_t>(&images, id);
    for (const double v : {1.0, 0.0, 0.0, 0.0, 0.1 * id, 0.2, 0.3}) Put<double>(&images, v);
    Put<int32_t>(&images, 1);
    const std::string name = "left/00000" + std::to_string(id) + ".png";
    images.append(name.c_str(), name.size() + 1);
    Put<uint64_t>(&images, static_cast<uint64_t>(id));
    for (int32_t k = 0; k < id; ++k) {
      Put<double>(&images, 10.5 + k);
      Put<double>(&images, 20.5);
      Put<int64_t>(&images, k == 0 ? 1 : -1);
    }
  }
  Put<uint64_t>(&points, 1);
  Put<uint64_t>(&points, 1);
  for (const double v : {0.1, 0.2, 3.0}) Put<double>(&points, v);
  for (int c = 0; c < 3; ++c) Put<uint8_t>(&points, 128);
  Put<double>(&points, 0.5);
  Put<uint64_t>(&points, 2);
  for (const int32_t v : {1, 0, 2, 0}) Put<int32_t>(&points, v);
  return {cameras, images, points};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  std::vector<std::string> text;
  for (int variant = 0; variant < 3; ++variant) {
    text.push_back(vloc::fuzz::JoinFuzzInput({CamerasText(variant), kImagesText, kPointsText}));
  }
  // A model as vloc writes it for `colmap point_triangulator`.
  const std::string scratch = (std::filesystem::temp_directory_path() /
                               ("vloc_colmap_fuzz_seed_" + std::to_string(getpid())))
                                  .string();
  std::filesystem::create_directories(scratch);
  vloc::ColmapModel model;
  model.cameras.emplace(3, vloc::Camera::Pinhole(64, 48, 50, 50, 31.5, 23.5));
  vloc::ColmapImage image;
  image.image_id = 7;
  image.camera_id = 3;
  image.name = "frame.png";
  image.points2d = {{1.0, 2.0}, {3.0, 4.0}};
  image.point3d_ids = {-1, 5};
  model.images.push_back(image);
  if (vloc::WriteColmapModelText(model, scratch).ok()) {
    std::vector<std::string> files;
    for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
      files.push_back(vloc::ReadFile(scratch + "/" + name).value());
    }
    text.push_back(vloc::fuzz::JoinFuzzInput(files));
  }
  std::filesystem::remove_all(scratch);
  const std::vector<std::string> binary = {
      vloc::fuzz::JoinFuzzInput(BinaryModel(1, {50, 51, 32.5, 24.5})),
      vloc::fuzz::JoinFuzzInput(BinaryModel(4, {50, 51, 32, 24, 0.01, 0.001, 0, 0})),
      vloc::fuzz::JoinFuzzInput(BinaryModel(5, {30, 30, 32, 24, 0.01, 0.001, 0, 0}))};
  if (!vloc::fuzz::WriteSeeds(dir, "vloc_colmap_text_fuzzer", text) ||
      !vloc::fuzz::WriteSeeds(dir, "vloc_colmap_binary_fuzzer", binary)) {
    return 1;
  }
  return 0;
}
