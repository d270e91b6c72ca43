#include "vloc/pipeline/odometry_config.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <utility>

#include "vloc/testing/config_checks.h"
#include "vloc/testing/test_data.h"

namespace vloc::pipeline {
namespace {

Status ReadText(const std::string& text, OdometryOptions* options) {
  Result<ConfigFile> config = ConfigFile::Parse(text, "odom.yaml");
  if (!config.ok()) return config.status();
  return ReadOdometryConfig(&*config, "odom.yaml", options);
}

TEST(OdometryConfigTest, ChangesOnlyTheListedKeys) {
  OdometryOptions options = OdometryOptions::ForSensor(SensorType::kStereo);
  const OdometryOptions defaults = options;
  ASSERT_TRUE(ReadText("threaded: false\n"
                       "handoff_frames: 5\n"
                       "frame: {num_features: 800}\n"
                       "tracker:\n"
                       "  min_new_points: 250\n"
                       "  refinement: {num_rounds: 3}\n"
                       "keyframes: {max_frames: 12}\n"
                       "mapper:\n"
                       "  covisible_keyframes: 6\n"
                       "  bundle: {robust_iterations: 3}\n",
                       &options)
                  .ok());
  EXPECT_FALSE(options.threaded);
  EXPECT_EQ(options.handoff_frames, 5);
  EXPECT_EQ(options.frame.orb.num_features, 800);
  EXPECT_EQ(options.tracker.min_new_points, 250);
  EXPECT_EQ(options.tracker.tracker.refinement.num_rounds, 3);
  EXPECT_EQ(options.tracker.keyframes.max_frames, 12);
  EXPECT_EQ(options.mapper.covisible_keyframes, 6);
  EXPECT_EQ(options.mapper.bundle.robust_iterations, 3);
  // Untouched keys keep the sensor's defaults.
  EXPECT_EQ(options.tracker.tracker.last_frame_radius_px,
            defaults.tracker.tracker.last_frame_radius_px);
  EXPECT_EQ(options.mapper.bundle.inlier_iterations, defaults.mapper.bundle.inlier_iterations);
}

TEST(OdometryConfigTest, ReadsTheStereoMatcherKeys) {
  OdometryOptions options = OdometryOptions::ForSensor(SensorType::kStereo);
  const OdometryOptions defaults = options;
  ASSERT_TRUE(ReadText("frame: {stereo_max_hamming_bits: 60, stereo_ratio: 0.8,\n"
                       "        stereo_mutual: false, stereo_min_zncc: 0.6}\n",
                       &options)
                  .ok());
  EXPECT_EQ(options.frame.stereo.max_hamming_bits, 60);
  EXPECT_FLOAT_EQ(options.frame.stereo.ratio, 0.8F);
  EXPECT_FALSE(options.frame.stereo.mutual);
  EXPECT_FLOAT_EQ(options.frame.stereo.min_zncc, 0.6F);
  EXPECT_EQ(options.frame.stereo.search_px, defaults.frame.stereo.search_px);
  // Out of range: a one-line error.
  OdometryOptions bad = defaults;
  EXPECT_FALSE(ReadText("frame: {stereo_min_zncc: 1.5}\n", &bad).ok());
}

TEST(OdometryConfigTest, PyramidOfTheTrackerFollowsTheExtractor) {
  OdometryOptions options = OdometryOptions::ForSensor(SensorType::kRgbd);
  ASSERT_TRUE(ReadText("frame: {num_levels: 6, scale_factor: 1.3}\n", &options).ok());
  EXPECT_EQ(options.tracker.tracker.scale_levels, 6);
  EXPECT_FLOAT_EQ(options.tracker.tracker.scale_factor, 1.3F);
}

TEST(OdometryConfigTest, UnknownKeyBadValueAndRangeAreOneLineErrors) {
  OdometryOptions options = OdometryOptions::ForSensor(SensorType::kStereo);
  const Status unknown = ReadText("tracker:\n  min_inlier: 20\n", &options);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.message().find("odom.yaml"), std::string::npos) << unknown.message();
  EXPECT_NE(unknown.message().find("tracker.min_inlier"), std::string::npos) << unknown.message();

  options = OdometryOptions::ForSensor(SensorType::kStereo);
  const Status bad = ReadText("keyframes: {max_frames: many}\n", &options);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("keyframes.max_frames"), std::string::npos) << bad.message();

  options = OdometryOptions::ForSensor(SensorType::kStereo);
  const Status range = ReadText("tracker: {min_inliers: 1}\n", &options);
  ASSERT_FALSE(range.ok());
  EXPECT_EQ(range.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(range.message().find("odom.yaml"), std::string::npos) << range.message();
  EXPECT_EQ(range.message().find('\n'), std::string::npos);

  // The rolling-shutter keys: a readout of a second or more, a prior of zero width.
  const std::pair<const char*, const char*> rolling[] = {
      {"frame: {rolling_shutter_readout_ms: 1500}\n", "rolling_shutter_readout_ms"},
      {"tracker: {angular_velocity_sigma_rad_s: 0}\n", "angular_velocity_sigma_rad_s"}};
  for (const auto& [text, key] : rolling) {
    options = OdometryOptions::ForSensor(SensorType::kRgbd);
    const Status status = ReadText(text, &options);
    ASSERT_FALSE(status.ok()) << text;
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << text;
    EXPECT_NE(status.message().find("odom.yaml"), std::string::npos) << status.message();
    EXPECT_NE(status.message().find(key), std::string::npos) << status.message();
    EXPECT_EQ(status.message().find('\n'), std::string::npos);
  }
}

TEST(OdometryConfigTest, MissingFileIsAnError) {
  OdometryOptions options;
  const std::string dir = testing::MakeTempDir("odometry_config");
  const Status status = LoadOdometryConfig(dir + "/absent.yaml", &options);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("absent.yaml"), std::string::npos) << status.message();
}

// The example configs in configs/ load and write out the sensor defaults (so that editing one
// value of a copy changes only that value).
// Each shipped config is its sensor's defaults, every key of them: read over the defaults it
// changes nothing, and it lists every key the options have.
TEST(OdometryConfigTest, ShippedConfigsAreEveryKeyOfTheirSensorsDefaults) {
  const char* source = std::getenv("VLOC_SOURCE_DIR");
  if (source == nullptr) GTEST_SKIP() << "VLOC_SOURCE_DIR not set (ctest sets it)";
  const std::pair<const char*, SensorType> files[] = {{"odometry_stereo.yaml", SensorType::kStereo},
                                                      {"odometry_rgbd.yaml", SensorType::kRgbd}};
  for (const auto& [file, sensor] : files) {
    const std::string path = std::string(source) + "/configs/" + file;
    auto config = ConfigFile::Load(path);
    ASSERT_TRUE(config.ok()) << config.status().ToString();
    const OdometryOptions defaults = OdometryOptions::ForSensor(sensor);
    OdometryOptions options = defaults;
    const Status status = ReadOdometryConfig(&*config, path, &options);
    ASSERT_TRUE(status.ok()) << status.ToString();
    testing::ExpectEveryKeyAtItsDefault(*config, WriteOdometryOptions(defaults),
                                        WriteOdometryOptions(options), file);
  }
}

// What the writer prints reads back as the same options, over the other sensor's defaults.
TEST(OdometryConfigTest, WrittenOptionsReadBackTheSame) {
  OdometryOptions options = OdometryOptions::ForSensor(SensorType::kRgbd);
  options.frame.rolling_shutter_readout_ms = 27.75;
  options.tracker.tracker.refinement.function_tolerance = 1.0e-9;
  options.threaded = false;
  const ConfigFieldWriter written = WriteOdometryOptions(options);
  auto config = ConfigFile::Parse(written.Yaml(), "written.yaml");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  OdometryOptions read = OdometryOptions::ForSensor(SensorType::kStereo);
  ASSERT_TRUE(ReadOdometryConfig(&*config, "written.yaml", &read).ok());
  EXPECT_EQ(WriteOdometryOptions(read).entries(), written.entries());
  EXPECT_DOUBLE_EQ(read.frame.rolling_shutter_readout_ms, 27.75);
  EXPECT_EQ(read.frame.orb.num_features, 1000);
  EXPECT_FALSE(read.threaded);
}

}  // namespace
}  // namespace vloc::pipeline
