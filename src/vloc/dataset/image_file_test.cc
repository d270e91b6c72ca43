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
  EXPECT_THAT(image.status().message(),
              HasSubstr("notes.png: cannot decode the image (not a PNG, JPEG, BMP or Netpbm"));
}

// A 30-byte PGM header claiming 30000x30000 16-bit pixels made OpenCV allocate 1.8 GB before it
// found the data missing, beyond the fuzzers' allocation limit (a hand-made input, written while
// writing vloc_image_fuzzer, whose mutations are blind inside OpenCV); a JPEG frame header can
// claim the same. The size is checked before decoding.
TEST(ImageFile, HeaderClaimingAHugeImageIsRejectedBeforeDecoding) {
  auto pgm =
      DecodeImageBytes("P5\n30000 30000\n65535\n0123456789", cv::IMREAD_UNCHANGED, "big.pgm");
  EXPECT_EQ(pgm.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(pgm.status().message(), HasSubstr("big.pgm: image size 30000x30000"));
  std::string jpeg = Encoded(".jpg");
  const size_t sof = jpeg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  jpeg[sof + 5] = jpeg[sof + 7] = static_cast<char>(0x75);  // height and width 0x75xx: ~30000
  auto big = DecodeImageBytes(jpeg, cv::IMREAD_COLOR, "big.jpg");
  EXPECT_EQ(big.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(big.status().message(), HasSubstr("big.jpg: image size 30016x30000"));
  // The size of an intact image is read from each format's header.
  for (const std::string extension : {".png", ".jpg", ".ppm", ".bmp"}) {
    EXPECT_TRUE(DecodeImageBytes(Encoded(extension), cv::IMREAD_COLOR, extension).ok())
        << extension;
  }
}

}  // namespace
}  // namespace vloc
