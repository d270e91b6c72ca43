// Tests of `vloc eval` as a user runs it: exit codes, one-line errors, the JSON schema, the plots
// and agreement with evo's printed numbers through the whole command (file reading included).
// Also the input errors of `vloc features match`, which share the binary and these helpers.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "vloc/map/map_io.h"
#include "vloc/map/synthetic_map.h"
#include "vloc/testing/test_data.h"
#include "vloc_cli.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

using testing::CountLines;
using testing::RunResult;
using testing::RunVloc;
using testing::Slurp;

void ExpectStatistics(const nlohmann::json& stats) {
  ASSERT_TRUE(stats.is_object());
  EXPECT_EQ(stats.size(), 8u) << stats.dump();
  for (const char* key : {"rmse", "mean", "median", "std", "min", "max", "sse", "count"}) {
    EXPECT_TRUE(stats.contains(key)) << key;
  }
}

// A TUM file of `n` poses on a curve, stamps start + i * 0.1.
std::string WriteTum(const std::string& dir, const std::string& name, int n, double start) {
  std::ostringstream text;
  text.precision(17);
  for (int i = 0; i < n; ++i) {
    text << start + 0.1 * i << " " << std::cos(0.2 * i) << " " << std::sin(0.3 * i) << " "
         << 0.05 * i << " 0 0 0 1\n";
  }
  return testing::WriteTextFile(dir, name, text.str());
}

TEST(EvalCli, AteOnEvoTestDataWithJsonAndPlots) {
  VLOC_DATA_OR_SKIP(gt, "trajectories/freiburg1_xyz-groundtruth.txt");
  VLOC_DATA_OR_SKIP(est, "trajectories/freiburg1_xyz-rgbdslam.txt");
  const std::string dir = testing::MakeTempDir("eval_cli_ate");
  const RunResult run = RunVloc("eval ate --gt " + gt + " --est " + est + " --json " + dir +
                                "/ate.json --plot " + dir + "/plots");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("rmse"), std::string::npos);
  EXPECT_NE(run.out.find("0.013470"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("2.057700"), std::string::npos) << run.out;

  const nlohmann::json json = nlohmann::json::parse(Slurp(dir + "/ate.json"));
  EXPECT_EQ(json["metric"], "ate");
  EXPECT_EQ(json["alignment"], "se3");
  EXPECT_EQ(json["pairs"], 785);
  ExpectStatistics(json["translation"]);
  ExpectStatistics(json["rotation_deg"]);
  EXPECT_NEAR(json["translation"]["rmse"].get<double>(), 0.013470, 5e-7);
  EXPECT_NEAR(json["translation"]["mean"].get<double>(), 0.012024, 5e-7);
  EXPECT_NEAR(json["translation"]["max"].get<double>(), 0.034760, 5e-7);
  EXPECT_NEAR(json["rotation_deg"]["rmse"].get<double>(), 2.057700, 5e-7);
  EXPECT_EQ(json["translation"]["count"], 785);

  for (const char* name : {"ate_top_view.png", "ate_translation_error.png", "ate_rotation_error.png"}) {
    const std::string png = Slurp(dir + "/plots/" + name);
    ASSERT_GT(png.size(), 1000u) << name;
    EXPECT_EQ(png.substr(1, 3), "PNG") << name;
  }
}

TEST(EvalCli, RpeAndOtherAlignmentsOnEvoTestData) {
  VLOC_DATA_OR_SKIP(gt, "trajectories/freiburg1_xyz-groundtruth.txt");
  VLOC_DATA_OR_SKIP(est, "trajectories/freiburg1_xyz-rgbdslam.txt");
  const std::string dir = testing::MakeTempDir("eval_cli_rpe");
  RunResult run = RunVloc("eval rpe --gt " + gt + " --est " + est + " --delta 1 --unit frames" +
                          " --json " + dir + "/rpe.json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json json = nlohmann::json::parse(Slurp(dir + "/rpe.json"));
  EXPECT_EQ(json["metric"], "rpe");
  EXPECT_EQ(json["alignment"], "none");
  EXPECT_EQ(json["delta_unit"], "frames");
  ExpectStatistics(json["translation"]);
  ExpectStatistics(json["rotation_deg"]);
  EXPECT_EQ(json["translation"]["count"], 784);
  EXPECT_NEAR(json["translation"]["rmse"].get<double>(), 0.005764, 5e-7);
  EXPECT_NEAR(json["translation"]["mean"].get<double>(), 0.004816, 5e-7);
  EXPECT_NEAR(json["translation"]["max"].get<double>(), 0.020866, 5e-7);
  EXPECT_NEAR(json["rotation_deg"]["rmse"].get<double>(), 0.353613, 5e-7);

  run = RunVloc("eval ate --align none --gt " + gt + " --est " + est + " --json " + dir + "/n.json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NEAR(nlohmann::json::parse(Slurp(dir + "/n.json"))["translation"]["rmse"].get<double>(),
              0.020079, 5e-7);
  run = RunVloc("eval ate --align sim3 --format tum --gt " + gt + " --est " + est + " --json " +
                dir + "/s.json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NEAR(nlohmann::json::parse(Slurp(dir + "/s.json"))["translation"]["rmse"].get<double>(),
              0.013389, 5e-7);
}

TEST(EvalCli, Fr2DeskOrbAte) {
  VLOC_DATA_OR_SKIP(gt, "trajectories/fr2_desk_groundtruth.txt");
  VLOC_DATA_OR_SKIP(est, "trajectories/fr2_desk_ORB.txt");
  const std::string dir = testing::MakeTempDir("eval_cli_fr2");
  const RunResult run =
      RunVloc("eval ate --gt " + gt + " --est " + est + " --json " + dir + "/a.json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json json = nlohmann::json::parse(Slurp(dir + "/a.json"));
  EXPECT_EQ(json["pairs"], 2174);
  EXPECT_NEAR(json["translation"]["rmse"].get<double>(), 0.008119, 5e-7);
  EXPECT_NEAR(json["translation"]["mean"].get<double>(), 0.007492, 5e-7);
  EXPECT_NEAR(json["translation"]["max"].get<double>(), 0.024300, 5e-7);
}

TEST(EvalCli, MissingFileIsOneLineNamingIt) {
  const std::string dir = testing::MakeTempDir("eval_cli_missing");
  const std::string est = WriteTum(dir, "est.txt", 10, 0.0);
  const RunResult run = RunVloc("eval ate --gt " + dir + "/nope.txt --est " + est);
  EXPECT_EQ(run.exit_code, 3);
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("nope.txt"), std::string::npos) << run.err;
}

TEST(EvalCli, MalformedFileIsOneLineWithTheLine) {
  const std::string dir = testing::MakeTempDir("eval_cli_malformed");
  const std::string gt = testing::WriteTextFile(dir, "gt.txt", "0 1 2 3 0 0 0 1\n1 1 2 x 0 0 0 1\n");
  const RunResult run = RunVloc("eval ate --format tum --gt " + gt + " --est " + gt);
  EXPECT_EQ(run.exit_code, 3);
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("gt.txt:2"), std::string::npos) << run.err;
}

TEST(EvalCli, NoAssociatedPairs) {
  const std::string dir = testing::MakeTempDir("eval_cli_nopairs");
  const std::string gt = WriteTum(dir, "gt.txt", 10, 0.0);
  const std::string est = WriteTum(dir, "est.txt", 10, 100.0);
  const RunResult run = RunVloc("eval rpe --gt " + gt + " --est " + est);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("no associated pairs"), std::string::npos) << run.err;
  // The offset brings them together.
  EXPECT_EQ(RunVloc("eval rpe --gt " + gt + " --est " + est + " --offset -100").exit_code, 0);
}

TEST(EvalCli, TooFewPairsForAlignment) {
  const std::string dir = testing::MakeTempDir("eval_cli_few");
  const std::string gt = WriteTum(dir, "gt.txt", 2, 0.0);
  const RunResult run = RunVloc("eval ate --align sim3 --gt " + gt + " --est " + gt);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("too few associated pairs"), std::string::npos) << run.err;
  EXPECT_EQ(RunVloc("eval ate --align none --gt " + gt + " --est " + gt).exit_code, 0);
}

// The exit codes of a command line that does not parse, through the process as a script sees
// them (the in-process test, apps/command_line_test.cc, walks every command).
TEST(EvalCli, CommandLineErrorsExitOneOrTwoWithOneLine) {
  struct Case {
    std::string args;
    int exit_code;
    std::string says;
  };
  for (const Case& c : std::vector<Case>{
           {"eval ate", 1, "vloc eval ate: --gt is required"},
           {"eval ate --gt a --est b --bogus", 1, "unknown option or argument '--bogus'"},
           {"odometry --bogus", 1, "vloc odometry: unknown option or argument '--bogus'"},
           {"bogus", 1, "vloc: unknown command 'bogus'"},
           {"eval", 1, "vloc eval: a command is required"},
           {"eval ate --gt a --est b --max-diff abc", 2, "--max-diff"},
           {"odometry --sequence s --out t --max-frames many", 2, "--max-frames"}}) {
    const RunResult run = RunVloc(c.args);
    EXPECT_EQ(run.exit_code, c.exit_code) << c.args << ": " << run.err;
    EXPECT_EQ(CountLines(run.err), 1) << c.args << ": " << run.err;
    EXPECT_NE(run.err.find(c.says), std::string::npos) << c.args << ": " << run.err;
  }
  const RunResult help = RunVloc("eval ate --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--max-diff"), std::string::npos);
}

TEST(EvalCli, BadOptionValues) {
  const std::string dir = testing::MakeTempDir("eval_cli_options");
  const std::string gt = WriteTum(dir, "gt.txt", 10, 0.0);
  for (const std::string& options :
       {std::string("--align se4"), std::string("--relation yaw"), std::string("--format csv"),
        std::string("--max-diff -1")}) {
    const RunResult run = RunVloc("eval ate --gt " + gt + " --est " + gt + " " + options);
    EXPECT_EQ(run.exit_code, 2) << options << ": " << run.err;
    EXPECT_EQ(CountLines(run.err), 1) << options << ": " << run.err;
  }
  const RunResult rpe = RunVloc("eval rpe --gt " + gt + " --est " + gt + " --delta 50");
  EXPECT_EQ(rpe.exit_code, 2) << rpe.err;
  EXPECT_NE(rpe.err.find("no pose pair"), std::string::npos) << rpe.err;
  const RunResult unit = RunVloc("eval rpe --gt " + gt + " --est " + gt + " --unit km");
  EXPECT_EQ(unit.exit_code, 2) << unit.err;
}

TEST(EvalCli, KittiWithoutTimesPairsByIndex) {
  const std::string dir = testing::MakeTempDir("eval_cli_kitti");
  std::ostringstream gt_text;
  std::ostringstream est_text;
  gt_text.precision(17);
  est_text.precision(17);
  for (int i = 0; i < 6; ++i) {
    const double x = std::cos(0.5 * i);
    const double y = std::sin(0.7 * i);
    gt_text << "1 0 0 " << x << " 0 1 0 " << y << " 0 0 1 " << 0.1 * i << "\n";
    est_text << "1 0 0 " << x + 0.25 << " 0 1 0 " << y << " 0 0 1 " << 0.1 * i << "\n";
  }
  const std::string gt = testing::WriteTextFile(dir, "gt.txt", gt_text.str());
  const std::string est = testing::WriteTextFile(dir, "est.txt", est_text.str());
  const RunResult run = RunVloc("eval ate --align none --gt " + gt + " --est " + est + " --json " +
                                dir + "/k.json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json json = nlohmann::json::parse(Slurp(dir + "/k.json"));
  EXPECT_EQ(json["pairs"], 6);
  EXPECT_NEAR(json["translation"]["rmse"].get<double>(), 0.25, 1e-12);

  const std::string shorter = testing::WriteTextFile(
      dir, "short.txt", est_text.str().substr(0, est_text.str().rfind('\n', est_text.str().size() - 2) + 1));
  const RunResult mismatch = RunVloc("eval ate --gt " + gt + " --est " + shorter);
  EXPECT_EQ(mismatch.exit_code, 2) << mismatch.err;
  EXPECT_EQ(CountLines(mismatch.err), 1) << mismatch.err;
  EXPECT_NE(mismatch.err.find("equally many poses"), std::string::npos) << mismatch.err;
}

TEST(EvalCli, UnwritableJsonOrPlotFolder) {
  const std::string dir = testing::MakeTempDir("eval_cli_unwritable");
  const std::string gt = WriteTum(dir, "gt.txt", 10, 0.0);
  const RunResult json = RunVloc("eval ate --gt " + gt + " --est " + gt + " --json " + dir +
                                 "/missing/folder/a.json");
  EXPECT_NE(json.exit_code, 0);
  EXPECT_EQ(CountLines(json.err), 1) << json.err;
  const std::string blocker = testing::WriteTextFile(dir, "file", "x");
  const RunResult plot = RunVloc("eval ate --gt " + gt + " --est " + gt + " --plot " + blocker);
  EXPECT_NE(plot.exit_code, 0);
  EXPECT_EQ(CountLines(plot.err), 1) << plot.err;
}

TEST(EvalCli, PlotDrawsTheMapAndEveryEstimate) {
  const std::string dir = testing::MakeTempDir("eval_cli_plot");
  const std::string map = dir + "/map.vmap";
  ASSERT_TRUE(SaveMap(MakeSyntheticMap({}), map).ok());
  const std::string gt = WriteTum(dir, "gt.txt", 30, 0.0);
  const std::string est = WriteTum(dir, "est.txt", 20, 0.5);
  const RunResult run =
      RunVloc("eval plot --map " + map + " --gt " + gt + " --est 'run one=" + est +
              "' --est two=" + gt + " --out " + dir + "/top.png --title 'a run'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const cv::Mat image = cv::imread(dir + "/top.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1200);
  EXPECT_EQ(image.rows, 1000);
}

// Each bad input is one line naming the file or flag, with the input (3) or usage (2) exit code,
// and writes no picture.
TEST(EvalCli, PlotBadInputsAreOneLineErrors) {
  const std::string dir = testing::MakeTempDir("eval_cli_plot_errors");
  const std::string map = dir + "/map.vmap";
  ASSERT_TRUE(SaveMap(MakeSyntheticMap({}), map).ok());
  const std::string garbage = testing::WriteTextFile(dir, "garbage.vmap", "not a map\n");
  const std::string gt = WriteTum(dir, "gt.txt", 10, 0.0);
  const std::string out = " --out " + dir + "/top.png";
  const auto expect_error = [](const RunResult& run, int code, const std::string& text) {
    EXPECT_EQ(run.exit_code, code) << run.err;
    EXPECT_EQ(CountLines(run.err), 1) << run.err;
    EXPECT_NE(run.err.find(text), std::string::npos) << run.err;
  };
  const std::string with_gt = "eval plot --gt " + gt + " --est e=" + gt + out + " --map ";
  expect_error(RunVloc(with_gt + dir + "/none.vmap"), 3, "none.vmap");
  expect_error(RunVloc(with_gt + garbage), 3, "garbage.vmap");
  const std::string with_map = "eval plot --map " + map + out + " --gt " + gt;
  expect_error(RunVloc(with_map + " --est e=" + dir + "/no_est.txt"), 3, "no_est.txt");
  expect_error(
      RunVloc("eval plot --map " + map + out + " --est e=" + gt + " --gt " + dir + "/no_gt.txt"), 3,
      "no_gt.txt");
  expect_error(RunVloc(with_map + " --est " + gt), 2, "expected NAME=FILE");
  expect_error(RunVloc(with_map + " --est e=" + gt + " --est =" + gt), 2, "'=" + gt + "'");
  expect_error(RunVloc(with_map + " --est e="), 2, "expected NAME=FILE");
  EXPECT_FALSE(FileExists(dir + "/top.png"));
  expect_error(RunVloc("eval plot --map " + map + " --gt " + gt + " --est e=" + gt + " --out " +
                       dir + "/missing/folder/top.png"),
               2, "missing/folder/top.png");
}

// Missing and undecodable images and an impossible keypoint count: one line, naming the file
// or flag, with the input (3) or usage (2) exit code. ORB needs no model files.
TEST(FeaturesCli, BadImagesAndFlagsAreOneLineErrors) {
  const std::string dir = testing::MakeTempDir("features_cli");
  const std::string garbage = testing::WriteTextFile(dir, "garbage.png", "not an image\n");
  const std::string missing = dir + "/missing.png";
  const std::string out = " --out " + dir + "/match.png";

  RunResult run = RunVloc("features match " + missing + " " + garbage + out);
  EXPECT_EQ(run.exit_code, 3);
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(missing + ": image not found"), std::string::npos) << run.err;

  run = RunVloc("features match " + garbage + " " + garbage + out);
  EXPECT_EQ(run.exit_code, 3);
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(garbage + ": cannot decode the image"), std::string::npos) << run.err;

  run = RunVloc("features match " + garbage + " " + garbage + " --max-keypoints 0" + out);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--max-keypoints must be >= 1, got 0"), std::string::npos) << run.err;
  EXPECT_FALSE(FileExists(dir + "/match.png"));
}

// Truncated PNG and JPEG files: OpenCV alone lets libpng print its own line, and decodes half a
// JPEG into a partly grey image with only a libjpeg warning. Both must be one-line input errors.
TEST(FeaturesCli, TruncatedImagesAreOneLineErrors) {
  const std::string dir = testing::MakeTempDir("features_cli_truncated");
  cv::Mat image(96, 128, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  const std::string out = " --out " + dir + "/match.png";
  for (const std::string extension : {".png", ".jpg"}) {
    std::vector<unsigned char> bytes;
    ASSERT_TRUE(cv::imencode(extension, image, bytes));
    const std::string whole = testing::WriteTextFile(dir, "whole" + extension,
                                                     std::string(bytes.begin(), bytes.end()));
    const std::string half = testing::WriteTextFile(
        dir, "half" + extension, std::string(bytes.begin(), bytes.begin() + bytes.size() / 2));
    const RunResult run = RunVloc("features match " + whole + " " + half + out);
    EXPECT_EQ(run.exit_code, 3) << extension;
    EXPECT_EQ(CountLines(run.err), 1) << run.err;
    EXPECT_NE(run.err.find(half + ": truncated"), std::string::npos) << run.err;
  }
  EXPECT_FALSE(FileExists(dir + "/match.png"));
}

}  // namespace
}  // namespace vloc
