#include "vloc/dataset/vloc_format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "vloc/dataset/open_sequence.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

using ::testing::HasSubstr;

constexpr int kWidth = 64;
constexpr int kHeight = 48;

cv::Mat RandomGray(unsigned seed) {
  cv::Mat image(kHeight, kWidth, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 255);
  return image;
}

VlocSequenceHeader Header(SensorType sensor) {
  VlocSequenceHeader header;
  header.name = "synthetic";
  header.sensor = sensor;
  header.camera = Camera::Pinhole(kWidth, kHeight, 50.0, 50.0, 31.5, 23.5);
  header.baseline_m = 0.12;
  header.depth_scale = 1000.0;
  return header;
}

// Writes a `count`-frame sequence with ground truth and returns its folder.
std::string WriteSequence(const std::string& name, SensorType sensor, int count) {
  const std::string dir = testing::MakeTempDir(name);
  auto writer = VlocSequenceWriter::Create(dir, Header(sensor));
  VLOC_CHECK(writer.ok()) << writer.status().ToString();
  for (int i = 0; i < count; ++i) {
    Frame frame;
    frame.timestamp_s = 100.0 + 0.1 * i;
    frame.left = RandomGray(static_cast<unsigned>(i));
    if (sensor == SensorType::kStereo) frame.right = RandomGray(static_cast<unsigned>(100 + i));
    if (sensor == SensorType::kRgbd)
      frame.depth = cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(1.5f + i));
    VLOC_CHECK(writer->AddFrame(frame).ok());
    VLOC_CHECK(
        writer
            ->AddReferencePose({frame.timestamp_s, Rigid3d(Eigen::Quaterniond::Identity(),
                                                           Eigen::Vector3d(0.0, 0.0, 0.5 * i))})
            .ok());
  }
  VLOC_CHECK(writer->Finish().ok());
  return dir;
}

TEST(VlocFormat, StereoRoundTrip) {
  const std::string dir = WriteSequence("vloc_stereo", SensorType::kStereo, 5);
  EXPECT_EQ(DetectSequenceFormat(dir).value(), SequenceFormat::kVloc);
  const auto sequence = OpenSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->info().name, "synthetic");
  EXPECT_EQ(sequence->sensor(), SensorType::kStereo);
  EXPECT_EQ(sequence->size(), 5u);
  EXPECT_DOUBLE_EQ(sequence->calibration().baseline_m, 0.12);
  EXPECT_DOUBLE_EQ(sequence->calibration().camera.fx(), 50.0);
  EXPECT_NEAR(sequence->duration_s(), 0.4, 1e-9);
  EXPECT_NEAR(sequence->median_fps(), 10.0, 1e-6);
  EXPECT_EQ(sequence->reference_poses().size(), 5u);
  EXPECT_EQ(sequence->NumFramesWithReferencePose(), 5u);
  const auto frame = sequence->LoadFrame(3);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_NEAR(frame->timestamp_s, 100.3, 1e-9);
  EXPECT_EQ(cv::norm(frame->left, RandomGray(3), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(frame->right, RandomGray(103), cv::NORM_INF), 0.0);
  EXPECT_NEAR(sequence->ReferencePoseAt(3)->translation.z(), 1.5, 1e-12);
}

TEST(VlocFormat, RgbdDepthRoundTripInMetres) {
  const std::string dir = WriteSequence("vloc_rgbd", SensorType::kRgbd, 3);
  const auto sequence = OpenSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_EQ(sequence->sensor(), SensorType::kRgbd);
  EXPECT_DOUBLE_EQ(sequence->calibration().depth_scale, 1000.0);
  const auto frame = sequence->LoadFrame(2);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  ASSERT_EQ(frame->depth.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(frame->depth.at<float>(10, 10), 3.5f);
}

TEST(VlocFormat, RollingShutterReadoutRoundTrip) {
  const std::string dir = testing::MakeTempDir("vloc_rolling");
  VlocSequenceHeader header = Header(SensorType::kMono);
  header.rolling_shutter_readout_s = 0.02;
  auto writer = VlocSequenceWriter::Create(dir, header);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  Frame frame;
  frame.timestamp_s = 1.0;
  frame.left = RandomGray(1);
  ASSERT_TRUE(writer->AddFrame(frame).ok());
  ASSERT_TRUE(writer->Finish().ok());
  const Sequence sequence = OpenSequence(dir).value();
  EXPECT_DOUBLE_EQ(sequence.calibration().rolling_shutter_readout_s, 0.02);
  // Conversion keeps it; a global-shutter sequence has none.
  const std::string copy = testing::MakeTempDir("vloc_rolling_copy");
  ASSERT_TRUE(ConvertToVlocSequence(sequence, copy).ok());
  EXPECT_DOUBLE_EQ(OpenSequence(copy).value().calibration().rolling_shutter_readout_s, 0.02);
  const std::string global = WriteSequence("vloc_global", SensorType::kMono, 1);
  EXPECT_EQ(OpenSequence(global).value().calibration().rolling_shutter_readout_s, 0.0);
}

TEST(VlocFormat, MonoAndConvertRoundTrip) {
  const std::string dir = WriteSequence("vloc_mono", SensorType::kMono, 4);
  const Sequence sequence = OpenSequence(dir).value();
  const std::string copy = testing::MakeTempDir("vloc_mono_copy");
  ASSERT_TRUE(ConvertToVlocSequence(sequence, copy).ok());
  const auto converted = OpenSequence(copy, SequenceFormat::kVloc);
  ASSERT_TRUE(converted.ok()) << converted.status().ToString();
  EXPECT_EQ(converted->size(), 4u);
  EXPECT_EQ(converted->sensor(), SensorType::kMono);
  EXPECT_EQ(cv::norm(converted->LoadFrame(1)->left, RandomGray(1), cv::NORM_INF), 0.0);
}

TEST(VlocFormat, ConvertAFrameRangeDegraded) {
  const std::string dir = WriteSequence("vloc_stereo_range", SensorType::kStereo, 6);
  const Sequence sequence = OpenSequence(dir).value();
  const std::string copy = testing::MakeTempDir("vloc_stereo_range_copy");
  ConvertOptions options;
  options.first_frame = 2;
  options.end_frame = 5;
  options.degradation = NightDegradation();
  ASSERT_TRUE(ConvertToVlocSequence(sequence, copy, options).ok());
  const Sequence converted = OpenSequence(copy).value();
  ASSERT_EQ(converted.size(), 3u);
  EXPECT_DOUBLE_EQ(converted.timestamp_s(0), sequence.timestamp_s(2));
  const Frame frame = converted.LoadFrame(0).value();
  EXPECT_EQ(cv::norm(frame.left, DegradeImage(RandomGray(2), NightDegradation(), 4), cv::NORM_INF), 0.0);
  EXPECT_LT(cv::mean(frame.right)[0], 0.6 * cv::mean(RandomGray(102))[0]);
  EXPECT_TRUE(converted.ReferencePoseAt(0).has_value());
  options.first_frame = 6;
  EXPECT_EQ(ConvertToVlocSequence(sequence, copy, options).code(), StatusCode::kInvalidArgument);
}

TEST(VlocFormat, WriterRejectsWrongImagesAndDecreasingTimes) {
  const std::string dir = testing::MakeTempDir("vloc_writer_bad");
  auto writer = VlocSequenceWriter::Create(dir, Header(SensorType::kMono));
  ASSERT_TRUE(writer.ok());
  Frame frame;
  frame.timestamp_s = 1.0;
  frame.left = cv::Mat(10, 10, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(writer->AddFrame(frame).code(), StatusCode::kInvalidArgument);
  frame.left = RandomGray(0);
  EXPECT_TRUE(writer->AddFrame(frame).ok());
  frame.timestamp_s = 0.5;
  EXPECT_EQ(writer->AddFrame(frame).code(), StatusCode::kInvalidArgument);
  VlocSequenceHeader bad = Header(SensorType::kStereo);
  bad.baseline_m = 0.0;
  EXPECT_EQ(VlocSequenceWriter::Create(dir, bad).status().code(), StatusCode::kInvalidArgument);
}

// ---- Bad input, one test each; every message is one line naming the file.

void ExpectOneLineNaming(const Status& status, const std::string& file, const std::string& what) {
  EXPECT_FALSE(status.ok());
  EXPECT_THAT(status.message(), HasSubstr(file));
  EXPECT_THAT(status.message(), HasSubstr(what));
  EXPECT_EQ(status.message().find('\n'), std::string::npos) << status.message();
}

TEST(VlocFormatBadInput, MissingFramesFile) {
  const std::string dir = WriteSequence("vloc_missing_frames", SensorType::kMono, 2);
  std::remove((dir + "/frames.txt").c_str());
  const auto sequence = ReadVlocSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kNotFound);
  ExpectOneLineNaming(sequence.status(), dir + "/frames.txt", "cannot open");
}

TEST(VlocFormatBadInput, MalformedFrameLine) {
  const std::string dir = WriteSequence("vloc_bad_line", SensorType::kStereo, 2);
  testing::WriteTextFile(dir, "frames.txt",
                         "100.0 left/000000.png right/000000.png\n100.1 left/000001.png\n");
  const auto sequence = ReadVlocSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kParseError);
  ExpectOneLineNaming(sequence.status(), dir + "/frames.txt:2:", "expected 3 fields");
}

TEST(VlocFormatBadInput, NonMonotonicTimestamps) {
  const std::string dir = WriteSequence("vloc_order", SensorType::kMono, 2);
  testing::WriteTextFile(dir, "frames.txt", "100.1 left/000000.png\n100.0 left/000001.png\n");
  const auto sequence = ReadVlocSequence(dir);
  ExpectOneLineNaming(sequence.status(), dir + "/frames.txt:2:", "before the previous");
}

TEST(VlocFormatBadInput, ImageThatDoesNotDecode) {
  const std::string dir = WriteSequence("vloc_corrupt", SensorType::kMono, 2);
  testing::WriteTextFile(dir, "left/000001.png", "this is not a png");
  const Sequence sequence = ReadVlocSequence(dir).value();
  EXPECT_TRUE(sequence.LoadFrame(0).ok());
  const auto frame = sequence.LoadFrame(1);
  EXPECT_EQ(frame.status().code(), StatusCode::kDataLoss);
  ExpectOneLineNaming(frame.status(), dir + "/left/000001.png", "cannot decode");
}

TEST(VlocFormatBadInput, ImageOfTheWrongSize) {
  const std::string dir = WriteSequence("vloc_size", SensorType::kMono, 2);
  cv::imwrite(dir + "/left/000001.png", cv::Mat(20, 30, CV_8UC1, cv::Scalar(7)));
  const auto frame = ReadVlocSequence(dir).value().LoadFrame(1);
  EXPECT_EQ(frame.status().code(), StatusCode::kInvalidArgument);
  ExpectOneLineNaming(frame.status(), dir + "/left/000001.png", "image is 30x20, expected 64x48");
}

TEST(VlocFormatBadInput, MissingImage) {
  const std::string dir = WriteSequence("vloc_missing_image", SensorType::kMono, 2);
  std::remove((dir + "/left/000000.png").c_str());
  const auto frame = ReadVlocSequence(dir).value().LoadFrame(0);
  EXPECT_EQ(frame.status().code(), StatusCode::kNotFound);
  ExpectOneLineNaming(frame.status(), dir + "/left/000000.png", "not found");
}

TEST(VlocFormatBadInput, InvalidCalibration) {
  const std::string dir = WriteSequence("vloc_bad_camera", SensorType::kMono, 1);
  testing::WriteTextFile(
      dir, "sequence.yaml",
      "format: vloc-sequence\nversion: 1\nsensor: mono\n"
      "camera: {model: pinhole, width: 64, height: 48, params: [-50, 50, 31.5, 23.5]}\n"
      "frames: frames.txt\n");
  const auto sequence = ReadVlocSequence(dir);
  EXPECT_EQ(sequence.status().code(), StatusCode::kInvalidArgument);
  ExpectOneLineNaming(sequence.status(), dir + "/sequence.yaml", "fx");
}

TEST(VlocFormatBadInput, UnknownKeyAndWrongVersion) {
  const std::string dir = WriteSequence("vloc_bad_keys", SensorType::kMono, 1);
  const std::string camera =
      "camera: {model: pinhole, width: 64, height: 48, params: [50, 50, 31.5, 23.5]}\n";
  testing::WriteTextFile(dir, "sequence.yaml",
                         "format: vloc-sequence\nversion: 1\nsensor: mono\n" + camera +
                             "frames: frames.txt\nfps: 30\n");
  ExpectOneLineNaming(ReadVlocSequence(dir).status(), "sequence.yaml", "unknown key 'fps'");
  testing::WriteTextFile(
      dir, "sequence.yaml",
      "format: vloc-sequence\nversion: 2\nsensor: mono\n" + camera + "frames: frames.txt\n");
  ExpectOneLineNaming(ReadVlocSequence(dir).status(), "sequence.yaml", "version");
  testing::WriteTextFile(dir, "sequence.yaml",
                         "format: vloc-sequence\nversion: 1\nsensor: mono\n" + camera +
                             "rolling_shutter: {readout_s: -0.01}\nframes: frames.txt\n");
  ExpectOneLineNaming(ReadVlocSequence(dir).status(), "sequence.yaml", "readout_s");
  testing::WriteTextFile(dir, "sequence.yaml",
                         "format: vloc-sequence\nversion: 1\nsensor: mono\n" + camera +
                             "rolling_shutter: {readout: 0.01}\nframes: frames.txt\n");
  ExpectOneLineNaming(ReadVlocSequence(dir).status(), "sequence.yaml", "unknown key 'readout'");
  testing::WriteTextFile(dir, "sequence.yaml", "format: [unclosed\n");
  EXPECT_EQ(ReadVlocSequence(dir).status().code(), StatusCode::kParseError);
}

TEST(OpenSequence, UnknownFolderAndFormatNames) {
  const std::string dir = testing::MakeTempDir("open_empty");
  EXPECT_EQ(OpenSequence(dir).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(OpenSequence(dir + "/absent").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ParseSequenceFormatName("4seasons").value(), SequenceFormat::kFourSeasons);
  EXPECT_FALSE(ParseSequenceFormatName("colmap").ok());
}

}  // namespace
}  // namespace vloc
