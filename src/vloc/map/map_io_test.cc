#include "vloc/map/map_io.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "vloc/map/synthetic_map.h"
#include "vloc/testing/test_data.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

void ExpectSameMap(const PriorMap& a, const PriorMap& b, double descriptor_tolerance) {
  ASSERT_EQ(a.keyframes().size(), b.keyframes().size());
  ASSERT_EQ(a.points().size(), b.points().size());
  EXPECT_EQ(a.metadata().feature_model, b.metadata().feature_model);
  EXPECT_EQ(a.metadata().descriptor_dim, b.metadata().descriptor_dim);
  EXPECT_EQ(a.metadata().build_options, b.metadata().build_options);
  ASSERT_EQ(a.metadata().cameras.size(), b.metadata().cameras.size());
  EXPECT_EQ(a.metadata().cameras[0].params(), b.metadata().cameras[0].params());
  for (size_t i = 0; i < a.keyframes().size(); ++i) {
    const MapKeyframe& ka = a.keyframes()[i];
    const MapKeyframe& kb = b.keyframes()[i];
    EXPECT_EQ(ka.id, kb.id);
    EXPECT_EQ(ka.name, kb.name);
    EXPECT_DOUBLE_EQ(ka.timestamp_s, kb.timestamp_s);
    EXPECT_LT((ka.cam_from_map.ToMatrix() - kb.cam_from_map.ToMatrix()).norm(), 1e-12);
    ASSERT_EQ(ka.keypoints.size(), kb.keypoints.size());
    for (size_t k = 0; k < ka.keypoints.size(); ++k) {
      EXPECT_EQ(ka.keypoints[k].x, kb.keypoints[k].x);
      EXPECT_EQ(ka.point_ids[k], kb.point_ids[k]);
    }
    ASSERT_EQ(ka.global_descriptor.size(), kb.global_descriptor.size());
  }
  for (size_t i = 0; i < a.points().size(); ++i) {
    const MapPoint& pa = a.points()[i];
    const MapPoint& pb = b.points()[i];
    EXPECT_EQ(pa.id, pb.id);
    EXPECT_EQ(pa.position_in_map, pb.position_in_map);
    EXPECT_EQ(pa.observations.size(), pb.observations.size());
    EXPECT_FLOAT_EQ(pa.min_distance_m, pb.min_distance_m);
  }
  EXPECT_LE(cv::norm(a.descriptors(), b.descriptors(), cv::NORM_INF), descriptor_tolerance);
}

TEST(MapIo, RoundTripFloat32IsExact) {
  const PriorMap map = MakeSyntheticMap({});
  MapWriteOptions options;
  options.float16_descriptors = false;
  const auto loaded = DeserializeMap(SerializeMap(map, options));
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ExpectSameMap(map, *loaded, 0.0);
}

TEST(MapIo, RoundTripFloat16ThroughAFile) {
  const PriorMap map = MakeSyntheticMap({});
  const std::string dir = testing::MakeTempDir("map_io");
  const std::string path = dir + "/map.vmap";
  ASSERT_TRUE(SaveMap(map, path).ok());
  // The folder holds the map alone: no temporary of the atomic write is left behind.
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  EXPECT_EQ(names, std::vector<std::string>{"map.vmap"});
  const auto loaded = LoadMap(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ExpectSameMap(map, *loaded, 1e-3);  // float16 keeps 11 significant bits
  // float16 halves the descriptor bytes.
  MapWriteOptions f32;
  f32.float16_descriptors = false;
  EXPECT_LT(SerializeMap(map).size(), SerializeMap(map, f32).size());
}

TEST(MapIo, RejectsEmptyForeignAndMissingFiles) {
  const std::string dir = testing::MakeTempDir("map_bad");
  const auto empty = LoadMap(testing::WriteTextFile(dir, "empty.vmap", ""));
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("empty.vmap: empty file"), std::string::npos);
  const auto foreign = LoadMap(testing::WriteTextFile(dir, "text.vmap", "# not a map\n1 2 3\n"));
  ASSERT_FALSE(foreign.ok());
  EXPECT_NE(foreign.status().message().find("bad magic"), std::string::npos);
  EXPECT_EQ(LoadMap(dir + "/absent.vmap").status().code(), StatusCode::kNotFound);
}

TEST(MapIo, RejectsOtherMajorVersion) {
  std::string bytes = SerializeMap(MakeSyntheticMap({}));
  bytes[8] = static_cast<char>(kMapFormatMajor + 1);
  const auto loaded = DeserializeMap(bytes, "future.vmap");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(loaded.status().message().find("version 2." + std::to_string(kMapFormatMinor) +
                                           " is not supported"),
            std::string::npos)
      << loaded.status().message();
}

TEST(MapIo, EveryTruncationIsRejected) {
  SyntheticMapOptions small;
  small.num_keyframes = 4;
  small.points_per_keyframe = 5;
  small.keypoints_per_keyframe = 20;
  const std::string bytes = SerializeMap(MakeSyntheticMap(small));
  for (size_t size = 0; size < bytes.size(); ++size) {
    const auto loaded = DeserializeMap(bytes.substr(0, size), "cut.vmap");
    ASSERT_FALSE(loaded.ok()) << "accepted a file cut at " << size << " of " << bytes.size();
    EXPECT_EQ(loaded.status().code(), StatusCode::kDataLoss);
  }
}

TEST(MapIo, RandomCorruptionIsRejectedWithoutCrashing) {
  const std::string bytes = SerializeMap(MakeSyntheticMap({}));
  std::mt19937 rng(42);
  std::uniform_int_distribution<size_t> position(0, bytes.size() - 1);
  std::uniform_int_distribution<int> bit(0, 7);
  for (int trial = 0; trial < 300; ++trial) {
    std::string corrupt = bytes;
    const int flips = 1 + trial % 4;
    for (int f = 0; f < flips; ++f) corrupt[position(rng)] ^= static_cast<char>(1 << bit(rng));
    const auto loaded = DeserializeMap(corrupt, "flipped.vmap");
    // A flip in a section payload breaks its CRC; one in a header field breaks the structure.
    ASSERT_FALSE(loaded.ok()) << "trial " << trial;
    EXPECT_EQ(loaded.status().message().rfind("flipped.vmap: ", 0), 0u);
  }
}

// With the checksums off (as the fuzzer runs) corrupted payloads reach the section parsers:
// they must give a map that validates or a one-line DataLoss naming the file, never a crash.
TEST(MapIo, CorruptPayloadsPastTheChecksumsAreHandled) {
  SyntheticMapOptions small;
  small.num_keyframes = 4;
  small.points_per_keyframe = 10;
  small.keypoints_per_keyframe = 20;
  const std::string bytes = SerializeMap(MakeSyntheticMap(small));
  MapReadOptions unchecked;
  unchecked.verify_checksums = false;
  ASSERT_TRUE(DeserializeMap(bytes, "clean.vmap", unchecked).ok());
  std::mt19937 rng(7);
  std::uniform_int_distribution<size_t> position(0, bytes.size() - 1);
  std::uniform_int_distribution<int> value(0, 255);
  int rejected = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::string corrupt = bytes;
    const int changes = 1 + trial % 8;
    for (int c = 0; c < changes; ++c) corrupt[position(rng)] = static_cast<char>(value(rng));
    const auto loaded = DeserializeMap(corrupt, "mutated.vmap", unchecked);
    if (loaded.ok()) {
      EXPECT_TRUE(loaded->Validate().ok()) << "trial " << trial;
      continue;
    }
    ++rejected;
    EXPECT_EQ(loaded.status().code(), StatusCode::kDataLoss) << loaded.status().ToString();
    EXPECT_EQ(loaded.status().message().rfind("mutated.vmap: ", 0), 0u);
    EXPECT_EQ(loaded.status().message().find('\n'), std::string::npos);
  }
  EXPECT_GT(rejected, 100);  // the parsers themselves catch broken counts, ids and sizes
}

// Offset of a section's payload in a serialised map (0 when absent), its size, and the offset of
// its CRC.
struct SectionSpan {
  size_t payload = 0, size = 0, crc = 0;
};
SectionSpan FindSection(const std::string& bytes, const char (&tag)[5]) {
  size_t at = 20;  // magic, versions, count, header CRC
  while (at + 16 <= bytes.size()) {
    uint64_t size = 0;
    std::memcpy(&size, bytes.data() + at + 4, 8);
    if (std::memcmp(bytes.data() + at, tag, 4) == 0) return {at + 16, size, at + 12};
    at += 16 + size;
  }
  return {};
}
uint32_t Crc(const char* data, size_t size) {
  return static_cast<uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(size)));
}
void FixCrc(std::string* bytes, const SectionSpan& span) {
  const uint32_t crc = Crc(bytes->data() + span.payload, span.size);
  std::memcpy(&(*bytes)[span.crc], &crc, 4);
}

PriorMap MapWithModel() {
  SyntheticMapOptions options;
  options.num_keyframes = 10;
  options.descriptor_dim = 16;
  options.global_descriptor_dim = 6;
  options.global_descriptor_clusters = 4;
  return MakeSyntheticMap(options);
}

TEST(MapIo, RoundTripOfTheGlobalDescriptorModel) {
  const PriorMap map = MapWithModel();
  const GlobalDescriptorModel& model = map.global_descriptor_model();
  ASSERT_FALSE(model.empty());
  ASSERT_EQ(model.output_dim(), 6);
  const std::string bytes = SerializeMap(map);
  EXPECT_NE(FindSection(bytes, "GDSC").payload, 0u);
  const auto loaded = DeserializeMap(bytes, "model.vmap");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ExpectSameMap(map, *loaded, 1e-3);
  const GlobalDescriptorModel& back = loaded->global_descriptor_model();
  ASSERT_EQ(back.clusters(), model.clusters());
  ASSERT_EQ(back.input_dim(), model.input_dim());
  ASSERT_EQ(back.output_dim(), model.output_dim());
  EXPECT_LT((back.centroids - model.centroids).cwiseAbs().maxCoeff(), 1e-3F);
  // int8 rows: each entry within half a step (max |entry| / 254) of the original.
  for (Eigen::Index row = 0; row < model.pca_projection.rows(); ++row) {
    const float step = model.pca_projection.row(row).cwiseAbs().maxCoeff() / 127.0F;
    EXPECT_LE((back.pca_projection.row(row) - model.pca_projection.row(row)).cwiseAbs().maxCoeff(),
              0.5F * step * 1.001F);
  }
  EXPECT_EQ(back.pca_whitening, model.pca_whitening);
  EXPECT_EQ(back.assignments, model.assignments);
  // A query described with the loaded model lands where it did with the original (float16).
  cv::Mat rows(30, 16, CV_32F);
  cv::randn(rows, 0, 1);
  const std::vector<float> a = ComputeGlobalDescriptor(model, rows, DescriptorType::kFloat);
  const std::vector<float> b = ComputeGlobalDescriptor(back, rows, DescriptorType::kFloat);
  ASSERT_EQ(a.size(), b.size());
  double dot = 0;
  for (size_t i = 0; i < a.size(); ++i) dot += static_cast<double>(a[i]) * b[i];
  EXPECT_GT(dot, 0.995);
  // A map without a model writes no such section and loads with an empty model.
  const std::string plain = SerializeMap(MakeSyntheticMap({}));
  EXPECT_EQ(FindSection(plain, "GDSC").payload, 0u);
  const auto plain_loaded = DeserializeMap(plain);
  ASSERT_TRUE(plain_loaded.ok());
  EXPECT_TRUE(plain_loaded->global_descriptor_model().empty());
}

TEST(MapIo, AVersionOneZeroFileLoadsWithTheMeanDescriptor) {
  std::string bytes = SerializeMap(MakeSyntheticMap({}));
  const uint16_t minor = 0;
  std::memcpy(&bytes[10], &minor, 2);
  const uint32_t header_crc = Crc(bytes.data(), 16);
  std::memcpy(&bytes[16], &header_crc, 4);
  const auto loaded = DeserializeMap(bytes, "old.vmap");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_TRUE(loaded->global_descriptor_model().empty());
  EXPECT_EQ(loaded->keyframes()[0].global_descriptor.size(), 32u);
}

TEST(MapIo, CorruptGlobalDescriptorModelIsOneDataLossLine) {
  const std::string bytes = SerializeMap(MapWithModel());
  const SectionSpan span = FindSection(bytes, "GDSC");
  ASSERT_NE(span.payload, 0u);
  const auto expect_rejected = [](const std::string& corrupt, const std::string& what) {
    const auto loaded = DeserializeMap(corrupt, "bad_model.vmap");
    ASSERT_FALSE(loaded.ok()) << what;
    EXPECT_EQ(loaded.status().code(), StatusCode::kDataLoss);
    EXPECT_EQ(loaded.status().message().rfind("bad_model.vmap: ", 0), 0u)
        << loaded.status().message();
    EXPECT_NE(loaded.status().message().find(what), std::string::npos) << loaded.status().message();
    EXPECT_EQ(loaded.status().message().find('\n'), std::string::npos);
  };
  std::string flipped = bytes;
  flipped[span.payload + 20] ^= 0x10;
  expect_rejected(flipped, "checksum");
  // Consistent checksums, broken contents.
  std::string clusters = bytes;
  const uint32_t huge = 100000;
  std::memcpy(&clusters[span.payload + 2], &huge, 4);
  FixCrc(&clusters, span);
  expect_rejected(clusters, "global descriptor model shape");
  std::string width = bytes;  // another input width: the sizes no longer add up
  const uint32_t other_width = 8;
  std::memcpy(&width[span.payload + 6], &other_width, 4);
  FixCrc(&width, span);
  expect_rejected(width, "global descriptor model size");
  std::string layout = bytes;
  layout[span.payload] = 9;
  FixCrc(&layout, span);
  expect_rejected(layout, "global descriptor model shape");
  std::string whitening = bytes;  // the last float32: a whitening scale of NaN
  const float nan = std::nanf("");
  std::memcpy(&whitening[span.payload + span.size - 4], &nan, 4);
  FixCrc(&whitening, span);
  expect_rejected(whitening, "non-finite");
}

// The global descriptor model's parser on mutated bytes (checksums off, as the fuzzer runs).
TEST(MapIo, CorruptModelPayloadsPastTheChecksumsAreHandled) {
  const std::string bytes = SerializeMap(MapWithModel());
  const SectionSpan span = FindSection(bytes, "GDSC");
  ASSERT_NE(span.payload, 0u);
  MapReadOptions unchecked;
  unchecked.verify_checksums = false;
  std::mt19937 rng(11);
  std::uniform_int_distribution<size_t> position(span.payload, span.payload + span.size - 1);
  std::uniform_int_distribution<size_t> header(span.payload, span.payload + 22);
  std::uniform_int_distribution<int> value(0, 255);
  for (int trial = 0; trial < 1000; ++trial) {
    std::string corrupt = bytes;
    for (int c = 0; c < 1 + trial % 4; ++c) {
      corrupt[trial % 2 == 0 ? header(rng) : position(rng)] = static_cast<char>(value(rng));
    }
    const auto loaded = DeserializeMap(corrupt, "mutated.vmap", unchecked);
    if (loaded.ok()) {
      EXPECT_TRUE(loaded->Validate().ok()) << "trial " << trial;
      continue;
    }
    EXPECT_EQ(loaded.status().code(), StatusCode::kDataLoss);
    EXPECT_EQ(loaded.status().message().rfind("mutated.vmap: ", 0), 0u);
  }
}

TEST(MapIo, RefusesToSaveAnInvalidMap) {
  MapMetadata meta;
  meta.feature_model = "xfeat";
  meta.descriptor_dim = 0;
  const PriorMap map(meta);
  const std::string dir = testing::MakeTempDir("map_invalid");
  EXPECT_FALSE(SaveMap(map, dir + "/bad.vmap").ok());
  EXPECT_FALSE(FileExists(dir + "/bad.vmap"));
}

TEST(PriorMap, RejectsDuplicateIdsAndDanglingObservations) {
  PriorMap map = MakeSyntheticMap({});
  MapKeyframe duplicate = map.keyframes()[0];
  EXPECT_FALSE(map.AddKeyframe(duplicate).ok());
  MapPoint dangling;
  dangling.id = MapPointId(999999);
  dangling.observations.push_back({MapKeyframeId(12345), 0});
  cv::Mat descriptor(1, map.metadata().descriptor_dim, CV_32F, cv::Scalar(0.125));
  ASSERT_TRUE(map.AddPoint(dangling, descriptor).ok());
  EXPECT_FALSE(map.Validate().ok());
  EXPECT_FALSE(map.LinkObservations().ok());
  EXPECT_FALSE(map.AddPoint(dangling, descriptor).ok());    // duplicate id
  EXPECT_FALSE(map.AddPoint(MapPoint{}, descriptor).ok());  // invalid id
}

}  // namespace
}  // namespace vloc
