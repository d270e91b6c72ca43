#include "vloc/mapping/colmap_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "vloc/util/file.h"

namespace vloc {
namespace {

struct ModelInfo {
  const char* name;
  int num_params;
};

// COLMAP's model ids 0..10.
const ModelInfo kModels[] = {{"SIMPLE_PINHOLE", 3}, {"PINHOLE", 4},         {"SIMPLE_RADIAL", 4},
                             {"RADIAL", 5},         {"OPENCV", 8},          {"OPENCV_FISHEYE", 8},
                             {"FULL_OPENCV", 12},   {"FOV", 5},             {"SIMPLE_RADIAL_FISHEYE", 4},
                             {"RADIAL_FISHEYE", 5}, {"THIN_PRISM_FISHEYE", 12}};
constexpr int kNumModels = sizeof(kModels) / sizeof(kModels[0]);

int ModelIdByName(const std::string& name) {
  for (int i = 0; i < kNumModels; ++i) {
    if (name == kModels[i].name) return i;
  }
  return -1;
}

// A vloc camera from COLMAP parameters (COLMAP pixel convention in, vloc's out).
Result<Camera> MakeCamera(int model_id, long long width, long long height, std::vector<double> p) {
  if (model_id < 0 || model_id >= kNumModels) {
    return InvalidArgument("unknown COLMAP camera model id " + std::to_string(model_id));
  }
  if (static_cast<int>(p.size()) != kModels[model_id].num_params) {
    return InvalidArgument(std::string(kModels[model_id].name) + " needs " +
                           std::to_string(kModels[model_id].num_params) + " parameters, got " +
                           std::to_string(p.size()));
  }
  if (width <= 0 || height <= 0 || width > 100000 || height > 100000) {
    return InvalidArgument("camera size " + std::to_string(width) + "x" + std::to_string(height));
  }
  const int w = static_cast<int>(width), h = static_cast<int>(height);
  switch (model_id) {
    case 0:
      return Camera::Create(CameraModelId::kPinhole, w, h, {p[0], p[0], p[1] - 0.5, p[2] - 0.5});
    case 1:
      return Camera::Create(CameraModelId::kPinhole, w, h, {p[0], p[1], p[2] - 0.5, p[3] - 0.5});
    case 2:
      return Camera::Create(CameraModelId::kRadTan, w, h,
                            {p[0], p[0], p[1] - 0.5, p[2] - 0.5, p[3], 0, 0, 0});
    case 3:
      return Camera::Create(CameraModelId::kRadTan, w, h,
                            {p[0], p[0], p[1] - 0.5, p[2] - 0.5, p[3], p[4], 0, 0});
    case 4:
      return Camera::Create(CameraModelId::kRadTan, w, h,
                            {p[0], p[1], p[2] - 0.5, p[3] - 0.5, p[4], p[5], p[6], p[7]});
    case 5:
      return Camera::Create(CameraModelId::kKannalaBrandt, w, h,
                            {p[0], p[1], p[2] - 0.5, p[3] - 0.5, p[4], p[5], p[6], p[7]});
    default:
      return InvalidArgument(std::string("COLMAP camera model ") + kModels[model_id].name +
                             " is not supported (use SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, "
                             "RADIAL, OPENCV or OPENCV_FISHEYE)");
  }
}

// cam_from_world from COLMAP's "QW QX QY QZ TX TY TZ"; false for a non-finite value or a zero
// quaternion (Eigen leaves a zero quaternion as it is, which is no rotation).
bool PoseFrom(const double v[7], Rigid3d* cam_from_world) {
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  if (!(q.norm() > 1e-9)) return false;
  *cam_from_world = Rigid3d(q.normalized(), Eigen::Vector3d(v[4], v[5], v[6]));
  return true;
}
constexpr const char* kBadPose = "pose is not finite or its quaternion is zero";

// Lines with their numbers, comments skipped, empty lines KEPT (images.txt has empty point lines).
Result<std::vector<TextLine>> ReadLinesKeepEmpty(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::string contents, ReadFile(path));
  std::vector<TextLine> lines;
  std::istringstream in(contents);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t start = line.find_first_not_of(" \t");
    if (start != std::string::npos && line[start] == '#') continue;
    lines.push_back({number, start == std::string::npos ? std::string() : line.substr(start)});
  }
  return lines;
}

Status LineError(const std::string& path, int line, const std::string& problem) {
  return ParseError(path + ":" + std::to_string(line) + ": " + problem);
}

bool ParseDoubles(const std::vector<std::string>& fields, size_t begin, size_t end, std::vector<double>* out) {
  out->clear();
  for (size_t i = begin; i < end; ++i) {
    double v = 0;
    if (!ParseDouble(fields[i], &v)) return false;
    out->push_back(v);
  }
  return true;
}

bool ParseId(const std::string& field, long long min, long long* value) {
  return ParseInt64(field, value) && *value >= min && *value <= 0xFFFFFFFFLL;
}

// Little-endian reader over a byte string with bounds checks.
class BinaryReader {
 public:
  BinaryReader(const std::string& bytes, std::string path) : bytes_(bytes), path_(std::move(path)) {}
  template <typename T>
  bool Read(T* value) {
    if (bytes_.size() - pos_ < sizeof(T)) return false;
    std::memcpy(value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool ReadString(std::string* value) {
    const size_t end = bytes_.find('\0', pos_);
    if (end == std::string::npos) return false;
    *value = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return true;
  }
  size_t remaining() const { return bytes_.size() - pos_; }
  Status Truncated(const std::string& what, uint64_t record) const {
    return DataLoss(path_ + ": truncated or corrupt at " + what + " " + std::to_string(record));
  }

 private:
  const std::string& bytes_;
  std::string path_;
  size_t pos_ = 0;
};

void SortImages(ColmapModel* model) {
  std::sort(model->images.begin(), model->images.end(),
            [](const ColmapImage& a, const ColmapImage& b) { return a.image_id < b.image_id; });
}

Status CheckReferences(const ColmapModel& model, const std::string& dir) {
  for (const ColmapImage& image : model.images) {
    if (model.cameras.count(image.camera_id) == 0) {
      return InvalidArgument(dir + ": image " + std::to_string(image.image_id) + " (" + image.name +
                             ") names camera " + std::to_string(image.camera_id) + ", which is not defined");
    }
  }
  return Status::Ok();
}

}  // namespace

Result<Camera> ParseColmapCameraLine(const std::string& line, uint32_t* camera_id) {
  const std::vector<std::string> f = SplitFields(line, " \t");
  long long id = 0, width = 0, height = 0;
  if (f.size() < 4 || !ParseId(f[0], 0, &id) || !ParseInt64(f[2], &width) || !ParseInt64(f[3], &height)) {
    return ParseError("expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
  }
  std::vector<double> params;
  if (!ParseDoubles(f, 4, f.size(), &params)) return ParseError("bad parameter");
  const int model_id = ModelIdByName(f[1]);
  if (model_id < 0) return ParseError("unknown camera model " + f[1]);
  Result<Camera> camera = MakeCamera(model_id, width, height, params);
  if (!camera.ok()) return ParseError(camera.status().message());
  if (camera_id != nullptr) *camera_id = static_cast<uint32_t>(id);
  return camera;
}

Result<ColmapModel> ReadColmapModelText(const std::string& dir) {
  if (!IsDirectory(dir)) return NotFound("COLMAP model folder " + dir + " does not exist");
  ColmapModel model;
  const std::string cameras_path = JoinPath(dir, "cameras.txt");
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> camera_lines, ReadTextLines(cameras_path));
  for (const TextLine& line : camera_lines) {
    uint32_t id = 0;
    Result<Camera> camera = ParseColmapCameraLine(line.text, &id);
    if (!camera.ok()) return LineError(cameras_path, line.number, camera.status().message());
    model.cameras.emplace(id, *camera);
  }
  const std::string images_path = JoinPath(dir, "images.txt");
  VLOC_ASSIGN_OR_RETURN(std::vector<TextLine> image_lines, ReadLinesKeepEmpty(images_path));
  // A trailing empty line after the last image's points is normal; so is an empty points line.
  size_t i = 0;
  while (i < image_lines.size()) {
    if (image_lines[i].text.empty()) {
      ++i;
      continue;
    }
    const TextLine& header = image_lines[i];
    const std::vector<std::string> f = SplitFields(header.text, " \t");
    long long image_id = 0, camera_id = 0;
    std::vector<double> v;
    if (f.size() < 10 || !ParseId(f[0], 0, &image_id) || !ParseDoubles(f, 1, 8, &v) ||
        !ParseId(f[8], 0, &camera_id)) {
      return LineError(images_path, header.number,
                       "expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    }
    ColmapImage image;
    image.image_id = static_cast<uint32_t>(image_id);
    image.camera_id = static_cast<uint32_t>(camera_id);
    if (!PoseFrom(v.data(), &image.cam_from_world)) {
      return LineError(images_path, header.number, kBadPose);
    }
    // Names may contain spaces: everything after the camera id.
    size_t name_start = 0;
    for (int field = 0; field < 9; ++field) {
      name_start = header.text.find_first_not_of(" \t", name_start);
      name_start = header.text.find_first_of(" \t", name_start);
    }
    image.name = header.text.substr(header.text.find_first_not_of(" \t", name_start));
    ++i;
    if (i < image_lines.size()) {
      const TextLine& points = image_lines[i];
      const std::vector<std::string> p = SplitFields(points.text, " \t");
      if (p.size() % 3 != 0) return LineError(images_path, points.number, "expected (X Y POINT3D_ID) triples");
      for (size_t k = 0; k < p.size(); k += 3) {
        double x = 0, y = 0;
        long long id = 0;
        if (!ParseDouble(p[k], &x) || !ParseDouble(p[k + 1], &y) || !ParseInt64(p[k + 2], &id)) {
          return LineError(images_path, points.number, "bad 2D point " + std::to_string(k / 3));
        }
        image.points2d.emplace_back(x - 0.5, y - 0.5);
        image.point3d_ids.push_back(id);
      }
      ++i;
    }
    model.images.push_back(std::move(image));
  }
  const std::string points_path = JoinPath(dir, "points3D.txt");
  if (FileExists(points_path)) {
    VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> point_lines, ReadTextLines(points_path));
    for (const TextLine& line : point_lines) {
      const std::vector<std::string> f = SplitFields(line.text, " \t");
      long long id = 0;
      std::vector<double> v;
      if (f.size() < 8 || (f.size() - 8) % 2 != 0 || !ParseInt64(f[0], &id) || id < 0 ||
          !ParseDoubles(f, 1, 8, &v)) {
        return LineError(points_path, line.number, "expected POINT3D_ID X Y Z R G B ERROR TRACK[]");
      }
      ColmapPoint point;
      point.point3d_id = static_cast<uint64_t>(id);
      point.position = Eigen::Vector3d(v[0], v[1], v[2]);
      point.error = v[6];
      for (size_t k = 8; k < f.size(); k += 2) {
        long long image_id = 0, index = 0;
        if (!ParseId(f[k], 0, &image_id) || !ParseId(f[k + 1], 0, &index)) {
          return LineError(points_path, line.number, "bad track element");
        }
        point.track.emplace_back(static_cast<uint32_t>(image_id), static_cast<uint32_t>(index));
      }
      model.points.push_back(std::move(point));
    }
  }
  SortImages(&model);
  VLOC_RETURN_IF_ERROR(CheckReferences(model, dir));
  return model;
}

Result<ColmapModel> ReadColmapModelBinary(const std::string& dir) {
  if (!IsDirectory(dir)) return NotFound("COLMAP model folder " + dir + " does not exist");
  ColmapModel model;
  const std::string cameras_path = JoinPath(dir, "cameras.bin");
  VLOC_ASSIGN_OR_RETURN(const std::string camera_bytes, ReadFile(cameras_path));
  BinaryReader cameras(camera_bytes, cameras_path);
  uint64_t num_cameras = 0;
  if (!cameras.Read(&num_cameras)) return cameras.Truncated("camera count", 0);
  for (uint64_t c = 0; c < num_cameras; ++c) {
    int32_t id = 0, model_id = 0;
    uint64_t width = 0, height = 0;
    if (!cameras.Read(&id) || !cameras.Read(&model_id) || !cameras.Read(&width) || !cameras.Read(&height)) {
      return cameras.Truncated("camera", c);
    }
    if (model_id < 0 || model_id >= kNumModels) {
      return DataLoss(cameras_path + ": camera " + std::to_string(c) + " has unknown model id " +
                      std::to_string(model_id));
    }
    std::vector<double> params(kModels[model_id].num_params);
    for (double& p : params) {
      if (!cameras.Read(&p)) return cameras.Truncated("camera", c);
    }
    Result<Camera> camera = MakeCamera(model_id, static_cast<long long>(std::min<uint64_t>(width, 1u << 30)),
                                       static_cast<long long>(std::min<uint64_t>(height, 1u << 30)), params);
    if (!camera.ok()) return InvalidArgument(cameras_path + ": camera " + std::to_string(id) + ": " + camera.status().message());
    model.cameras.emplace(static_cast<uint32_t>(id), *camera);
  }
  const std::string images_path = JoinPath(dir, "images.bin");
  VLOC_ASSIGN_OR_RETURN(const std::string image_bytes, ReadFile(images_path));
  BinaryReader images(image_bytes, images_path);
  uint64_t num_images = 0;
  if (!images.Read(&num_images)) return images.Truncated("image count", 0);
  for (uint64_t n = 0; n < num_images; ++n) {
    int32_t image_id = 0, camera_id = 0;
    double v[7];
    ColmapImage image;
    bool ok = images.Read(&image_id);
    for (double& x : v) ok = ok && images.Read(&x);
    ok = ok && images.Read(&camera_id) && images.ReadString(&image.name);
    uint64_t num_points = 0;
    ok = ok && images.Read(&num_points);
    // 24 bytes per 2D point: the count cannot exceed what is left.
    if (!ok || num_points > images.remaining() / 24) return images.Truncated("image", n);
    image.image_id = static_cast<uint32_t>(image_id);
    image.camera_id = static_cast<uint32_t>(camera_id);
    if (!PoseFrom(v, &image.cam_from_world)) {
      return DataLoss(images_path + ": image " + std::to_string(n) + ": " + kBadPose);
    }
    image.points2d.reserve(num_points);
    for (uint64_t k = 0; k < num_points; ++k) {
      double x = 0, y = 0;
      int64_t id = -1;
      if (!images.Read(&x) || !images.Read(&y) || !images.Read(&id)) return images.Truncated("image", n);
      image.points2d.emplace_back(x - 0.5, y - 0.5);
      image.point3d_ids.push_back(id);
    }
    model.images.push_back(std::move(image));
  }
  const std::string points_path = JoinPath(dir, "points3D.bin");
  if (FileExists(points_path)) {
    VLOC_ASSIGN_OR_RETURN(const std::string point_bytes, ReadFile(points_path));
    BinaryReader points(point_bytes, points_path);
    uint64_t num_points = 0;
    if (!points.Read(&num_points)) return points.Truncated("point count", 0);
    if (num_points > points.remaining() / 43) return points.Truncated("point count", 0);
    for (uint64_t n = 0; n < num_points; ++n) {
      ColmapPoint point;
      uint8_t rgb[3];
      uint64_t track_length = 0;
      bool ok = points.Read(&point.point3d_id);
      for (int k = 0; k < 3; ++k) ok = ok && points.Read(&point.position[k]);
      for (uint8_t& c : rgb) ok = ok && points.Read(&c);
      ok = ok && points.Read(&point.error) && points.Read(&track_length);
      if (!ok || track_length > points.remaining() / 8) return points.Truncated("point", n);
      for (uint64_t k = 0; k < track_length; ++k) {
        int32_t image_id = 0, index = 0;
        if (!points.Read(&image_id) || !points.Read(&index)) return points.Truncated("point", n);
        point.track.emplace_back(static_cast<uint32_t>(image_id), static_cast<uint32_t>(index));
      }
      model.points.push_back(std::move(point));
    }
  }
  SortImages(&model);
  VLOC_RETURN_IF_ERROR(CheckReferences(model, dir));
  return model;
}

Result<ColmapModel> ReadColmapModel(const std::string& dir) {
  if (!IsDirectory(dir)) return NotFound("COLMAP model folder " + dir + " does not exist");
  if (FileExists(JoinPath(dir, "cameras.bin"))) return ReadColmapModelBinary(dir);
  if (FileExists(JoinPath(dir, "cameras.txt"))) return ReadColmapModelText(dir);
  return NotFound(dir + ": no cameras.bin or cameras.txt (not a COLMAP sparse model folder)");
}

Status WriteColmapModelText(const ColmapModel& model, const std::string& dir) {
  std::ostringstream cameras;
  cameras.precision(17);
  cameras << "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  for (const auto& [id, camera] : model.cameras) {
    const char* name = camera.model() == CameraModelId::kPinhole ? "PINHOLE"
                       : camera.model() == CameraModelId::kRadTan ? "OPENCV"
                                                                  : "OPENCV_FISHEYE";
    std::vector<double> p = camera.params();
    p[2] += 0.5;
    p[3] += 0.5;
    if (camera.model() == CameraModelId::kPinhole) p.resize(4);
    cameras << id << " " << name << " " << camera.width() << " " << camera.height();
    for (double v : p) cameras << " " << v;
    cameras << "\n";
  }
  std::ostringstream images;
  images.precision(17);
  images << "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  for (const ColmapImage& image : model.images) {
    const Eigen::Quaterniond& q = image.cam_from_world.rotation;
    const Eigen::Vector3d& t = image.cam_from_world.translation;
    images << image.image_id << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << " " << t.x()
           << " " << t.y() << " " << t.z() << " " << image.camera_id << " " << image.name << "\n";
    for (size_t k = 0; k < image.points2d.size(); ++k) {
      if (k > 0) images << " ";
      const int64_t id = k < image.point3d_ids.size() ? image.point3d_ids[k] : -1;
      images << image.points2d[k].x() + 0.5 << " " << image.points2d[k].y() + 0.5 << " " << id;
    }
    images << "\n";
  }
  std::ostringstream points;
  points.precision(17);
  points << "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  for (const ColmapPoint& p : model.points) {
    points << p.point3d_id << " " << p.position.x() << " " << p.position.y() << " " << p.position.z()
           << " 128 128 128 " << p.error;
    for (const auto& [image, index] : p.track) points << " " << image << " " << index;
    points << "\n";
  }
  VLOC_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(dir, "cameras.txt"), cameras.str()));
  VLOC_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(dir, "images.txt"), images.str()));
  return WriteFileAtomically(JoinPath(dir, "points3D.txt"), points.str());
}

}  // namespace vloc
