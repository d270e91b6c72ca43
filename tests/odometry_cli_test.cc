// `vloc odometry` when frames go wrong (issue 16, "Reliability"), on a 30-frame stereo day
// sequence of the small synthetic world rendered once (RenderedDay):
// - a truncated image, a missing right image and a repeated timestamp in the recording: warnings
//   naming the files, lost frames with a pose (the skipped one without), the run completes;
// - every --inject fault: exit 0, the frames in the output, the fault in the stats, and tracking
//   back after it;
// - a run that ends early (Ctrl-C, SIGTERM, a fatal error) still writes the frames before it,
//   "completed": false, with 128 + the signal or the error's exit code;
// - outputs that cannot be written and a bad --inject: one line, before any work.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vloc/testing/test_data.h"
#include "vloc_cli.h"

namespace vloc {
namespace {

using testing::CountLines;
using testing::RunResult;
using testing::RunVloc;
using testing::Slurp;
using testing::TumPoses;

constexpr int kFrames = 30;

// The --log rows after the header, split at commas (the last field, reason, may be empty).
std::vector<std::vector<std::string>> LogRows(const std::string& path) {
  std::istringstream text(Slurp(path));
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(text, line);
  while (std::getline(text, line)) {
    std::vector<std::string> fields;
    std::stringstream stream(line);
    for (std::string field; std::getline(stream, field, ',');) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

bool Tracked(const std::string& state) {
  return state == "tracking" || state == "recovered" || state == "new_map";
}

class OdometryCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::MakeTempDir("odometry_cli");
    day_ = RenderedDay();
  }
  // The rendered day sequence, shared by the suite's processes (ctest runs each test in its
  // own): rendered once into a folder named by the binary's time stamp, renamed into place (a
  // process that loses the race uses the winner's), older renderings removed.
  static std::string RenderedDay() {
    namespace fs = std::filesystem;
    const std::string prefix = "vloc_odometry_cli_world_";
    const std::string stamp =
        std::to_string(fs::last_write_time(VLOC_BINARY).time_since_epoch().count());
    const fs::path shared = fs::temp_directory_path() / (prefix + stamp);
    if (!fs::exists(shared / "day" / "sequence.yaml")) {
      const std::string scratch = testing::MakeTempDir("odometry_cli_render");
      synth_ = RunVloc("synth --out " + scratch + "/synth --preset small --frames " +
                       std::to_string(kFrames) + " --sessions day");
      if (synth_.exit_code != 0) return "";
      std::error_code error;
      fs::rename(scratch + "/synth", shared, error);
      for (const fs::directory_entry& entry : fs::directory_iterator(fs::temp_directory_path())) {
        const std::string name = entry.path().filename().string();
        if (name.rfind(prefix, 0) == 0 && entry.path() != shared) fs::remove_all(entry.path(), error);
      }
    }
    synth_.exit_code = 0;
    return (shared / "day").string();
  }
  void SetUp() override { ASSERT_EQ(synth_.exit_code, 0) << synth_.err; }

  struct Run {
    RunResult result;
    nlohmann::json stats;
    std::string out, log;
  };
  // `vloc odometry --sequence SEQUENCE --single-thread` with --out, --stats and --log in a
  // folder of its own, and ARGS.
  static Run Odometry(const std::string& name, const std::string& args,
                      const std::string& sequence = day_) {
    Run run;
    const std::string out_dir = testing::MakeTempDir("odometry_cli_" + name);
    run.out = out_dir + "/traj.txt";
    run.log = out_dir + "/log.csv";
    const std::string stats = out_dir + "/stats.json";
    run.result = RunVloc("odometry --single-thread --sequence " + sequence + " --out " + run.out +
                         " --stats " + stats + " --log " + run.log + " " + args);
    run.stats = nlohmann::json::parse(Slurp(stats), nullptr, /*allow_exceptions=*/false);
    return run;
  }

  inline static std::string dir_, day_;
  inline static RunResult synth_;
};

TEST_F(OdometryCli, BadFilesAreLostFramesAndARepeatedTimestampIsSkipped) {
  const std::string bad = dir_ + "/bad";
  std::filesystem::remove_all(bad);
  std::filesystem::copy(day_, bad, std::filesystem::copy_options::recursive);
  const std::string truncated = bad + "/left/000010.png";
  const std::string bytes = Slurp(truncated);
  std::ofstream(truncated, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  std::filesystem::remove(bad + "/right/000015.png");
  // Frame 20 at frame 19's time.
  std::istringstream frames(Slurp(bad + "/frames.txt"));
  std::string text, line, previous_time;
  for (int row = -1; std::getline(frames, line); ++row) {
    if (row == 20) line = previous_time + line.substr(line.find(' '));
    previous_time = line.substr(0, line.find(' '));
    text += line + "\n";
  }
  std::ofstream(bad + "/frames.txt", std::ios::trunc) << text;

  const Run run = Odometry("bad_files", "", bad);
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  EXPECT_NE(run.result.err.find("frame 10: " + truncated + ": truncated PNG"), std::string::npos)
      << run.result.err;
  EXPECT_NE(run.result.err.find("right/000015.png: image not found"), std::string::npos)
      << run.result.err;
  EXPECT_NE(run.result.err.find("frame 20: timestamp 1.900000 s is not after the previous "
                                "frame's 1.900000 s; skipped"),
            std::string::npos)
      << run.result.err;
  EXPECT_EQ(TumPoses(run.out), kFrames - 1) << "the unreadable frames keep a pose";
  ASSERT_TRUE(run.stats.is_object());
  EXPECT_EQ(run.stats.value("completed", false), true);
  EXPECT_EQ(run.stats.value("unreadable_frames", -1), 2);
  EXPECT_EQ(run.stats.value("out_of_order_frames", -1), 1);
  EXPECT_GE(run.stats.value("lost_frames", -1), 2);
  const auto rows = LogRows(run.log);
  ASSERT_EQ(rows.size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(rows[10][2], "lost");
  EXPECT_NE(rows[10].back().find("truncated PNG"), std::string::npos) << rows[10].back();
  EXPECT_EQ(rows[15][2], "lost");
  EXPECT_EQ(rows[20][2], "out_of_order");
  for (size_t i = 21; i < rows.size(); ++i) EXPECT_TRUE(Tracked(rows[i][2])) << "frame " << i;
}

struct FaultCase {
  const char* inject;
  const char* key;         // in the stats' "injected"
  int frames_touched;
  int frames_not_output;   // dropped or skipped
  size_t last_faulty;      // tracking is back after this frame
};

class OdometryCliFault : public OdometryCli, public ::testing::WithParamInterface<FaultCase> {};

TEST_P(OdometryCliFault, RunCompletesTheFaultIsCountedAndTrackingRecovers) {
  const FaultCase& c = GetParam();
  std::string name = c.key;
  const Run run = Odometry(name, std::string("--inject ") + c.inject);
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  EXPECT_NE(run.result.err.find(std::string("injected ") + c.key), std::string::npos)
      << run.result.err;
  EXPECT_EQ(TumPoses(run.out), kFrames - c.frames_not_output);
  ASSERT_TRUE(run.stats.is_object());
  EXPECT_EQ(run.stats.value("completed", false), true);
  ASSERT_TRUE(run.stats.contains("injected")) << run.stats.dump();
  EXPECT_EQ(run.stats["injected"].value(c.key, -1), c.frames_touched) << run.stats.dump();
  const auto rows = LogRows(run.log);
  ASSERT_EQ(rows.size(), static_cast<size_t>(kFrames));
  // Tracked again within three frames of the fault, and to the end.
  for (size_t i = c.last_faulty + 4; i < rows.size(); ++i) {
    EXPECT_TRUE(Tracked(rows[i][2])) << "frame " << i << ": " << rows[i][2];
  }
}

INSTANTIATE_TEST_SUITE_P(
    Faults, OdometryCliFault,
    ::testing::Values(FaultCase{"black:8-10", "black", 3, 0, 10},
                      FaultCase{"overexposed:8-10", "overexposed", 3, 0, 10},
                      FaultCase{"frozen:8-10", "frozen", 3, 0, 10},
                      FaultCase{"drop:8-12", "drop", 5, 5, 12},
                      FaultCase{"unreadable:8", "unreadable", 1, 0, 8},
                      FaultCase{"missing:8-9", "missing", 2, 0, 9},
                      FaultCase{"missing-right:8", "missing-right", 1, 0, 8},
                      FaultCase{"time-jump:8=2", "time-jump", 1, 0, 8},
                      FaultCase{"time-back:8=0.5", "time-back", 1, 1, 8}),
    [](const ::testing::TestParamInfo<FaultCase>& info) {
      std::string name = info.param.key;
      for (char& c : name) {
        if (c == '-') c = '_';
      }
      return name;
    });

TEST_F(OdometryCli, CtrlCWritesTheFramesSoFarAndExits130) {
  const Run run = Odometry("interrupt", "--inject interrupt:10");
  EXPECT_EQ(run.result.exit_code, 130) << run.result.err;
  EXPECT_NE(run.result.err.find("interrupted by SIGINT after 11 of 30 frames"), std::string::npos)
      << run.result.err;
  EXPECT_EQ(TumPoses(run.out), 11);
  ASSERT_TRUE(run.stats.is_object());
  EXPECT_EQ(run.stats.value("completed", true), false);
  EXPECT_NE(run.stats.value("stop_reason", "").find("SIGINT"), std::string::npos);
  EXPECT_EQ(run.stats.value("frames", -1), 11);
  EXPECT_EQ(LogRows(run.log).size(), 11U);
}

TEST_F(OdometryCli, AFatalErrorWritesTheFramesSoFarWithItsExitCode) {
  const Run run = Odometry("fatal", "--inject fatal:10");
  EXPECT_EQ(run.result.exit_code, 4) << run.result.err;
  EXPECT_NE(run.result.err.find("frame 10: injected fatal error"), std::string::npos)
      << run.result.err;
  EXPECT_EQ(TumPoses(run.out), 10);
  ASSERT_TRUE(run.stats.is_object());
  EXPECT_EQ(run.stats.value("completed", true), false);
  EXPECT_NE(run.stats.value("stop_reason", "").find("injected fatal error"), std::string::npos);
}

// A real SIGTERM from outside, while the run waits at a 60 s jump of its timestamps in real time
// (frame 5's): the frame it waited for is still processed, then the run stops.
TEST_F(OdometryCli, SigtermDuringARealtimeWaitWritesTheFramesSoFarAndExits143) {
  const std::string out_dir = testing::MakeTempDir("odometry_cli_sigterm");
  const std::string stats = out_dir + "/stats.json";
  const std::string command = std::string(VLOC_BINARY) +
                              " odometry --single-thread --realtime --inject time-jump:5=60 "
                              "--sequence " + day_ + " --out " + out_dir + "/traj.txt --stats " +
                              stats + " 2>" + out_dir + "/err & pid=$!; " +
                              // SIGTERM once frame 5 waits for its timestamp (however slow the
                              // build: the sanitizers' take seconds for the five frames before).
                              "for i in $(seq 1200); do grep -q \"injected time-jump\" " +
                              out_dir + "/err && break; sleep 0.1; done; sleep 0.5; " +
                              "kill -TERM $pid; wait $pid; echo $? >" + out_dir + "/code";
  ASSERT_EQ(std::system(("sh -c '" + command + "'").c_str()), 0);
  EXPECT_EQ(Slurp(out_dir + "/code"), "143\n") << Slurp(out_dir + "/err");
  EXPECT_EQ(TumPoses(out_dir + "/traj.txt"), 6);
  const nlohmann::json json = nlohmann::json::parse(Slurp(stats), nullptr, false);
  ASSERT_TRUE(json.is_object()) << Slurp(out_dir + "/err");
  EXPECT_EQ(json.value("completed", true), false);
  EXPECT_NE(json.value("stop_reason", "").find("SIGTERM"), std::string::npos);
}

TEST_F(OdometryCli, UnwritableOutputsAndABadInjectAreOneLineBeforeAnyWork) {
  const std::string file = testing::WriteTextFile(dir_, "regular_file", "not a folder\n");
  const std::string base = "odometry --sequence " + day_;
  const std::string out = " --out " + dir_ + "/traj.txt";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {base + " --out " + file + "/traj.txt", file + "/traj.txt: cannot be written"},
      {base + out + " --stats " + file + "/stats.json", file + "/stats.json: cannot be written"},
      {base + out + " --log " + file + "/log.csv", file + "/log.csv: cannot be written"},
      {base + out + " --keyframes " + file + "/kf.txt", file + "/kf.txt: cannot be written"},
      {base + out + " --inject purple:3", "--inject: 'purple:3': unknown fault"},
  };
  for (const auto& [args, message] : cases) {
    const RunResult run = RunVloc(args);
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.err;
    EXPECT_EQ(CountLines(run.err), 1) << run.err;
    EXPECT_NE(run.err.find(message), std::string::npos) << run.err;
  }
}

}  // namespace
}  // namespace vloc
