#include "vloc/map/map_io.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "vloc/map/internal/byte_io.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

using map_internal::ByteReader;
using map_internal::ByteWriter;

constexpr char kMagic[8] = {'V', 'L', 'O', 'C', 'M', 'A', 'P', '\x1a'};
constexpr size_t kHeaderBytes = 16;  // magic, major, minor, section count; then their CRC-32
// Stored bytes of one point (id, position, direction and angle as float16, distance range) and
// the least bytes of one keyframe (id, time, empty name, camera, pose, empty keypoints and global
// descriptor).
constexpr size_t kPointBytes = 4 + 24 + 6 + 2 + 4 + 4;
constexpr size_t kMinKeyframeBytes = 4 + 8 + 4 + 4 + 56 + 4 + 4;

constexpr uint32_t Tag(const char (&name)[5]) {
  return static_cast<uint32_t>(name[0]) | static_cast<uint32_t>(name[1]) << 8 |
         static_cast<uint32_t>(name[2]) << 16 | static_cast<uint32_t>(name[3]) << 24;
}
constexpr uint32_t kMeta = Tag("META");
constexpr uint32_t kKeyframes = Tag("KFRM");
constexpr uint32_t kPoints = Tag("PNTS");
constexpr uint32_t kObservations = Tag("OBSV");
constexpr uint32_t kDescriptors = Tag("DESC");
constexpr uint32_t kGlobalModel = Tag("GDSC");
constexpr uint8_t kGlobalModelLayout = 1;
constexpr size_t kGlobalModelHeaderBytes = 1 + 1 + 4 + 4 + 4 + 1 + 1 + 4;

enum class Storage : uint8_t { kFloat32 = 0, kFloat16 = 1, kBytes = 2 };

uint32_t Crc32(const std::string& bytes) {  // zlib's CRC-32
  return static_cast<uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

uint16_t ToHalf(float value) { return cv::float16_t(value).bits(); }
float FromHalf(uint16_t bits) { return static_cast<float>(cv::float16_t::fromBits(bits)); }

void PutPose(ByteWriter& w, const Rigid3d& pose) {
  for (int i = 0; i < 4; ++i) w.Put(pose.rotation.coeffs()[i]);
  for (int i = 0; i < 3; ++i) w.Put(pose.translation[i]);
}

// ---- writing ----

std::string MetaSection(const PriorMap& map, Storage storage) {
  const MapMetadata& meta = map.metadata();
  ByteWriter w;
  w.PutString(meta.feature_model);
  w.Put(static_cast<uint8_t>(meta.descriptor_type == DescriptorType::kFloat ? 0 : 1));
  w.Put(static_cast<uint32_t>(meta.descriptor_dim));
  w.Put(static_cast<uint8_t>(storage));
  w.Put(static_cast<uint32_t>(meta.cameras.size()));
  for (const Camera& camera : meta.cameras) {
    w.Put(static_cast<uint8_t>(camera.model()));
    w.Put(static_cast<uint32_t>(camera.width()));
    w.Put(static_cast<uint32_t>(camera.height()));
    w.Put(static_cast<uint32_t>(camera.params().size()));
    for (double p : camera.params()) w.Put(p);
  }
  w.Put(static_cast<uint32_t>(map.keyframes().size()));
  w.Put(static_cast<uint32_t>(map.points().size()));
  w.Put(static_cast<uint64_t>(map.num_observations()));
  w.PutString(meta.build_options);
  return w.bytes();
}

std::string KeyframeSection(const PriorMap& map) {
  ByteWriter w;
  for (const MapKeyframe& k : map.keyframes()) {
    w.Put(k.id.value);
    w.Put(k.timestamp_s);
    w.PutString(k.name);
    w.Put(k.camera);
    PutPose(w, k.cam_from_map);
    w.Put(static_cast<uint32_t>(k.keypoints.size()));
    for (const Keypoint& kp : k.keypoints) {
      w.Put(kp.x);
      w.Put(kp.y);
      w.Put(ToHalf(kp.score));
      w.Put(static_cast<uint8_t>(std::clamp(kp.octave, 0, 255)));
    }
    w.Put(static_cast<uint32_t>(k.global_descriptor.size()));
    for (float v : k.global_descriptor) w.Put(ToHalf(v));
  }
  return w.bytes();
}

std::string PointSection(const PriorMap& map) {
  ByteWriter w;
  for (const MapPoint& p : map.points()) {
    w.Put(p.id.value);
    for (int i = 0; i < 3; ++i) w.Put(p.position_in_map[i]);
    for (int i = 0; i < 3; ++i) w.Put(ToHalf(p.mean_viewing_direction[i]));
    w.Put(ToHalf(p.max_viewing_angle_deg));
    w.Put(p.min_distance_m);
    w.Put(p.max_distance_m);
  }
  return w.bytes();
}

std::string ObservationSection(const PriorMap& map) {
  ByteWriter w;
  for (const MapPoint& p : map.points()) {
    w.Put(static_cast<uint32_t>(p.observations.size()));
    for (const MapObservation& o : p.observations) {
      w.Put(o.keyframe.value);
      w.Put(o.keypoint);
    }
  }
  return w.bytes();
}

std::string DescriptorSection(const PriorMap& map, Storage storage) {
  const cv::Mat& descriptors = map.descriptors();
  cv::Mat stored;
  if (storage == Storage::kFloat16) {
    descriptors.convertTo(stored, CV_16F);
  } else {
    stored = descriptors.isContinuous() ? descriptors : descriptors.clone();
  }
  return std::string(reinterpret_cast<const char*>(stored.data),
                     stored.total() * stored.elemSize());
}

void PutHalves(ByteWriter& w, const float* values, Eigen::Index count) {
  for (Eigen::Index i = 0; i < count; ++i) w.Put(ToHalf(values[i]));
}

std::string GlobalModelSection(const GlobalDescriptorModel& model) {
  ByteWriter w;
  w.Put(kGlobalModelLayout);
  w.Put(static_cast<uint8_t>(model.descriptor_type == DescriptorType::kFloat ? 0 : 1));
  w.Put(static_cast<uint32_t>(model.clusters()));
  w.Put(static_cast<uint32_t>(model.input_dim()));
  w.Put(static_cast<uint32_t>(model.has_pca() ? model.pca_projection.rows() : 0));
  w.Put(static_cast<uint8_t>(model.assignments));
  w.Put(static_cast<uint8_t>(model.normalize_residuals ? 1 : 0));
  w.Put(model.power);
  PutHalves(w, model.centroids.data(), model.centroids.size());
  if (model.has_pca()) {
    PutHalves(w, model.pca_mean.data(), model.pca_mean.size());
    // Each projection row as int8 with its own scale: the rows are unit vectors of thousands of
    // small entries, and the projected value sums over all of them, so the rounding (about 1 %
    // of an entry's spread) averages out; half the bytes of float16.
    for (Eigen::Index row = 0; row < model.pca_projection.rows(); ++row) {
      const float largest = model.pca_projection.row(row).cwiseAbs().maxCoeff();
      const float scale = largest > 0 ? largest / 127.0F : 1.0F;
      w.Put(scale);
      for (Eigen::Index c = 0; c < model.pca_projection.cols(); ++c) {
        const float q = std::round(model.pca_projection(row, c) / scale);
        w.Put(static_cast<int8_t>(std::clamp(q, -127.0F, 127.0F)));
      }
    }
    for (Eigen::Index i = 0; i < model.pca_whitening.size(); ++i) w.Put(model.pca_whitening[i]);
  }
  return w.bytes();
}

// ---- reading ----

struct Sections {
  std::string meta, keyframes, points, observations, descriptors;
  std::string global_model;  // optional (format 1.1)
  bool has_global_model = false;
};

Status Corrupt(const std::string& name, const std::string& what) {
  return DataLoss(name + ": corrupt map file (" + what + ")");
}

Result<Sections> SplitSections(const std::string& bytes, const std::string& name,
                               bool verify_checksums) {
  ByteReader r(bytes.data(), bytes.size());
  char magic[8];
  if (bytes.empty()) return DataLoss(name + ": empty file, not a vloc map");
  if (!r.GetBytes(magic, sizeof(magic)) || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) {
    return DataLoss(name + ": not a vloc map file (bad magic)");
  }
  uint16_t major = 0;
  uint16_t minor = 0;
  uint32_t count = 0;
  if (!r.Get(&major) || !r.Get(&minor) || !r.Get(&count)) return Corrupt(name, "truncated header");
  if (major != kMapFormatMajor) {
    return DataLoss(name + ": map format version " + std::to_string(major) + "." +
                    std::to_string(minor) + " is not supported (this vloc reads " +
                    std::to_string(kMapFormatMajor) + ".x)");
  }
  uint32_t header_crc = 0;
  if (!r.Get(&header_crc)) return Corrupt(name, "truncated header");
  if (verify_checksums && header_crc != Crc32(bytes.substr(0, kHeaderBytes))) {
    return Corrupt(name, "header checksum");
  }
  Sections sections;
  // The first five are required; the global descriptor model is optional.
  std::array<std::string*, 6> targets = {&sections.meta,        &sections.keyframes,
                                         &sections.points,      &sections.observations,
                                         &sections.descriptors, &sections.global_model};
  const std::array<uint32_t, 6> tags = {kMeta,         kKeyframes,   kPoints,
                                        kObservations, kDescriptors, kGlobalModel};
  std::array<bool, 6> seen{};
  for (uint32_t s = 0; s < count; ++s) {
    uint32_t tag = 0;
    uint64_t size = 0;
    uint32_t crc = 0;
    if (!r.Get(&tag) || !r.Get(&size) || !r.Get(&crc)) return Corrupt(name, "truncated section");
    if (size > r.remaining()) return Corrupt(name, "truncated section payload");
    std::string payload(r.cursor(), static_cast<size_t>(size));
    (void)r.Skip(static_cast<size_t>(size));
    if (verify_checksums && Crc32(payload) != crc) return Corrupt(name, "checksum mismatch in a section");
    for (size_t t = 0; t < tags.size(); ++t) {
      if (tag != tags[t]) continue;
      if (seen[t]) return Corrupt(name, "duplicate section");
      seen[t] = true;
      *targets[t] = std::move(payload);
    }
  }
  if (!r.at_end()) return Corrupt(name, "trailing bytes after the last section");
  for (size_t t = 0; t + 1 < seen.size(); ++t) {
    if (!seen[t]) return Corrupt(name, "missing section");
  }
  sections.has_global_model = seen.back();
  return sections;
}

struct Counts {
  uint32_t keyframes = 0;
  uint32_t points = 0;
  uint64_t observations = 0;
  Storage storage = Storage::kFloat16;
};

Status ReadMeta(const std::string& bytes, const std::string& name, MapMetadata* meta,
                Counts* counts) {
  ByteReader r(bytes.data(), bytes.size());
  uint8_t type = 0;
  uint32_t dim = 0;
  uint8_t storage = 0;
  uint32_t num_cameras = 0;
  if (!r.GetString(&meta->feature_model, 64) || !r.Get(&type) || !r.Get(&dim) || !r.Get(&storage) ||
      !r.Get(&num_cameras)) {
    return Corrupt(name, "header section");
  }
  if (type > 1 || storage > 2 || dim == 0 || dim > 4096) return Corrupt(name, "descriptor format");
  meta->descriptor_type = type == 0 ? DescriptorType::kFloat : DescriptorType::kBinary;
  meta->descriptor_dim = static_cast<int>(dim);
  counts->storage = static_cast<Storage>(storage);
  if ((meta->descriptor_type == DescriptorType::kBinary) != (counts->storage == Storage::kBytes)) {
    return Corrupt(name, "descriptor storage does not fit the descriptor type");
  }
  if (!r.CanHold(num_cameras, 13)) return Corrupt(name, "camera count");
  for (uint32_t c = 0; c < num_cameras; ++c) {
    uint8_t model = 0;
    uint32_t width = 0;
    uint32_t height = 0;
    uint32_t num_params = 0;
    if (!r.Get(&model) || !r.Get(&width) || !r.Get(&height) || !r.Get(&num_params) ||
        model > static_cast<uint8_t>(CameraModelId::kKannalaBrandt) || num_params > 16 ||
        width > 100000 || height > 100000) {
      return Corrupt(name, "camera " + std::to_string(c));
    }
    std::vector<double> params(num_params);
    for (double& p : params) {
      if (!r.Get(&p)) return Corrupt(name, "camera " + std::to_string(c));
    }
    Result<Camera> camera =
        Camera::Create(static_cast<CameraModelId>(model), static_cast<int>(width),
                       static_cast<int>(height), std::move(params));
    if (!camera.ok())
      return Corrupt(name, "camera " + std::to_string(c) + ": " + camera.status().message());
    meta->cameras.push_back(*camera);
  }
  if (!r.Get(&counts->keyframes) || !r.Get(&counts->points) || !r.Get(&counts->observations) ||
      !r.GetString(&meta->build_options)) {
    return Corrupt(name, "header section");
  }
  return Status::Ok();
}

Status ReadKeyframes(const std::string& bytes, const std::string& name, uint32_t count,
                     PriorMap* map) {
  ByteReader r(bytes.data(), bytes.size());
  if (!r.CanHold(count, kMinKeyframeBytes)) return Corrupt(name, "keyframe count");
  for (uint32_t i = 0; i < count; ++i) {
    MapKeyframe k;
    uint32_t id = 0;
    std::array<double, 7> pose{};
    uint32_t num_keypoints = 0;
    if (!r.Get(&id) || !r.Get(&k.timestamp_s) || !r.GetString(&k.name, 4096) || !r.Get(&k.camera)) {
      return Corrupt(name, "keyframe " + std::to_string(i));
    }
    for (double& v : pose) {
      if (!r.Get(&v)) return Corrupt(name, "keyframe " + std::to_string(i));
    }
    const Eigen::Quaterniond q(pose[3], pose[0], pose[1], pose[2]);
    if (!(std::abs(q.norm() - 1.0) < 1e-6)) {
      return Corrupt(name, "keyframe " + std::to_string(i) + " rotation is not a unit quaternion");
    }
    k.id = MapKeyframeId(id);
    k.cam_from_map = Rigid3d(q, Eigen::Vector3d(pose[4], pose[5], pose[6]));
    if (!r.Get(&num_keypoints) || !r.CanHold(num_keypoints, 11)) {
      return Corrupt(name, "keyframe " + std::to_string(i) + " keypoint count");
    }
    k.keypoints.resize(num_keypoints);
    for (Keypoint& kp : k.keypoints) {
      uint16_t score = 0;
      uint8_t octave = 0;
      (void)(r.Get(&kp.x) && r.Get(&kp.y) && r.Get(&score) && r.Get(&octave));
      kp.score = FromHalf(score);
      kp.octave = octave;
    }
    uint32_t global_size = 0;
    if (!r.Get(&global_size) || !r.CanHold(global_size, 2)) {
      return Corrupt(name, "keyframe " + std::to_string(i) + " global descriptor");
    }
    k.global_descriptor.resize(global_size);
    for (float& v : k.global_descriptor) {
      uint16_t bits = 0;
      (void)r.Get(&bits);
      v = FromHalf(bits);
    }
    const Status added = map->AddKeyframe(std::move(k));
    if (!added.ok()) return Corrupt(name, added.message());
  }
  if (!r.at_end()) return Corrupt(name, "keyframe section size");
  return Status::Ok();
}

Status ReadGlobalModel(const std::string& bytes, const std::string& name,
                       GlobalDescriptorModel* model) {
  ByteReader r(bytes.data(), bytes.size());
  uint8_t layout = 0;
  uint8_t type = 0;
  uint32_t clusters = 0;
  uint32_t input_dim = 0;
  uint32_t pca_dims = 0;
  uint8_t assignments = 0;
  uint8_t normalize_residuals = 0;
  float power = 0;
  if (!r.Get(&layout) || !r.Get(&type) || !r.Get(&clusters) || !r.Get(&input_dim) ||
      !r.Get(&pca_dims) || !r.Get(&assignments) || !r.Get(&normalize_residuals) || !r.Get(&power)) {
    return Corrupt(name, "global descriptor model header");
  }
  if (layout != kGlobalModelLayout || type > 1 || normalize_residuals > 1 || clusters == 0 ||
      clusters > 4096 || input_dim == 0 || input_dim > 32768 || pca_dims > 4096 ||
      static_cast<uint64_t>(clusters) * input_dim > (uint64_t{1} << 22)) {
    return Corrupt(name, "global descriptor model shape");
  }
  const uint64_t vlad_dim = static_cast<uint64_t>(clusters) * input_dim;
  uint64_t expected = kGlobalModelHeaderBytes + 2 * vlad_dim;
  if (pca_dims > 0) {
    expected += 2 * vlad_dim + (4 + vlad_dim) * pca_dims + 4 * uint64_t{pca_dims};
  }
  if (bytes.size() != expected) return Corrupt(name, "global descriptor model size");
  const auto get_halves = [&r](float* values, Eigen::Index count) {
    for (Eigen::Index i = 0; i < count; ++i) {
      uint16_t bits = 0;
      (void)r.Get(&bits);
      values[i] = FromHalf(bits);
    }
  };
  model->descriptor_type = type == 0 ? DescriptorType::kFloat : DescriptorType::kBinary;
  model->assignments = assignments;
  model->normalize_residuals = normalize_residuals == 1;
  model->power = power;
  model->centroids.resize(clusters, input_dim);
  get_halves(model->centroids.data(), model->centroids.size());
  if (pca_dims > 0) {
    const auto n = static_cast<Eigen::Index>(vlad_dim);
    model->pca_mean.resize(n);
    get_halves(model->pca_mean.data(), n);
    model->pca_projection.resize(pca_dims, n);
    for (Eigen::Index row = 0; row < model->pca_projection.rows(); ++row) {
      float scale = 0;
      (void)r.Get(&scale);
      for (Eigen::Index c = 0; c < n; ++c) {
        int8_t q = 0;
        (void)r.Get(&q);
        model->pca_projection(row, c) = scale * static_cast<float>(q);
      }
    }
    model->pca_whitening.resize(pca_dims);
    for (Eigen::Index i = 0; i < model->pca_whitening.size(); ++i) {
      (void)r.Get(&model->pca_whitening[i]);
    }
  }
  const Status valid = model->Validate();
  if (!valid.ok()) return Corrupt(name, valid.message());
  return Status::Ok();
}

Status ReadPoints(const Sections& sections, const std::string& name, const Counts& counts,
                  PriorMap* map) {
  const MapMetadata& meta = map->metadata();
  if (sections.points.size() != static_cast<size_t>(counts.points) * kPointBytes) {
    return Corrupt(name, "point section size");
  }
  const size_t element =
      counts.storage == Storage::kFloat32 ? 4 : (counts.storage == Storage::kFloat16 ? 2 : 1);
  if (sections.descriptors.size() !=
      static_cast<size_t>(counts.points) * static_cast<size_t>(meta.descriptor_dim) * element) {
    return Corrupt(name, "descriptor section size");
  }
  const int stored_type = counts.storage == Storage::kFloat32
                              ? CV_32F
                              : (counts.storage == Storage::kFloat16 ? CV_16F : CV_8U);
  const cv::Mat stored(static_cast<int>(counts.points), meta.descriptor_dim, stored_type,
                       const_cast<char*>(sections.descriptors.data()));
  cv::Mat descriptors;
  if (counts.storage == Storage::kBytes) {
    descriptors = stored;
  } else {
    stored.convertTo(descriptors, CV_32F);
  }

  ByteReader points(sections.points.data(), sections.points.size());
  ByteReader observations(sections.observations.data(), sections.observations.size());
  uint64_t total_observations = 0;
  for (uint32_t i = 0; i < counts.points; ++i) {
    MapPoint p;
    uint32_t id = 0;
    std::array<uint16_t, 4> halves{};
    (void)points.Get(&id);
    for (int c = 0; c < 3; ++c) (void)points.Get(&p.position_in_map[c]);
    for (uint16_t& h : halves) (void)points.Get(&h);
    (void)points.Get(&p.min_distance_m);
    (void)points.Get(&p.max_distance_m);
    p.id = MapPointId(id);
    p.mean_viewing_direction =
        Eigen::Vector3f(FromHalf(halves[0]), FromHalf(halves[1]), FromHalf(halves[2]));
    p.max_viewing_angle_deg = FromHalf(halves[3]);
    uint32_t num_observations = 0;
    if (!observations.Get(&num_observations) || !observations.CanHold(num_observations, 8)) {
      return Corrupt(name, "observations of point " + std::to_string(id));
    }
    p.observations.resize(num_observations);
    for (MapObservation& o : p.observations) {
      (void)observations.Get(&o.keyframe.value);
      (void)observations.Get(&o.keypoint);
    }
    total_observations += num_observations;
    const Status added = map->AddPoint(std::move(p), descriptors.row(static_cast<int>(i)));
    if (!added.ok()) return Corrupt(name, added.message());
  }
  if (!observations.at_end() || total_observations != counts.observations) {
    return Corrupt(name, "observation count");
  }
  return Status::Ok();
}

}  // namespace

std::string SerializeMap(const PriorMap& map, const MapWriteOptions& options) {
  const Storage storage =
      map.metadata().descriptor_type == DescriptorType::kBinary
          ? Storage::kBytes
          : (options.float16_descriptors ? Storage::kFloat16 : Storage::kFloat32);
  std::vector<std::pair<uint32_t, std::string>> sections = {
      {kMeta, MetaSection(map, storage)},
      {kKeyframes, KeyframeSection(map)},
      {kPoints, PointSection(map)},
      {kObservations, ObservationSection(map)},
      {kDescriptors, DescriptorSection(map, storage)},
  };
  if (!map.global_descriptor_model().empty()) {
    sections.emplace_back(kGlobalModel, GlobalModelSection(map.global_descriptor_model()));
  }
  ByteWriter w;
  w.PutBytes(kMagic, sizeof(kMagic));
  w.Put(kMapFormatMajor);
  w.Put(kMapFormatMinor);
  w.Put(static_cast<uint32_t>(sections.size()));
  w.Put(Crc32(w.bytes()));
  for (const auto& [tag, payload] : sections) {
    w.Put(tag);
    w.Put(static_cast<uint64_t>(payload.size()));
    w.Put(Crc32(payload));
    w.PutBytes(payload.data(), payload.size());
  }
  return std::move(w.mutable_bytes());
}

Result<PriorMap> DeserializeMap(const std::string& bytes, const std::string& name,
                                const MapReadOptions& options) {
  VLOC_ASSIGN_OR_RETURN(const Sections sections, SplitSections(bytes, name, options.verify_checksums));
  MapMetadata meta;
  Counts counts;
  VLOC_RETURN_IF_ERROR(ReadMeta(sections.meta, name, &meta, &counts));
  PriorMap map(std::move(meta));
  // The counts are untrusted: reserve only what the section sizes can hold (checked again there).
  if (sections.points.size() / kPointBytes >= counts.points &&
      sections.keyframes.size() / kMinKeyframeBytes >= counts.keyframes) {
    map.Reserve(counts.keyframes, counts.points);
  }
  VLOC_RETURN_IF_ERROR(ReadKeyframes(sections.keyframes, name, counts.keyframes, &map));
  VLOC_RETURN_IF_ERROR(ReadPoints(sections, name, counts, &map));
  if (sections.has_global_model) {
    GlobalDescriptorModel model;
    VLOC_RETURN_IF_ERROR(ReadGlobalModel(sections.global_model, name, &model));
    map.SetGlobalDescriptorModel(std::move(model));
  }
  const Status linked = map.LinkObservations();
  if (!linked.ok()) return Corrupt(name, linked.message());
  const Status valid = map.Validate();
  if (!valid.ok()) return Corrupt(name, valid.message());
  return map;
}

Status SaveMap(const PriorMap& map, const std::string& path, const MapWriteOptions& options) {
  VLOC_RETURN_IF_ERROR(map.Validate().WithContext(path + ": refusing to save an invalid map"));
  return WriteFileAtomically(path, SerializeMap(map, options));
}

Result<PriorMap> LoadMap(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::string bytes, ReadFile(path));
  return DeserializeMap(bytes, path);
}

}  // namespace vloc
