#include "vloc/dataset/image_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

using ::testing::HasSubstr;
using testing::MakeTempDir;
using testing::WriteTextFile;

// A textured 64x48 colour image, encoded in `extension`'s format.
std::string Encoded(const std::string& extension) {
  cv::Mat image(48, 64, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  std::vector<unsigned char> bytes;
  EXPECT_TRUE(cv::imencode(extension, image, bytes));
  return std::string(bytes.begin(), bytes.end());
}

std::string Write(const std::string& name, const std::string& bytes) {
  return WriteTextFile(MakeTempDir("image_file_test"), name, bytes);
}

TEST(ImageFile, ReadsIntactPngJpegAndPpm) {
  for (const std::string extension : {".png", ".jpg", ".ppm"}) {
    auto image = ReadImageFile(Write("ok" + extension, Encoded(extension)), cv::IMREAD_COLOR);
    ASSERT_TRUE(image.ok()) << extension << ": " << image.status().ToString();
    EXPECT_EQ(image->cols, 64);
    EXPECT_EQ(image->rows, 48);
  }
}

TEST(ImageFile, MissingAndEmptyFiles) {
  auto missing = ReadImageFile(MakeTempDir("image_file_test") + "/none.png", cv::IMREAD_COLOR);
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("none.png: image not found"));
  auto empty = ReadImageFile(Write("empty.png", ""), cv::IMREAD_COLOR);
  EXPECT_EQ(empty.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(empty.status().message(), HasSubstr("empty.png: empty file"));
}

TEST(ImageFile, TruncatedPngAndJpegAreRejected) {
  const std::string png = Encoded(".png");
  for (const size_t size : {size_t{10}, size_t{40}, png.size() / 2, png.size() - 1}) {
    auto image = ReadImageFile(Write("cut.png", png.substr(0, size)), cv::IMREAD_COLOR);
    EXPECT_EQ(image.status().code(), StatusCode::kDataLoss) << size;
    EXPECT_THAT(image.status().message(), HasSubstr("cut.png: truncated PNG")) << size;
  }
  const std::string jpeg = Encoded(".jpg");
  // OpenCV alone decodes this half file into a partly grey image.
  auto image = ReadImageFile(Write("cut.jpg", jpeg.substr(0, jpeg.size() / 2)), cv::IMREAD_COLOR);
  EXPECT_EQ(image.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(image.status().message(), HasSubstr("cut.jpg: truncated JPEG"));
}

TEST(ImageFile, BitFlipInPngDataFailsItsCrc) {
  std::string png = Encoded(".png");
  png[png.size() / 2] = static_cast<char>(png[png.size() / 2] ^ 0x10);
  auto image = ReadImageFile(Write("flip.png", png), cv::IMREAD_COLOR);
  EXPECT_EQ(image.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(image.status().message(), HasSubstr("flip.png: corrupt PNG (chunk IDAT"));
}

TEST(ImageFile, TextFileIsNotAnImage) {
  auto image = ReadImageFile(Write("notes.png", "just some text\n"), cv::IMREAD_COLOR);
  EXPECT_EQ(image.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(image.status().message(), HasSubstr("notes.png: cannot decode the image"));
}

}  // namespace
}  // namespace vloc
