#include "vloc/util/config.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace vloc {
namespace {

struct Options {
  double huber_px = 2.0;
  float ratio = 0.8F;
  int iterations = 10;
  bool enabled = false;
  std::string name = "orb";
  std::vector<double> radii = {1.0};
};

Status ReadOptions(ConfigFile& config, Options* options) {
  ConfigSection tracker = config.Section("tracker");
  tracker.Read("huber_px", &options->huber_px);
  tracker.Read("iterations", &options->iterations);
  tracker.Section("matching").Read("ratio", &options->ratio);
  tracker.Section("matching").Read("radii", &options->radii);
  config.Section("").Read("enabled", &options->enabled);
  config.Section("").Read("name", &options->name);
  return config.Finish();
}

Result<Options> Parse(const std::string& text) {
  VLOC_ASSIGN_OR_RETURN(ConfigFile config, ConfigFile::Parse(text, "test.yaml"));
  Options options;
  VLOC_RETURN_IF_ERROR(ReadOptions(config, &options));
  return options;
}

TEST(ConfigTest, ReadsNestedValuesAndKeepsDefaultsForAbsentKeys) {
  auto options = Parse(
      "tracker:\n"
      "  huber_px: 3.5\n"
      "  matching: {ratio: 0.9, radii: [4, 8.5]}\n"
      "enabled: yes\n");
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  EXPECT_DOUBLE_EQ(options->huber_px, 3.5);
  EXPECT_FLOAT_EQ(options->ratio, 0.9F);
  EXPECT_EQ(options->radii, (std::vector<double>{4.0, 8.5}));
  EXPECT_TRUE(options->enabled);
  EXPECT_EQ(options->iterations, 10);
  EXPECT_EQ(options->name, "orb");
}

TEST(ConfigTest, EmptyConfigKeepsEveryDefault) {
  auto options = Parse("");
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  EXPECT_DOUBLE_EQ(options->huber_px, 2.0);
  ConfigFile none;
  Options defaults;
  EXPECT_TRUE(ReadOptions(none, &defaults).ok());
}

TEST(ConfigTest, BadValueNamesFileLineAndKey) {
  auto options = Parse("tracker:\n  iterations: 2.5\n");
  ASSERT_FALSE(options.ok());
  EXPECT_EQ(options.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(options.status().message().find("test.yaml:2: tracker.iterations: expected an integer"),
            std::string::npos)
      << options.status().message();
  EXPECT_FALSE(Parse("tracker: {huber_px: fast}\n").ok());
  EXPECT_FALSE(Parse("enabled: maybe\n").ok());
  EXPECT_FALSE(Parse("tracker: {huber_px: [1, 2]}\n").ok());
  EXPECT_FALSE(Parse("tracker: {matching: {radii: [1, x]}}\n").ok());
  EXPECT_FALSE(Parse("tracker: {huber_px: nan}\n").ok());
}

// A float option given 1e300 became infinity without an error (found while writing
// vloc_config_fuzzer, which reads every key as every type).
TEST(ConfigTest, FloatBeyondItsRangeIsAnError) {
  auto options = Parse("tracker:\n  matching: {ratio: 1e300}\n");
  ASSERT_FALSE(options.ok());
  EXPECT_NE(options.status().message().find(
                "test.yaml:2: tracker.matching.ratio: expected a number within float's range"),
            std::string::npos)
      << options.status().message();
  EXPECT_FLOAT_EQ(Parse("tracker: {matching: {ratio: 3e38}}\n").value().ratio, 3e38F);
}

TEST(ConfigTest, UnknownKeyIsAnError) {
  auto options = Parse("tracker:\n  huber: 3\n");
  ASSERT_FALSE(options.ok());
  EXPECT_NE(options.status().message().find("test.yaml:2: tracker.huber: unknown option"),
            std::string::npos)
      << options.status().message();
}

TEST(ConfigTest, MalformedFilesAreParseErrors) {
  for (const char* text : {"tracker: [1, 2\n", "- 1\n- 2\n", "just a word\n", "a:\n", "a: {b: [[1]]}\n",
                           "a.b: 1\n"}) {
    auto config = ConfigFile::Parse(text, "bad.yaml");
    ASSERT_FALSE(config.ok()) << text;
    EXPECT_EQ(config.status().code(), StatusCode::kParseError) << text;
    EXPECT_EQ(config.status().message().rfind("bad.yaml", 0), 0U) << config.status().message();
  }
}

TEST(ConfigTest, LoadsFromDiskAndReportsMissingFile) {
  EXPECT_EQ(ConfigFile::Load("/nonexistent/odometry.yaml").status().code(), StatusCode::kNotFound);
  const std::string path = ::testing::TempDir() + "/vloc_config_test.yaml";
  {
    std::ofstream out(path);
    out << "name: xfeat\n";
  }
  auto config = ConfigFile::Load(path);
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  std::string name;
  EXPECT_TRUE(config->Section("").Read("name", &name));
  EXPECT_EQ(name, "xfeat");
  EXPECT_TRUE(config->Finish().ok());
  std::remove(path.c_str());
}

enum class Shape { kRound, kSquare };

struct FieldsExample {
  double tolerance = 1.0e-5;
  float ratio = 0.85F;
  size_t count = 3;
  Shape shape = Shape::kRound;
  std::string name = "a b";
};

template <typename Fields, typename Options>
void ExampleFields(Fields& fields, Options& o) {
  fields.Field("solver.tolerance", &o.tolerance);
  fields.Field("solver.ratio", &o.ratio);
  fields.Field("count", &o.count);
  fields.Choice("shape", &o.shape, {{"round", Shape::kRound}, {"square", Shape::kSquare}});
  fields.Field("name", &o.name);
}

TEST(ConfigTest, FieldsWriteNestedYamlThatReadsBackExactly) {
  const FieldsExample example;
  ConfigFieldWriter writer;
  ExampleFields(writer, example);
  EXPECT_EQ(writer.Yaml("# example\n"),
            "# example\nsolver:\n  tolerance: 0.00001\n  ratio: 0.85\ncount: 3\nshape: round\n"
            "name: \"a b\"\n");
  auto config = ConfigFile::Parse(writer.Yaml(), "written.yaml");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  FieldsExample read;
  read.tolerance = 0.0;
  read.ratio = 0.0F;
  read.count = 0;
  read.shape = Shape::kSquare;
  read.name.clear();
  ConfigFieldReader reader(*config);
  ExampleFields(reader, read);
  ASSERT_TRUE(config->Finish().ok());
  EXPECT_EQ(read.tolerance, example.tolerance);
  EXPECT_EQ(read.ratio, example.ratio);
  EXPECT_EQ(read.count, example.count);
  EXPECT_EQ(read.shape, example.shape);
  EXPECT_EQ(read.name, example.name);
}

TEST(ConfigTest, FieldsRejectAChoiceNotListedAndANegativeCount) {
  for (const auto& [text, expected] :
       std::vector<std::pair<std::string, std::string>>{
           {"shape: oval\n", "c.yaml:1: shape: expected round or square, got 'oval'"},
           {"count: -2\n", "c.yaml:1: count: expected a non-negative integer, got '-2'"}}) {
    auto config = ConfigFile::Parse(text, "c.yaml");
    ASSERT_TRUE(config.ok());
    FieldsExample options;
    ConfigFieldReader reader(*config);
    ExampleFields(reader, options);
    EXPECT_EQ(config->Finish().message(), expected);
    EXPECT_EQ(options.shape, Shape::kRound);
    EXPECT_EQ(options.count, 3u);
  }
}

}  // namespace
}  // namespace vloc
