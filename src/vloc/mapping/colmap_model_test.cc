// Reading COLMAP models with bad poses (the round trip of a good model is in
// colmap_triangulator_test.cc).

#include "vloc/mapping/colmap_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

using ::testing::HasSubstr;
using testing::MakeTempDir;
using testing::WriteTextFile;

constexpr const char* kCameras = "1 PINHOLE 64 48 50 50 32 24\n";

template <typename T>
void Put(std::string* out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

// A zero quaternion was kept as a "rotation" of all zeros and a NaN pose was kept too, so an import
// went on with poses that are no poses (found while writing vloc_colmap_text_fuzzer).
TEST(ColmapModelTest, TextImageWithAZeroQuaternionOrANanPoseIsAnError) {
  for (const std::string pose : {"0 0 0 0 0.1 0.2 0.3", "1 0 0 0 nan 0.2 0.3", "1 0 inf 0 0 0 0"}) {
    const std::string dir = MakeTempDir("colmap_bad_pose");
    WriteTextFile(dir, "cameras.txt", kCameras);
    WriteTextFile(dir, "images.txt", "# images\n1 " + pose + " 1 a.png\n\n");
    const Result<ColmapModel> model = ReadColmapModelText(dir);
    EXPECT_EQ(model.status().code(), StatusCode::kParseError) << pose;
    EXPECT_THAT(model.status().message(),
                HasSubstr("images.txt:2: pose is not finite or its quaternion is zero"))
        << pose;
  }
}

TEST(ColmapModelTest, BinaryImageWithAZeroQuaternionIsAnError) {
  const std::string dir = MakeTempDir("colmap_bad_pose_bin");
  std::string cameras, images;
  Put<uint64_t>(&cameras, 1);
  Put<int32_t>(&cameras, 1);
  Put<int32_t>(&cameras, 1);  // PINHOLE
  Put<uint64_t>(&cameras, 64);
  Put<uint64_t>(&cameras, 48);
  for (const double p : {50.0, 50.0, 32.0, 24.0}) Put<double>(&cameras, p);
  Put<uint64_t>(&images, 1);
  Put<int32_t>(&images, 1);
  for (int i = 0; i < 7; ++i) Put<double>(&images, 0.0);
  Put<int32_t>(&images, 1);
  images.append("a.png", 6);
  Put<uint64_t>(&images, 0);
  WriteTextFile(dir, "cameras.bin", cameras);
  WriteTextFile(dir, "images.bin", images);
  const Result<ColmapModel> model = ReadColmapModelBinary(dir);
  EXPECT_EQ(model.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(model.status().message(),
              HasSubstr("images.bin: image 0: pose is not finite or its quaternion is zero"));
}

}  // namespace
}  // namespace vloc
