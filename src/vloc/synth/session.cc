#include "vloc/synth/session.h"

#include <algorithm>
#include <cmath>

#include "vloc/synth/random.h"
#include "vloc/synth/texture.h"

namespace vloc::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Point and unit tangent at arc length s on the rounded rectangle, counter-clockwise from the
// start of the south straight.
void LoopPoint(const DrivingLoop& loop, double s, Eigen::Vector2d* point, Eigen::Vector2d* tangent) {
  const double r = loop.corner_radius;
  const double sx = loop.x_max - loop.x_min - 2 * r, sy = loop.y_max - loop.y_min - 2 * r;
  const double arc = 0.5 * kPi * r;
  const double length = 2 * (sx + sy) + 4 * arc;
  s = std::fmod(s, length);
  if (s < 0) s += length;
  // Straights and corners in order: S straight (+x), SE corner, E straight (+y), NE, N (-x), NW,
  // W (-y), SW.
  const Eigen::Vector2d starts[4] = {{loop.x_min + r, loop.y_min}, {loop.x_max, loop.y_min + r},
                                     {loop.x_max - r, loop.y_max}, {loop.x_min, loop.y_max - r}};
  const Eigen::Vector2d dirs[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  const double lengths[4] = {sx, sy, sx, sy};
  for (int k = 0; k < 4; ++k) {
    if (s <= lengths[k]) {
      *point = starts[k] + s * dirs[k];
      *tangent = dirs[k];
      return;
    }
    s -= lengths[k];
    if (s <= arc) {
      const Eigen::Vector2d left(-dirs[k].y(), dirs[k].x());
      const Eigen::Vector2d centre = starts[k] + lengths[k] * dirs[k] + r * left;
      const double a = s / r;  // turned angle
      *point = centre - r * std::cos(a) * left + r * std::sin(a) * dirs[k];
      *tangent = std::cos(a) * dirs[k] + std::sin(a) * left;
      return;
    }
    s -= arc;
  }
  *point = starts[0];
  *tangent = dirs[0];
}

// Smooth noise in [-1, 1] over time, from value noise along one axis.
double Wobble(std::uint64_t seed, double t, double period_s) {
  return ValueNoise(seed, static_cast<float>(t / period_s), 0.5f, 1 << 20, 1);
}

}  // namespace

double LoopLength(const DrivingLoop& loop) {
  const double r = loop.corner_radius;
  return 2 * (loop.x_max - loop.x_min - 2 * r) + 2 * (loop.y_max - loop.y_min - 2 * r) + 2 * kPi * r;
}

std::vector<std::string> KnownSessionNames() {
  return {"day", "night", "dusk", "season", "fog"};
}

Result<SessionSpec> MakeSessionSpec(const std::string& name) {
  SessionSpec spec;
  spec.name = name;
  std::string base = name;
  const std::string suffix = "_reverse";
  if (base.size() > suffix.size() && base.compare(base.size() - suffix.size(), suffix.size(), suffix) == 0) {
    base = base.substr(0, base.size() - suffix.size());
    spec.reversed = true;
  }
  Lighting& l = spec.lighting;
  SensorModel& c = spec.sensor;
  if (base == "day") {
    l.ambient = Eigen::Vector3d::Constant(0.10);
    l.sky = Eigen::Vector3d(0.55, 0.6, 0.7) * 1.6;
    l.sun_direction = Eigen::Vector3d(0.55, -0.75, 0.38).normalized();
    l.sun_color = Eigen::Vector3d(1.0, 0.96, 0.88) * 4.0;
    l.lamp_color = Eigen::Vector3d(0.9, 0.95, 1.0) * 2.5;
    l.background = Eigen::Vector3d(1.6, 1.8, 2.2);
    c.exposure = 4.0;
    spec.lateral_offset_m = 0.0;
  } else if (base == "night") {
    l.ambient = Eigen::Vector3d::Constant(0.004);
    l.sky = Eigen::Vector3d::Zero();
    l.sun_color = Eigen::Vector3d::Zero();
    l.lamp_color = Eigen::Vector3d(1.0, 0.62, 0.28) * 2.5;
    l.lamp_groups_on = {true, false, true};
    l.lamp_tube_radiance = Eigen::Vector3d(1.0, 0.7, 0.4) * 4.0;
    l.background = Eigen::Vector3d(0.005, 0.006, 0.012);
    c.exposure = 10.0;
    c.read_noise = 4.0;
    c.shot_noise = 0.6;
    spec.motion_blur_samples = 3;
    spec.exposure_time_s = 0.025;
    spec.lateral_offset_m = 0.7;
  } else if (base == "dusk") {
    l.ambient = Eigen::Vector3d(0.05, 0.045, 0.06);
    l.sky = Eigen::Vector3d(0.35, 0.25, 0.35);
    l.sun_direction = Eigen::Vector3d(1.0, -0.15, 0.12).normalized();
    l.sun_color = Eigen::Vector3d(1.0, 0.45, 0.18) * 3.0;
    l.lamp_color = Eigen::Vector3d(1.0, 0.85, 0.6) * 1.5;
    l.lamp_groups_on = {true, true, false};
    l.background = Eigen::Vector3d(0.9, 0.5, 0.35);
    l.fog_color = Eigen::Vector3d(0.25, 0.18, 0.16);
    l.fog_density_per_m = 0.02;
    c.exposure = 6.0;
    c.white_balance = Eigen::Vector3d(1.12, 0.95, 0.75);
    c.contrast = 0.55;
    c.black_level = 0.12;
    c.read_noise = 1.5;
    c.shot_noise = 0.1;
    spec.lateral_offset_m = -0.6;
  } else if (base == "season") {
    spec.world_variant = 1;
    // Low winter sun from the south-south-east: shadows and lit patches elsewhere than by day.
    l.ambient = Eigen::Vector3d::Constant(0.10);
    l.sky = Eigen::Vector3d(0.8, 0.85, 0.9) * 1.0;
    l.sun_direction = Eigen::Vector3d(-0.25, -0.9, 0.28).normalized();
    l.sun_color = Eigen::Vector3d(1.0, 0.97, 0.92) * 3.5;
    l.lamp_color = Eigen::Vector3d(1.0, 1.0, 1.0) * 2.0;
    l.lamp_groups_on = {false, true, true};  // another circuit than at night is off
    l.background = Eigen::Vector3d(1.3, 1.35, 1.4);
    c.exposure = 3.5;
    c.white_balance = Eigen::Vector3d(0.92, 1.0, 1.08);
    spec.lateral_offset_m = 0.4;
  } else if (base == "fog") {
    l.ambient = Eigen::Vector3d::Constant(0.15);
    l.sky = Eigen::Vector3d(0.7, 0.72, 0.75);
    l.sun_color = Eigen::Vector3d::Zero();
    l.lamp_color = Eigen::Vector3d(1.0, 0.95, 0.9) * 2.0;
    l.background = Eigen::Vector3d(0.3, 0.31, 0.33);
    l.fog_color = Eigen::Vector3d(0.3, 0.31, 0.33);
    l.fog_density_per_m = 0.09;
    c.exposure = 4.0;
    c.read_noise = 1.5;
    spec.exposure_variation = 0.35;
    spec.lateral_offset_m = -0.9;
  } else {
    std::string known;
    for (const std::string& n : KnownSessionNames()) known += (known.empty() ? "" : ", ") + n;
    return InvalidArgument("unknown synth session '" + name + "' (known: " + known +
                           ", each also with the suffix _reverse)");
  }
  return spec;
}

Trajectory MakeTrajectory(const DrivingLoop& loop, const TrajectoryOptions& options) {
  Trajectory trajectory;
  const double length = LoopLength(loop);
  const std::uint64_t seed = options.seed;
  const size_t laps = std::max<size_t>(1, options.lap_offsets_m.size());
  for (int i = 0; i < options.num_frames; ++i) {
    const double t = i / options.fps;
    const double distance = t * options.speed_mps;
    // Lap offsets blend over the first 15 m of each lap (smoothstep), so the path is smooth.
    const int lap = static_cast<int>(distance / length);
    const double into = distance - lap * length;
    const double previous = options.lap_offsets_m.empty() ? 0.0 : options.lap_offsets_m[(lap + laps - 1) % laps];
    const double current = options.lap_offsets_m.empty() ? 0.0 : options.lap_offsets_m[lap % laps];
    const double blend = lap == 0 ? 1.0 : std::clamp(into / 15.0, 0.0, 1.0);
    const double smooth = blend * blend * (3 - 2 * blend);
    double offset = previous + (current - previous) * smooth;
    offset += 0.15 * Wobble(seed + 1, t, 4.0);
    Eigen::Vector2d point, tangent;
    LoopPoint(loop, options.reversed ? -distance : distance, &point, &tangent);
    if (options.reversed) tangent = -tangent;
    const Eigen::Vector2d left(-tangent.y(), tangent.x());
    const Eigen::Vector2d position = point + offset * left;
    const double yaw = 0.035 * Wobble(seed + 2, t, 3.0);
    const double pitch = 0.025 * Wobble(seed + 3, t, 2.5);
    const double roll = 0.01 * Wobble(seed + 4, t, 2.0);
    const double height = options.camera_height_m + 0.03 * Wobble(seed + 5, t, 1.5);
    // Camera axes in the world (z up): forward along the tangent, x right, y down.
    const Eigen::Vector3d forward(tangent.x(), tangent.y(), 0.0);
    const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d down = forward.cross(right);
    Eigen::Matrix3d world_from_level;
    world_from_level.col(0) = right;
    world_from_level.col(1) = down;
    world_from_level.col(2) = forward;
    // Yaw about the camera's y (down) axis, pitch about x, roll about z.
    const Eigen::Matrix3d wobble = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
    StampedPose pose;
    pose.timestamp_s = t;
    pose.world_from_cam = Rigid3d(Eigen::Quaterniond(world_from_level * wobble),
                                  Eigen::Vector3d(position.x(), position.y(), height));
    trajectory.push_back(pose);
  }
  return trajectory;
}

}  // namespace vloc::synth
