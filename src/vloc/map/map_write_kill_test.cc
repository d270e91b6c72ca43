// SIGKILL of a process that is writing a map (issue 16): whenever the writer dies, the map's path
// holds the old map or a complete new one, never a broken file that loads.
//
// A forked child saves two different maps A and B alternately to one path through SaveMap; the
// parent kills it, then loads the path with LoadMap. Half the kills come after a pseudo-random
// delay spread over three write durations; the other half as soon as the writer's temporary
// appears, so that some kills land mid-write however fast or slow the machine is. The child
// reports each completed save on a pipe, so the parent knows which maps the path may hold.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "vloc/map/map_io.h"
#include "vloc/map/synthetic_map.h"
#include "vloc/testing/test_data.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

using Clock = std::chrono::steady_clock;

// FNV-1a over what identifies a map and is stored exactly: counts, ids, names, keypoint
// positions, point positions, observation counts, descriptors. (Poses are stored as
// quaternions, so they come back to within rounding only.)
class Fingerprint {
 public:
  explicit Fingerprint(const PriorMap& map) {
    Add(map.keyframes().size());
    Add(map.points().size());
    for (const MapKeyframe& keyframe : map.keyframes()) {
      Add(keyframe.id.value);
      Add(keyframe.keypoints.size());
      AddBytes(keyframe.name.data(), keyframe.name.size());
      for (const Keypoint& keypoint : keyframe.keypoints) {
        Add(keypoint.x);
        Add(keypoint.y);
      }
    }
    for (const MapPoint& point : map.points()) {
      Add(point.id.value);
      AddBytes(point.position_in_map.data(), sizeof(double) * 3);
      Add(point.observations.size());
    }
    const cv::Mat& descriptors = map.descriptors();
    for (int row = 0; row < descriptors.rows; ++row) {
      AddBytes(descriptors.ptr(row), descriptors.cols * descriptors.elemSize());
    }
  }
  bool operator==(const Fingerprint& other) const { return hash_ == other.hash_; }

 private:
  template <typename T>
  void Add(T value) {
    AddBytes(&value, sizeof(value));
  }
  void AddBytes(const void* data, size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) hash_ = (hash_ ^ bytes[i]) * 1099511628211ULL;
  }
  uint64_t hash_ = 14695981039346656037ULL;
};

// Forks a child that saves maps[0], maps[1], maps[0], ... to `path`, `saves` times (0: until
// killed), writing the index of each map saved completely to a pipe whose read end goes to
// `report_fd`. The child exits 0 when done and 2 on a failed save; it uses no gtest.
pid_t StartWriter(const PriorMap* maps, const std::string& path, const MapWriteOptions& options,
                  int saves, int* report_fd) {
  int report[2];
  if (pipe(report) != 0) return -1;
  const pid_t child = fork();
  if (child != 0) {
    close(report[1]);
    *report_fd = report[0];
    return child;
  }
  close(report[0]);
  unsigned char index = 0;
  for (int done = 0; saves == 0 || done < saves; ++done, index ^= 1) {
    if (!SaveMap(maps[index], path, options).ok()) _exit(2);
    if (write(report[1], &index, 1) != 1) _exit(3);
  }
  _exit(0);
}

// The indices the writer reported, read until it has died and the pipe is closed.
std::vector<unsigned char> ReadReports(int report_fd) {
  std::vector<unsigned char> saved;
  unsigned char byte = 0;
  while (read(report_fd, &byte, 1) == 1) saved.push_back(byte);
  close(report_fd);
  return saved;
}

// Files in `dir` whose names start with "." and end with ".tmp": temporaries of killed writers.
std::vector<std::string> Temporaries(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 4 && name[0] == '.' && name.compare(name.size() - 4, 4, ".tmp") == 0) {
      found.push_back(entry.path().string());
    }
  }
  return found;
}

// Waits until a temporary appears in `dir` (true) or `timeout_s` passes (false).
bool AwaitTemporary(const std::string& dir, double timeout_s) {
  const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                        std::chrono::duration<double>(timeout_s));
  while (Clock::now() < deadline) {
    if (!Temporaries(dir).empty()) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return false;
}

TEST(MapWriteKill, SigkillMidWriteLeavesTheOldMapOrACompleteNewOne) {
  // Tens of thousands of points: a file of about 3 MB that takes tens of milliseconds to save.
  SyntheticMapOptions options_a;
  options_a.num_keyframes = 80;
  options_a.points_per_keyframe = 250;
  options_a.keypoints_per_keyframe = 600;
  options_a.descriptor_dim = 32;
  options_a.seed = 11;
  SyntheticMapOptions options_b = options_a;
  options_b.points_per_keyframe = 200;
  options_b.seed = 12;
  const PriorMap maps[2] = {MakeSyntheticMap(options_a), MakeSyntheticMap(options_b)};
  // What a complete save loads as (float16 descriptors are rounded once, then stay exact).
  std::vector<Fingerprint> expected;
  for (const PriorMap& map : maps) {
    const auto reloaded = DeserializeMap(SerializeMap(map));
    ASSERT_TRUE(reloaded.ok()) << reloaded.status().ToString();
    expected.emplace_back(*reloaded);
  }
  ASSERT_FALSE(expected[0] == expected[1]);
  const MapWriteOptions write_options;

  const std::string root = testing::MakeTempDir("map_write_kill");
  // One save's duration in a forked writer (fork, serialization, write, fsync, rename), the
  // median of three: the span the kill times are spread over.
  std::vector<double> durations_s;
  for (int i = 0; i < 3; ++i) {
    const Clock::time_point start = Clock::now();
    int report_fd = -1;
    const pid_t child = StartWriter(maps, root + "/timing.vmap", write_options, 1, &report_fd);
    ASSERT_GT(child, 0);
    int wait_status = 0;
    ASSERT_EQ(waitpid(child, &wait_status, 0), child);
    durations_s.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    ASSERT_TRUE(WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0) << wait_status;
    ASSERT_EQ(ReadReports(report_fd).size(), 1u);
  }
  std::sort(durations_s.begin(), durations_s.end());
  const double write_s = durations_s[1];
  const auto loaded_once = LoadMap(root + "/timing.vmap");
  ASSERT_TRUE(loaded_once.ok()) << loaded_once.status().ToString();
  ASSERT_TRUE(Fingerprint(*loaded_once) == expected[0]);

  constexpr int kRounds = 40;
  std::mt19937 random(16);
  std::uniform_real_distribution<double> kill_after(0.0, 3.0 * write_s);
  int mid_write = 0;
  int targeted_mid_write = 0;
  int before_first_save = 0;
  int saves_total = 0;
  for (int round = 0; round < kRounds; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    const std::string dir = root + "/round" + std::to_string(round);
    std::filesystem::create_directory(dir);
    const std::string path = dir + "/map.vmap";
    // Odd rounds start from an old map B at the path, even rounds from none.
    const bool has_old = round % 2 == 1;
    if (has_old) {
      ASSERT_TRUE(SaveMap(maps[1], path, write_options).ok());
    }

    // Rounds 0-1 of every 4 kill at a random time, rounds 2-3 when the temporary appears.
    const bool targeted = round % 4 >= 2;
    const double delay_s = kill_after(random);
    int report_fd = -1;
    const pid_t child = StartWriter(maps, path, write_options, 0, &report_fd);
    ASSERT_GT(child, 0);
    if (targeted) {
      EXPECT_TRUE(AwaitTemporary(dir, 50.0 * write_s + 5.0)) << "the writer wrote no temporary";
    } else {
      std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    }
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int wait_status = 0;
    ASSERT_EQ(waitpid(child, &wait_status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(wait_status) && WTERMSIG(wait_status) == SIGKILL)
        << "the writer ended by itself (status " << wait_status << "): a save failed";
    const std::vector<unsigned char> saved = ReadReports(report_fd);
    saves_total += static_cast<int>(saved.size());

    // The path may hold the last map saved completely, or the next one when the kill came between
    // its rename and its report; before any save completed, the old map (or nothing) or map A.
    const int next = saved.empty() ? 0 : saved.back() ^ 1;
    if (!FileExists(path)) {
      EXPECT_TRUE(saved.empty() && !has_old)
          << "the map vanished after " << saved.size() << " saves";
    } else {
      const auto loaded = LoadMap(path);
      ASSERT_TRUE(loaded.ok()) << "after a kill " << delay_s * 1e3
                               << " ms in: " << loaded.status().ToString();
      const Fingerprint found(*loaded);
      const bool is_last =
          saved.empty() ? (has_old && found == expected[1]) : found == expected[saved.back()];
      EXPECT_TRUE(is_last || found == expected[next])
          << "the loaded map is neither the last saved nor the next (" << saved.size() << " saves, "
          << loaded->points().size() << " points)";
    }
    if (saved.empty()) ++before_first_save;

    // A killed writer leaves at most its own hidden temporary; loading it, if it loads at all,
    // gives a complete map (killed between close and rename), never a broken one.
    const std::vector<std::string> temporaries = Temporaries(dir);
    EXPECT_LE(temporaries.size(), 1u);
    for (const std::string& temporary : temporaries) {
      EXPECT_EQ(std::filesystem::path(temporary).filename().string().rfind(".map.vmap.", 0), 0u)
          << temporary;
      const auto partial = LoadMap(temporary);
      if (partial.ok()) {
        const Fingerprint found(*partial);
        EXPECT_TRUE(found == expected[0] || found == expected[1]) << temporary;
      }
    }
    if (!temporaries.empty()) ++(targeted ? targeted_mid_write : mid_write);
    std::filesystem::remove_all(dir);
  }
  const Clock::time_point serialize_start = Clock::now();
  const size_t bytes = SerializeMap(maps[0], write_options).size();
  const double serialize_s = std::chrono::duration<double>(Clock::now() - serialize_start).count();
  std::printf(
      "[ measured ] one save %.1f ms (%.1f MB, %.1f ms of it serializing); %d kills at random "
      "over 0-%.0f ms: %d mid-write (a temporary left); %d kills when the temporary appeared: %d "
      "mid-write; %d before the first save completed, %d saves completed\n",
      write_s * 1e3, static_cast<double>(bytes) / 1e6, serialize_s * 1e3, kRounds / 2,
      3 * write_s * 1e3, mid_write, kRounds / 2, targeted_mid_write, before_first_save,
      saves_total);
  // A kill right after the temporary appeared lands mid-write unless the writer finished that
  // save in the moment between (measured here: every one of them lands). At least half must, or
  // this test would not test what it claims to.
  EXPECT_GE(targeted_mid_write, kRounds / 4);
}

}  // namespace
}  // namespace vloc
