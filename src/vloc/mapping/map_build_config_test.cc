#include "vloc/mapping/map_build_config.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "vloc/testing/config_checks.h"

namespace vloc {
namespace {

TEST(MapBuildConfigTest, ReadsKeysAndKeepsDefaults) {
  auto config = ConfigFile::Parse(
      "keyframes: {distance_m: 0.5, max_count: 40}\n"
      "stereo: {method: descriptor, patch: {min_score: 0.9}}\n"
      "build: {min_views: 3, max_position_sigma_m: 0.02, epipolar_matching_with_depth: true,\n"
      "        max_depth_disagreement: 0.05, max_point_distance_m: 7, refine_poses: true,\n"
      "        pose_prior_sigma_rotation_rad: 0.01, pose_prior_sigma_translation_m: 0.02,\n"
      "        subpixel_refinement: false, subpixel: {search_px: 4, min_score: 0.7}}\n",
      "map.yaml");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  SequenceMapOptions options;
  ASSERT_TRUE(ReadSequenceMapOptions(*config, &options).ok());
  EXPECT_DOUBLE_EQ(options.keyframe_distance_m, 0.5);
  EXPECT_EQ(options.max_keyframes, 40U);
  EXPECT_DOUBLE_EQ(options.keyframe_angle_deg, SequenceMapOptions().keyframe_angle_deg);
  EXPECT_EQ(options.stereo_method, StereoMethod::kDescriptor);
  EXPECT_FLOAT_EQ(options.patch_stereo.min_score, 0.9F);
  EXPECT_EQ(options.build.min_views, 3);
  EXPECT_DOUBLE_EQ(options.build.max_position_sigma_m, 0.02);
  EXPECT_TRUE(options.build.epipolar_matching_with_depth);
  EXPECT_DOUBLE_EQ(options.build.max_depth_disagreement, 0.05);
  EXPECT_DOUBLE_EQ(options.build.max_point_distance_m, 7.0);
  EXPECT_TRUE(options.build.refine_poses);
  EXPECT_DOUBLE_EQ(options.build.pose_prior_sigma_rotation_rad, 0.01);
  EXPECT_DOUBLE_EQ(options.build.pose_prior_sigma_translation_m, 0.02);
  EXPECT_FALSE(options.build.subpixel_refinement);
  EXPECT_EQ(options.build.subpixel.search_px, 4);
  EXPECT_FLOAT_EQ(options.build.subpixel.min_score, 0.7F);
  EXPECT_EQ(options.build.subpixel.half_window, SubpixelOptions().half_window);
}

TEST(MapBuildConfigTest, UnknownKeysBadValuesAndInvalidOptionsAreOneLineErrors) {
  struct Case {
    const char* text;
    const char* expected;
  };
  for (const Case& c : {Case{"build: {min_view: 3}\n", "build.min_view"},
                        Case{"build: {min_views: three}\n", "build.min_views"},
                        Case{"stereo: {method: sgm}\n", "stereo.method"},
                        Case{"build: {min_views: 1}\n", "min_views"},
                        Case{"build: {subpixel: {search_px: 0}}\n", "search_px"},
                        Case{"build: {subpixel: {radius: 2}}\n", "build.subpixel.radius"},
                        Case{"build: {max_depth_disagreement: -1}\n", "max_depth_disagreement"},
                        Case{"build: {max_point_distance_m: -1}\n", "max_point_distance_m"},
                        Case{"build: {refine_poses: yes please}\n", "build.refine_poses"},
                        Case{"build: {refine_poses: true, pose_prior_sigma_rotation_rad: 0}\n",
                             "pose prior sigmas"}}) {
    auto config = ConfigFile::Parse(c.text, "map.yaml");
    ASSERT_TRUE(config.ok()) << c.text;
    SequenceMapOptions options;
    const Status status = ReadSequenceMapOptions(*config, &options);
    EXPECT_FALSE(status.ok()) << c.text;
    EXPECT_NE(status.message().find(c.expected), std::string::npos) << status.ToString();
    EXPECT_EQ(status.message().find('\n'), std::string::npos);
  }
}

// Each shipped config is its sensor's defaults, every key of them: read over the defaults it
// changes nothing, and it lists every key the options have.
TEST(MapBuildConfigTest, ShippedConfigsAreEveryKeyOfTheirSensorsDefaults) {
  const char* source = std::getenv("VLOC_SOURCE_DIR");
  if (source == nullptr) GTEST_SKIP() << "VLOC_SOURCE_DIR not set (ctest sets it)";
  const std::pair<const char*, SensorType> files[] = {{"map_stereo.yaml", SensorType::kStereo},
                                                      {"map_rgbd.yaml", SensorType::kRgbd}};
  for (const auto& [name, sensor] : files) {
    auto config = ConfigFile::Load(std::string(source) + "/configs/" + name);
    ASSERT_TRUE(config.ok()) << config.status().ToString();
    const SequenceMapOptions defaults = SequenceMapOptions::ForSensor(sensor);
    SequenceMapOptions options = defaults;
    ASSERT_TRUE(ReadSequenceMapOptions(*config, &options).ok()) << name;
    testing::ExpectEveryKeyAtItsDefault(*config, WriteSequenceMapOptions(defaults),
                                        WriteSequenceMapOptions(options), name);
  }
}

// What the writer prints reads back as the same options, over other defaults.
TEST(MapBuildConfigTest, WrittenOptionsReadBackTheSame) {
  SequenceMapOptions rgbd = SequenceMapOptions::ForSensor(SensorType::kRgbd);
  rgbd.build.pose_prior_sigma_rotation_rad = 1.0e-9;  // the exponent form
  rgbd.build.global_descriptor.seed = 4000000000u;
  rgbd.build.colmap.executable = "/opt/colmap \"3.8\"\\bin/colmap";
  rgbd.max_keyframes = 12;
  rgbd.stereo_method = StereoMethod::kDescriptor;
  const ConfigFieldWriter written = WriteSequenceMapOptions(rgbd);
  auto config = ConfigFile::Parse(written.Yaml("# header\n"), "written.yaml");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  SequenceMapOptions read = SequenceMapOptions::ForSensor(SensorType::kStereo);
  ASSERT_TRUE(ReadSequenceMapOptions(*config, &read).ok());
  EXPECT_EQ(WriteSequenceMapOptions(read).entries(), written.entries());
  EXPECT_DOUBLE_EQ(read.build.pose_prior_sigma_rotation_rad, 1.0e-9);
  EXPECT_EQ(read.build.colmap.executable, "/opt/colmap \"3.8\"\\bin/colmap");
  EXPECT_EQ(read.build.global_descriptor.seed, 4000000000u);
  EXPECT_EQ(read.stereo_method, StereoMethod::kDescriptor);
}

// RGB-D recordings get their own defaults (the measurements are in configs/map_rgbd.yaml).
TEST(MapBuildConfigTest, RgbdDefaultsDifferFromStereoWhereMeasured) {
  const SequenceMapOptions stereo = SequenceMapOptions::ForSensor(SensorType::kStereo);
  const SequenceMapOptions rgbd = SequenceMapOptions::ForSensor(SensorType::kRgbd);
  EXPECT_EQ(stereo.build.triangulator, MapTriangulator::kColmap);
  EXPECT_EQ(rgbd.build.triangulator, MapTriangulator::kBuiltin);
  EXPECT_FALSE(stereo.build.refine_poses);
  EXPECT_TRUE(rgbd.build.refine_poses);
  EXPECT_GT(rgbd.build.max_reprojection_error_px, stereo.build.max_reprojection_error_px);
  const auto a = WriteSequenceMapOptions(stereo).entries();
  const auto b = WriteSequenceMapOptions(rgbd).entries();
  ASSERT_EQ(a.size(), b.size());
  int different = 0;
  for (size_t i = 0; i < a.size(); ++i) different += a[i].second != b[i].second;
  EXPECT_EQ(different, 10);
  EXPECT_EQ(WriteSequenceMapOptions(SequenceMapOptions::ForSensor(SensorType::kMono)).entries(), a);
}

TEST(MapBuildConfigTest, GlobalDescriptorKeys) {
  auto config = ConfigFile::Parse(
      "build: {global_descriptor: {method: vlad, clusters: 16, output_dims: 64, assignments: 2,\n"
      "        normalize_residuals: true, power: 0.3,\n"
      "        whitening_shrinkage: 0.5, kmeans_iterations: 7, max_training_descriptors: 5000,\n"
      "        seed: 3}}\n",
      "map.yaml");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  SequenceMapOptions options;
  const Status read = ReadSequenceMapOptions(*config, &options);
  ASSERT_TRUE(read.ok()) << read.ToString();
  const GlobalDescriptorOptions& g = options.build.global_descriptor;
  EXPECT_EQ(g.method, GlobalDescriptorMethod::kVlad);
  EXPECT_EQ(g.clusters, 16);
  EXPECT_EQ(g.output_dims, 64);
  EXPECT_EQ(g.assignments, 2);
  EXPECT_TRUE(g.normalize_residuals);
  EXPECT_DOUBLE_EQ(g.power, 0.3);
  EXPECT_DOUBLE_EQ(g.whitening_shrinkage, 0.5);
  EXPECT_EQ(g.kmeans_iterations, 7);
  EXPECT_EQ(g.max_training_descriptors, 5000);
  EXPECT_EQ(g.seed, 3u);
  auto mean = ConfigFile::Parse("build: {global_descriptor: {method: mean}}\n", "map.yaml");
  ASSERT_TRUE(mean.ok());
  SequenceMapOptions mean_options;
  ASSERT_TRUE(ReadSequenceMapOptions(*mean, &mean_options).ok());
  EXPECT_EQ(mean_options.build.global_descriptor.method, GlobalDescriptorMethod::kMean);
  EXPECT_EQ(mean_options.build.global_descriptor.clusters, GlobalDescriptorOptions().clusters);
  for (const char* text : {"build: {global_descriptor: {method: netvlad}}\n",
                           "build: {global_descriptor: {clusters: 0}}\n",
                           "build: {global_descriptor: {output_dim: 64}}\n"}) {
    auto bad = ConfigFile::Parse(text, "map.yaml");
    ASSERT_TRUE(bad.ok());
    SequenceMapOptions o;
    const Status status = ReadSequenceMapOptions(*bad, &o);
    EXPECT_FALSE(status.ok()) << text;
    EXPECT_NE(status.message().find("global_descriptor"), std::string::npos) << status.message();
    EXPECT_EQ(status.message().find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace vloc
