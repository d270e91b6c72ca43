#include "vloc/dataset/trajectory_io.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <vector>

#include "vloc/dataset/internal/text_parsing.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

using internal::LineError;

constexpr double kMinQuaternionNorm = 1e-6;

// A quaternion from (x, y, z, w), normalised; false when its norm is (near) zero.
bool MakeUnitQuaternion(double x, double y, double z, double w, Eigen::Quaterniond* q) {
  const Eigen::Quaterniond raw(w, x, y, z);
  const double norm = raw.norm();
  if (!(norm > kMinQuaternionNorm)) return false;
  *q = Eigen::Quaterniond(raw.coeffs() / norm);
  return true;
}

std::string FieldCountMessage(size_t got, const std::string& expected) {
  return "expected " + expected + " fields, got " + std::to_string(got);
}

Status CheckIncreasing(const std::string& path, int line, const Trajectory& trajectory,
                       double timestamp_s) {
  if (!trajectory.empty() && timestamp_s < trajectory.back().timestamp_s) {
    char message[160];
    std::snprintf(message, sizeof(message), "timestamp %.9f is before the previous one (%.9f)",
                  timestamp_s, trajectory.back().timestamp_s);
    return LineError(path, line, message);
  }
  return Status::Ok();
}

Result<Trajectory> ReadTum(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  Trajectory trajectory;
  trajectory.reserve(lines.size());
  std::vector<double> v;
  std::string bad;
  for (const TextLine& line : lines) {
    const std::vector<std::string> fields = SplitFields(line.text, " \t");
    if (fields.size() != 8) {
      return LineError(path, line.number,
                       FieldCountMessage(fields.size(), "8 (t tx ty tz qx qy qz qw)"));
    }
    if (!internal::ParseFiniteDoubles(fields, 0, 8, &v, &bad)) {
      return LineError(path, line.number, "'" + bad + "' is not a finite number");
    }
    StampedPose pose;
    pose.timestamp_s = v[0];
    VLOC_RETURN_IF_ERROR(CheckIncreasing(path, line.number, trajectory, pose.timestamp_s));
    if (!MakeUnitQuaternion(v[4], v[5], v[6], v[7], &pose.world_from_cam.rotation)) {
      return LineError(path, line.number, "quaternion has zero norm");
    }
    pose.world_from_cam.translation = Eigen::Vector3d(v[1], v[2], v[3]);
    trajectory.push_back(pose);
  }
  return trajectory;
}

Result<Trajectory> ReadEuroc(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  Trajectory trajectory;
  trajectory.reserve(lines.size());
  std::vector<double> v;
  std::string bad;
  for (const TextLine& line : lines) {
    const std::vector<std::string> fields = SplitFields(line.text, ", \t");
    if (fields.size() < 8) {
      return LineError(path, line.number,
                       FieldCountMessage(fields.size(), "at least 8 (ts_ns,px,py,pz,qw,qx,qy,qz)"));
    }
    int64_t timestamp_ns = 0;
    if (!internal::ParseTimestampNs(fields[0], &timestamp_ns)) {
      return LineError(path, line.number,
                       "'" + fields[0] + "' is not a timestamp in integer nanoseconds");
    }
    if (!internal::ParseFiniteDoubles(fields, 1, 7, &v, &bad)) {
      return LineError(path, line.number, "'" + bad + "' is not a finite number");
    }
    StampedPose pose;
    pose.timestamp_s = internal::NanosecondsToSeconds(timestamp_ns);
    VLOC_RETURN_IF_ERROR(CheckIncreasing(path, line.number, trajectory, pose.timestamp_s));
    // EuRoC order is qw, qx, qy, qz.
    if (!MakeUnitQuaternion(v[4], v[5], v[6], v[3], &pose.world_from_cam.rotation)) {
      return LineError(path, line.number, "quaternion has zero norm");
    }
    pose.world_from_cam.translation = Eigen::Vector3d(v[0], v[1], v[2]);
    trajectory.push_back(pose);
  }
  return trajectory;
}

Result<std::vector<double>> ReadKittiTimes(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  std::vector<double> times;
  times.reserve(lines.size());
  for (const TextLine& line : lines) {
    const std::vector<std::string> fields = SplitFields(line.text, " \t");
    double t = 0.0;
    if (fields.size() != 1) {
      return LineError(path, line.number, FieldCountMessage(fields.size(), "1 (seconds)"));
    }
    if (!internal::ParseFiniteDouble(fields[0], &t)) {
      return LineError(path, line.number, "'" + fields[0] + "' is not a finite number");
    }
    if (!times.empty() && t < times.back()) {
      return LineError(path, line.number, "timestamp is before the previous one");
    }
    times.push_back(t);
  }
  return times;
}

Result<Trajectory> ReadKitti(const std::string& path, const std::string& times_path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  std::vector<double> times;
  if (!times_path.empty()) {
    VLOC_ASSIGN_OR_RETURN(times, ReadKittiTimes(times_path));
    if (times.size() != lines.size()) {
      return ParseError(times_path + ": " + std::to_string(times.size()) + " timestamps for " +
                        std::to_string(lines.size()) + " poses in " + path);
    }
  }
  Trajectory trajectory;
  trajectory.reserve(lines.size());
  std::vector<double> v;
  std::string bad;
  for (size_t i = 0; i < lines.size(); ++i) {
    const TextLine& line = lines[i];
    const std::vector<std::string> fields = SplitFields(line.text, " \t");
    if (fields.size() != 12) {
      return LineError(path, line.number, FieldCountMessage(fields.size(), "12 (3x4 matrix)"));
    }
    if (!internal::ParseFiniteDoubles(fields, 0, 12, &v, &bad)) {
      return LineError(path, line.number, "'" + bad + "' is not a finite number");
    }
    Matrix3x4d matrix;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) matrix(r, c) = v[4 * r + c];
    }
    const Eigen::Matrix3d rotation = matrix.leftCols<3>();
    // A rotation far from SO(3) (e.g. all zeros) has no meaningful projection.
    if (!(std::abs(rotation.determinant()) > 1e-6)) {
      return LineError(path, line.number, "rotation part is singular");
    }
    StampedPose pose;
    pose.timestamp_s = times.empty() ? static_cast<double>(i) : times[i];
    pose.world_from_cam = Rigid3d::FromMatrix(matrix);
    trajectory.push_back(pose);
  }
  return trajectory;
}

namespace {

// One line a pose: `format` gets the time, then tx ty tz and the quaternion in `order`.
enum class QuaternionOrder { kXyzw, kWxyz };
template <typename Stamp>
std::string FormatPoses(const Trajectory& trajectory, std::string header, const char* format,
                        QuaternionOrder order, Stamp stamp) {
  char buffer[320];
  for (const StampedPose& pose : trajectory) {
    const Eigen::Quaterniond q = pose.world_from_cam.rotation.normalized();
    const Eigen::Vector3d& t = pose.world_from_cam.translation;
    const Eigen::Vector4d q_ordered = order == QuaternionOrder::kXyzw
                                          ? Eigen::Vector4d(q.x(), q.y(), q.z(), q.w())
                                          : Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    std::snprintf(buffer, sizeof(buffer), format, stamp(pose.timestamp_s), t.x(), t.y(), t.z(),
                  q_ordered[0], q_ordered[1], q_ordered[2], q_ordered[3]);
    header += buffer;
  }
  return header;
}

}  // namespace

constexpr char kTumPose[] = "%.9f %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n";
double Seconds(double seconds) { return seconds; }

std::string FormatTum(const Trajectory& trajectory) {
  return FormatPoses(trajectory, TumHeader(), kTumPose, QuaternionOrder::kXyzw, Seconds);
}

std::string FormatEuroc(const Trajectory& trajectory) {
  return FormatPoses(trajectory,
                     "#timestamp [ns],p_x [m],p_y [m],p_z [m],q_w [],q_x [],q_y [],q_z []\n",
                     "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", QuaternionOrder::kWxyz,
                     [](double seconds) {
                       const double whole = std::floor(seconds);
                       return static_cast<long long>(whole) * 1000000000LL +
                              std::llround((seconds - whole) * 1e9);
                     });
}

std::string FormatKitti(const Trajectory& trajectory) {
  std::string out;
  char buffer[32];
  for (const StampedPose& pose : trajectory) {
    const Matrix3x4d m = pose.world_from_cam.ToMatrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        std::snprintf(buffer, sizeof(buffer), "%.17g", m(r, c));
        out += buffer;
        out += (r == 2 && c == 3) ? '\n' : ' ';
      }
    }
  }
  return out;
}

}  // namespace

const char* TrajectoryFormatName(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kAuto:
      return "auto";
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kEuroc:
      return "euroc";
    case TrajectoryFormat::kKitti:
      return "kitti";
  }
  return "unknown";
}

Result<TrajectoryFormat> ParseTrajectoryFormatName(const std::string& name) {
  for (const TrajectoryFormat f : {TrajectoryFormat::kAuto, TrajectoryFormat::kTum,
                                   TrajectoryFormat::kEuroc, TrajectoryFormat::kKitti}) {
    if (name == TrajectoryFormatName(f)) return f;
  }
  return InvalidArgument("unknown trajectory format '" + name +
                         "' (expected auto, tum, euroc or kitti)");
}

Result<TrajectoryFormat> DetectTrajectoryFormat(const std::string& path) {
  VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
  if (lines.empty()) return ParseError(path + ": no poses, cannot detect the trajectory format");
  const TextLine& first = lines.front();
  if (first.text.find(',') != std::string::npos) {
    if (SplitFields(first.text, ", \t").size() >= 8) return TrajectoryFormat::kEuroc;
  } else {
    const size_t count = SplitFields(first.text, " \t").size();
    if (count == 8) return TrajectoryFormat::kTum;
    if (count == 12) return TrajectoryFormat::kKitti;
  }
  return LineError(path, first.number,
                   "not a TUM (8 fields), KITTI (12 fields) or EuRoC (CSV, >= 8 fields) pose line");
}

Result<Trajectory> ReadTrajectory(const std::string& path, TrajectoryFormat format,
                                  const std::string& times_path) {
  if (format == TrajectoryFormat::kAuto) {
    VLOC_ASSIGN_OR_RETURN(const std::vector<TextLine> lines, ReadTextLines(path, "#"));
    if (lines.empty()) return Trajectory{};
    VLOC_ASSIGN_OR_RETURN(format, DetectTrajectoryFormat(path));
  }
  if (!times_path.empty() && format != TrajectoryFormat::kKitti) {
    return InvalidArgument(path + ": a times file is only used with KITTI trajectories");
  }
  switch (format) {
    case TrajectoryFormat::kTum:
      return ReadTum(path);
    case TrajectoryFormat::kEuroc:
      return ReadEuroc(path);
    case TrajectoryFormat::kKitti:
      return ReadKitti(path, times_path);
    case TrajectoryFormat::kAuto:
      break;
  }
  return Internal("unreachable trajectory format");
}

Status WriteTrajectory(const std::string& path, const Trajectory& trajectory,
                       TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return WriteFileAtomically(path, FormatTum(trajectory));
    case TrajectoryFormat::kEuroc:
      return WriteFileAtomically(path, FormatEuroc(trajectory));
    case TrajectoryFormat::kKitti:
      return WriteFileAtomically(path, FormatKitti(trajectory));
    case TrajectoryFormat::kAuto:
      break;
  }
  return InvalidArgument(path + ": WriteTrajectory needs an explicit format, not auto");
}

std::string TumHeader() { return "# timestamp tx ty tz qx qy qz qw (world_from_cam)\n"; }

std::string FormatTumLine(const StampedPose& pose) {
  return FormatPoses({pose}, "", kTumPose, QuaternionOrder::kXyzw, Seconds);
}

Status WriteKittiTimes(const std::string& path, const Trajectory& trajectory) {
  std::string out;
  char buffer[64];
  for (const StampedPose& pose : trajectory) {
    std::snprintf(buffer, sizeof(buffer), "%.9f\n", pose.timestamp_s);
    out += buffer;
  }
  return WriteFileAtomically(path, out);
}

}  // namespace vloc
