// `vloc localize` as a user runs it:
// - every bad input is one line on stderr naming the file or flag, with the README's exit code
//   (2 invalid argument, 3 bad input file), before any frame is tracked;
// - the odometry baseline on a short rendered day sequence (`vloc synth`) writes one pose per frame, the stats JSON and
//   the CSV log, and drifts by millimetres (ATE measured without alignment, in the map's frame);
// - end to end with learned features (skipped without the XFeat model or COLMAP): a map built
//   from the day session localizes the night session from a cold start, hierarchical and
//   learned-every-frame, within error bounds measured on this world.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "vloc/camera/camera.h"
#include "vloc/dataset/sequence.h"
#include "vloc/dataset/vloc_format.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/map/map_io.h"
#include "vloc/map/synthetic_map.h"
#include "vloc/testing/test_data.h"
#include "vloc/util/status.h"
#include "vloc_cli.h"

namespace vloc {
namespace {

using testing::CountLines;
using testing::RunResult;
using testing::RunVloc;
using testing::Slurp;
using testing::TumPoses;

// Exit code `code` and one line on stderr that contains `text`.
void ExpectError(const RunResult& run, int code, const std::string& text) {
  EXPECT_EQ(run.exit_code, code) << run.err;
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(text), std::string::npos) << "expected '" << text << "' in: " << run.err;
}

// `vloc eval ate --align none`: the translation RMSE in metres of `est` against `gt`, NaN (and a
// test failure) when the command fails or prints no RMSE.
double AteNotAligned(const std::string& gt, const std::string& est) {
  const RunResult run = RunVloc("eval ate --gt " + gt + " --est " + est + " --align none");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  std::smatch match;
  const std::regex rmse("ATE translation RMSE: ([0-9.eE+-]+) m");
  if (!std::regex_search(run.out, match, rmse)) {
    ADD_FAILURE() << "no 'ATE translation RMSE: X m' in: " << run.out;
    return std::numeric_limits<double>::quiet_NaN();
  }
  return std::stod(match[1].str());
}

nlohmann::json ReadJson(const std::string& path) {
  return nlohmann::json::parse(Slurp(path), nullptr, /*allow_exceptions=*/false);
}

// A two-frame stereo sequence of uniform 64x48 images, with ground truth or without: every input
// check of the command comes before the first frame is tracked, so it needs no rendered world.
Status WriteUniformStereoSequence(const std::string& dir, bool with_reference_poses = true) {
  VlocSequenceHeader header;
  header.name = "uniform";
  header.sensor = SensorType::kStereo;
  header.camera = Camera::Pinhole(64, 48, 40.0, 40.0, 31.5, 23.5);
  header.baseline_m = 0.12;
  VLOC_ASSIGN_OR_RETURN(VlocSequenceWriter writer, VlocSequenceWriter::Create(dir, header));
  for (size_t i = 0; i < 2; ++i) {
    Frame frame;
    frame.index = i;
    frame.timestamp_s = 0.1 * static_cast<double>(i);
    frame.left = cv::Mat(48, 64, CV_8UC1, cv::Scalar(90));
    frame.right = frame.left.clone();
    VLOC_RETURN_IF_ERROR(writer.AddFrame(frame));
    if (with_reference_poses) {
      VLOC_RETURN_IF_ERROR(writer.AddReferencePose({frame.timestamp_s, Rigid3d()}));
    }
  }
  return writer.Finish();
}

// That sequence and a synthetic map (xfeat features), made once for the suite. (Rendering a
// sequence here instead would cost each test ~5 s under ctest, which runs every test in its own
// process.)
class LocalizeCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::MakeTempDir("localize_cli_inputs");
    sequence_ = dir_ + "/sequence";
    sequence_written_ = WriteUniformStereoSequence(sequence_);
    map_ = dir_ + "/xfeat.vmap";
    map_saved_ = SaveMap(MakeSyntheticMap({}), map_);
  }
  void SetUp() override {
    ASSERT_TRUE(sequence_written_.ok()) << sequence_written_.ToString();
    ASSERT_TRUE(map_saved_.ok()) << map_saved_.ToString();
  }
  // `vloc localize --sequence <sequence> --out <dir>/traj.txt ARGS`.
  static RunResult Localize(const std::string& args) {
    return RunVloc("localize --sequence " + sequence_ + " --out " + dir_ + "/traj.txt " + args);
  }

  inline static std::string dir_, sequence_, map_;
  inline static Status sequence_written_, map_saved_;
};

TEST_F(LocalizeCli, UnknownModeIsAnInvalidArgument) {
  ExpectError(Localize("--map " + map_ + " --mode sideways"), 2,
              "--mode must be hierarchical, handcrafted, learned or odometry, not 'sideways'");
}

TEST_F(LocalizeCli, OdometryWithoutInitialPoseIsAnInvalidArgument) {
  ExpectError(Localize("--mode odometry"), 2, "--mode odometry needs --initial-pose");
}

TEST_F(LocalizeCli, HierarchicalWithoutMapIsAnInvalidArgument) {
  ExpectError(Localize(""), 2, "--mode hierarchical needs --map");
  ExpectError(Localize("--mode hierarchical"), 2, "--mode hierarchical needs --map");
}

TEST_F(LocalizeCli, MissingMapIsABadInputNamingTheFile) {
  ExpectError(Localize("--map " + dir_ + "/none.vmap"), 3, "none.vmap");
}

TEST_F(LocalizeCli, TruncatedMapIsABadInputNamingTheFile) {
  const std::string bytes = Slurp(map_);
  const std::string truncated = dir_ + "/truncated.vmap";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  ExpectError(Localize("--map " + truncated), 3, "truncated.vmap");
}

TEST_F(LocalizeCli, MissingInitialPoseFileIsABadInputNamingTheFile) {
  ExpectError(Localize("--mode odometry --initial-pose " + dir_ + "/no_pose.txt"), 3,
              "no_pose.txt");
  ExpectError(Localize("--map " + map_ + " --initial-pose " + dir_ + "/no_pose.txt"), 3,
              "no_pose.txt");
}

TEST_F(LocalizeCli, HandcraftedModeRefusesAnXfeatMap) {
  ExpectError(Localize("--map " + map_ + " --mode handcrafted"), 2,
              "xfeat.vmap holds xfeat features; --mode handcrafted needs an ORB map");
}

TEST_F(LocalizeCli, MissingSequenceFolderIsABadInputNamingTheFolder) {
  ExpectError(RunVloc("localize --map " + map_ + " --sequence " + dir_ + "/no_such_sequence --out " +
                      dir_ + "/traj.txt"),
              3, "no_such_sequence");
}

TEST_F(LocalizeCli, OutputsUnderARegularFileAreInvalidArgumentsNamingThePath) {
  const std::string file = testing::WriteTextFile(dir_, "regular_file", "not a folder\n");
  const std::string map = " --map " + map_;
  ExpectError(RunVloc("localize --sequence " + sequence_ + map + " --out " + file + "/traj.txt"), 2,
              file + "/traj.txt: cannot be written");
  ExpectError(Localize(map + " --stats " + file + "/stats.json"), 2,
              file + "/stats.json: cannot be written");
  ExpectError(Localize(map + " --log " + file + "/log.csv"), 2,
              file + "/log.csv: cannot be written");
}

// The soak and fault-suite flags: a bad count, a map hole outside the map or backwards, and
// reference poses asked of a sequence that has none are one-line errors before any frame runs,
// and write nothing.
TEST_F(LocalizeCli, BadPassesMapHolesAndGroundTruthOutAreInvalidArguments) {
  const std::string map = "--map " + map_;
  ExpectError(Localize(map + " --passes 0"), 2, "--passes: " + sequence_ + ": passes must be >= 1");
  ExpectError(Localize(map + " --passes -3"), 2, "passes must be >= 1, got -3");
  ExpectError(Localize(map + " --inject map-hole:500-900"), 2,
              "--inject map-hole:500-900: " + map_ + ": keyframes 500-900 are outside the map's");
  ExpectError(Localize(map + " --inject map-hole:9-3"), 2,
              "'map-hole:9-3': the range ends before it starts");
  ExpectError(Localize(map + " --inject map-hole:x-3"), 2, "map-hole:x-3");
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/traj.txt"));

  const std::string no_truth = dir_ + "/no_ground_truth";
  ASSERT_TRUE(WriteUniformStereoSequence(no_truth, /*with_reference_poses=*/false).ok());
  const std::string played = dir_ + "/played_gt.txt";
  ExpectError(RunVloc("localize --sequence " + no_truth + " " + map + " --out " + dir_ +
                      "/traj.txt --groundtruth-out " + played),
              2, no_truth + ": --groundtruth-out, but the sequence has no ground-truth poses");
  EXPECT_FALSE(std::filesystem::exists(played));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/traj.txt"));
}

// A rendered 12-frame stereo day sequence of the synthetic garage, made once for the suite.
class LocalizeCliOdometry : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::MakeTempDir("localize_cli_odometry");
    synth_ = RunVloc("synth --out " + dir_ + "/synth --preset small --frames 12 --sessions day");
    day_ = dir_ + "/synth/day";
  }
  void SetUp() override { ASSERT_EQ(synth_.exit_code, 0) << synth_.err; }

  inline static std::string dir_, day_;
  inline static RunResult synth_;
};

TEST_F(LocalizeCliOdometry, OdometryFromFirstGroundTruthWritesTrajectoryStatsAndLog) {
  const std::string out = dir_ + "/odometry.txt";
  const std::string stats = dir_ + "/odometry.json";
  const std::string log = dir_ + "/odometry.csv";
  const RunResult run = RunVloc("localize --mode odometry --initial-pose first-groundtruth --sequence " +
                                day_ + " --out " + out + " --stats " + stats + " --log " + log);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(TumPoses(out), 12);

  const nlohmann::json json = ReadJson(stats);
  ASSERT_TRUE(json.is_object()) << Slurp(stats);
  for (const char* key : {"mode", "frames", "localized_frames", "fps", "relocalizations",
                          "keyframes_aligned", "associations_rejected", "aligner_ms"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  EXPECT_EQ(json.value("mode", ""), "odometry");
  EXPECT_EQ(json.value("frames", -1), 12);
  EXPECT_EQ(json.value("localized_frames", -1), 12);
  EXPECT_GT(json.value("fps", 0.0), 0.0);
  EXPECT_EQ(json.value("relocalizations", -1), 0);
  ASSERT_TRUE(json.contains("tracking_ms")) << json.dump();
  EXPECT_TRUE(json["tracking_ms"].contains("median")) << json.dump();
  EXPECT_TRUE(json["tracking_ms"].contains("p99")) << json.dump();

  const std::string csv = Slurp(log);
  EXPECT_EQ(csv.rfind("kind,index,timestamp_s,state,", 0), 0u) << csv;
  EXPECT_EQ(CountLines(csv), 1 + 12) << csv;
  int frame_rows = 0;
  for (size_t at = csv.find("\nframe,"); at != std::string::npos; at = csv.find("\nframe,", at + 1)) {
    ++frame_rows;
  }
  EXPECT_EQ(frame_rows, 12) << csv;

  // Measured 0.006 m: 1.1 s of stereo odometry from the true first pose drifts by millimetres.
  EXPECT_LT(AteNotAligned(day_ + "/groundtruth.txt", out), 0.03);
}

// An unreadable frame and a timestamp that goes back, injected: the run completes, the
// unreadable frame is a lost frame of the odometry (which places every frame from its pose on)
// and the out-of-order one has no pose; both are counted and logged with their reason.
TEST_F(LocalizeCliOdometry, InjectedBadFramesAreCountedAndTheRunCompletes) {
  const std::string out = dir_ + "/injected.txt";
  const std::string stats = dir_ + "/injected.json";
  const std::string log = dir_ + "/injected.csv";
  const RunResult run = RunVloc("localize --mode odometry --initial-pose first-groundtruth "
                                "--single-thread --inject unreadable:5,time-back:8 --sequence " +
                                day_ + " --out " + out + " --stats " + stats + " --log " + log);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("frame 5: " + day_ + "/left/000005.png: cannot decode the image "
                         "(injected); a lost frame"),
            std::string::npos)
      << run.err;
  EXPECT_EQ(TumPoses(out), 11);
  const nlohmann::json json = ReadJson(stats);
  ASSERT_TRUE(json.is_object()) << Slurp(stats);
  EXPECT_EQ(json.value("completed", false), true);
  EXPECT_EQ(json.value("unreadable_frames", -1), 1);
  EXPECT_EQ(json.value("out_of_order_frames", -1), 1);
  EXPECT_EQ(json.value("frames", -1), 12);
  const std::string csv = Slurp(log);
  EXPECT_NE(csv.find("frame,5,0.500000,lost,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("frame,8,-0.200000,out_of_order,"), std::string::npos) << csv;
}

// Three frames dropped (their images never arrive): the odometry predicts over the gap in time
// and tracks on. Measured ATE 0.012 m; predicted one frame ahead instead, every frame after the
// gap was 1.4 m off (tracked, on the garage's repeated structure, one frame's motion behind).
TEST_F(LocalizeCliOdometry, DroppedFramesArePredictedOverTheGap) {
  const std::string out = dir_ + "/dropped.txt";
  const std::string stats = dir_ + "/dropped.json";
  const RunResult run = RunVloc("localize --mode odometry --initial-pose first-groundtruth "
                                "--single-thread --inject drop:5-7 --sequence " + day_ +
                                " --out " + out + " --stats " + stats);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(TumPoses(out), 9);
  EXPECT_LT(AteNotAligned(day_ + "/groundtruth.txt", out), 0.05);
  const nlohmann::json json = ReadJson(stats);
  ASSERT_TRUE(json.contains("fault_recovery")) << json.dump();
  EXPECT_EQ(json["fault_recovery"].value("losses", -1), 1);
  EXPECT_EQ(json["fault_recovery"].value("recovered", -1), 1);
}

// `vloc localize --map MAP --sequence NIGHT ARGS` with --stats: exit 0, at least `min_localized`
// of the frames localized, ATE without alignment below `max_ate_m`. Returns the stats.
nlohmann::json ExpectLocalizedAtNight(const std::string& dir, const std::string& args,
                                      double max_ate_m, double min_localized = 0.8) {
  const std::string night = dir + "/synth/night";
  const std::string out = dir + "/traj.txt";
  const std::string stats = dir + "/stats.json";
  const RunResult run = RunVloc("localize --map " + dir + "/day.vmap --sequence " + night +
                                " --out " + out + " --stats " + stats + " " + args);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  if (run.exit_code != 0) return nlohmann::json();
  const nlohmann::json json = ReadJson(stats);
  EXPECT_TRUE(json.is_object()) << Slurp(stats);
  if (!json.is_object()) return json;
  const int frames = json.value("frames", -1);
  EXPECT_EQ(frames, 40);
  EXPECT_GE(json.value("localized_frames", 0), min_localized * frames) << run.out;
  EXPECT_EQ(json.value("localized_frames", -1), TumPoses(out));
  EXPECT_LT(AteNotAligned(night + "/groundtruth.txt", out), max_ate_m) << run.out;
  return json;
}

TEST(LocalizeCliEndToEnd, NightInADayMapFromAColdStartHierarchicalAndLearned) {
  VLOC_MODEL_OR_SKIP(model, "xfeat.onnx");
  const std::string model_dir = " --model-dir " + std::filesystem::path(model).parent_path().string();
  const std::string dir = testing::MakeTempDir("localize_cli_end_to_end");
  const RunResult synth =
      RunVloc("synth --out " + dir + "/synth --preset small --frames 40 --sessions day,night");
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  // The default triangulator is COLMAP's; the built-in one keeps too few points on this world
  // for the night to localize at all.
  const RunResult build = RunVloc("map build --sequence " + dir + "/synth/day --out " + dir +
                                  "/day.vmap" + model_dir);
  if (build.exit_code != 0 && build.err.find("colmap") != std::string::npos) {
    GTEST_SKIP() << "vloc map build needs COLMAP (colmap point_triangulator on PATH): " << build.err;
  }
  ASSERT_EQ(build.exit_code, 0) << build.err;
  // The map's density, a regression bound a little below today's: measured 327 keypoints per
  // keyframe with a map point (13092 observations, 40 keyframes, 3.9 views per point).
  const RunResult info = RunVloc("map info --json " + dir + "/day.vmap");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const nlohmann::json map_info = nlohmann::json::parse(info.out, nullptr, false);
  ASSERT_TRUE(map_info.is_object()) << info.out;
  ASSERT_EQ(map_info.value("keyframes", 0), 40) << info.out;
  EXPECT_GE(map_info.value("observations", 0) / 40.0, 280.0) << info.out;

  {
    SCOPED_TRACE("hierarchical");
    // Measured: 38 of 40 frames, the first after 0.2 s, one relocalization, ATE 0.079 m.
    const nlohmann::json stats =
        ExpectLocalizedAtNight(dir, "--single-thread" + model_dir, /*max_ate_m=*/0.16);
    const double first_localized_s = stats.value("first_localized_s", -1.0);
    EXPECT_GE(first_localized_s, 0.0);
    EXPECT_LE(first_localized_s, 3.0);
    EXPECT_GE(stats.value("relocalizations", 0), 1);
  }
  {
    SCOPED_TRACE("hierarchical through faults");
    // The fault suite in CI: black frames, an unreadable one, two dropped and a hole in the map
    // (a quarter of its keyframes, and their points, deleted). Measured: every loss recovered
    // at once (within 0.5 m and 5 degrees), 32 of 40 frames localized, ATE 0.127 m.
    const nlohmann::json stats = ExpectLocalizedAtNight(
        dir, "--single-thread --inject black:8-10,unreadable:30,drop:34-35,map-hole:14-23" + model_dir,
        /*max_ate_m=*/0.2, /*min_localized=*/0.75);
    ASSERT_TRUE(stats.contains("fault_recovery")) << stats.dump();
    EXPECT_EQ(stats["fault_recovery"].value("losses", -1), 3);
    EXPECT_EQ(stats["fault_recovery"].value("recovered", -1), 3) << stats["fault_recovery"].dump();
    EXPECT_EQ(stats.value("completed", false), true);
  }
  {
    SCOPED_TRACE("learned");
    // Measured: 40 of 40 frames, ATE 0.030 m.
    ExpectLocalizedAtNight(dir, "--mode learned --single-thread" + model_dir, /*max_ate_m=*/0.07);
  }
}

}  // namespace
}  // namespace vloc
