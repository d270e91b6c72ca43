#include "vloc/viz/trajectory_plots.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "vloc/viz/plot.h"

namespace vloc::viz {
namespace {

// Colour-blind-safe pair (Okabe-Ito) plus neutral tones.
constexpr Color kGroundTruthColor{90, 90, 90};
constexpr Color kEstimateColor{0, 114, 178};
constexpr Color kErrorColor{213, 94, 0};
constexpr Color kRmseColor{0, 158, 115};
constexpr Color kMeanColor{204, 121, 167};
constexpr Color kMedianColor{86, 180, 233};

constexpr Color kMapPointColor{185, 185, 185};
constexpr Color kMapGroundTruthColor{25, 25, 25};  // dark, apart from the grey points
constexpr std::array<Color, 6> kEstimatePalette = {Color{0, 114, 178}, Color{213, 94, 0},
                                                   Color{0, 158, 115}, Color{204, 121, 167},
                                                   Color{230, 159, 0}, Color{86, 180, 233}};

// Map points beyond the ground truth's bounding box by more than this fraction of its larger
// extent (and kMinClipMargin_m) are not drawn; at most kMaxMapPoints of the rest are.
constexpr double kClipMarginFraction = 0.2;
constexpr double kMinClipMargin_m = 1.0;
constexpr size_t kMaxMapPoints = 20000;

// A time gap longer than this many median sampling intervals breaks the line (lost tracking,
// missing ground truth), instead of bridging it with a straight segment.
constexpr double kGapFactor = 10.0;

double GapThreshold(const std::vector<double>& stamps) {
  std::vector<double> steps;
  for (size_t k = 1; k < stamps.size(); ++k) steps.push_back(std::abs(stamps[k] - stamps[k - 1]));
  if (steps.empty()) return INFINITY;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const double median = steps[steps.size() / 2];
  return median > 0.0 ? kGapFactor * median : INFINITY;
}

// Appends `point`, after a break (a NaN point) when its time is far from the previous one.
void AppendWithGaps(const Eigen::Vector2d& point, double stamp, double* previous_stamp,
                    double gap_s, std::vector<Eigen::Vector2d>* points) {
  if (!points->empty() && std::abs(stamp - *previous_stamp) > gap_s) {
    points->emplace_back(NAN, NAN);
  }
  points->push_back(point);
  *previous_stamp = stamp;
}

Series TopViewSeries(const Trajectory& trajectory, int axis_a, int axis_b, const std::string& label,
                     const Color& color) {
  Series series;
  series.label = label;
  series.color = color;
  series.mark_start = true;
  std::vector<double> stamps;
  for (const StampedPose& pose : trajectory) stamps.push_back(pose.timestamp_s);
  const double gap_s = GapThreshold(stamps);
  double previous_stamp = 0.0;
  series.points.reserve(trajectory.size());
  for (const StampedPose& pose : trajectory) {
    const Eigen::Vector3d& p = pose.world_from_cam.translation;
    AppendWithGaps({p(axis_a), p(axis_b)}, pose.timestamp_s, &previous_stamp, gap_s,
                   &series.points);
  }
  return series;
}

Series HorizontalLine(double y, double x0, double x1, const std::string& label, const Color& color) {
  Series series;
  series.label = label;
  series.color = color;
  series.style = LineStyle::kDashed;
  series.thickness_px = 2;
  series.points = {Eigen::Vector2d(x0, y), Eigen::Vector2d(x1, y)};
  return series;
}

// The map points inside the clip box around `gt` (on axes a and b), evenly subsampled to at most
// kMaxMapPoints, as grey dots. Precondition: `gt` is not empty.
Series MapPointSeries(const std::vector<Eigen::Vector3d>& map_points, const Trajectory& gt,
                      int axis_a, int axis_b) {
  Eigen::Vector2d low = Eigen::Vector2d::Constant(INFINITY);
  Eigen::Vector2d high = Eigen::Vector2d::Constant(-INFINITY);
  for (const StampedPose& pose : gt) {
    const Eigen::Vector3d& p = pose.world_from_cam.translation;
    low = low.cwiseMin(Eigen::Vector2d(p(axis_a), p(axis_b)));
    high = high.cwiseMax(Eigen::Vector2d(p(axis_a), p(axis_b)));
  }
  const double margin = std::max(kClipMarginFraction * (high - low).maxCoeff(), kMinClipMargin_m);
  low.array() -= margin;
  high.array() += margin;
  std::vector<Eigen::Vector2d> inside;
  inside.reserve(map_points.size());
  for (const Eigen::Vector3d& p : map_points) {
    const Eigen::Vector2d q(p(axis_a), p(axis_b));
    if ((q.array() >= low.array()).all() && (q.array() <= high.array()).all()) inside.push_back(q);
  }
  const size_t stride = std::max<size_t>(1, (inside.size() + kMaxMapPoints - 1) / kMaxMapPoints);
  Series series;
  series.color = kMapPointColor;
  series.style = LineStyle::kNone;
  series.dot_radius_px = 1;
  series.points.reserve(inside.size() / stride + 1);
  for (size_t k = 0; k < inside.size(); k += stride) series.points.push_back(inside[k]);
  series.label = "map points";
  if (series.points.size() < map_points.size()) {
    series.label += " (" + std::to_string(series.points.size()) + " of " +
                    std::to_string(map_points.size()) + " drawn)";
  }
  return series;
}

// Equal-aspect options labelled "<axis><frame> [m]", 1000 px high.
PlotOptions TopViewOptions(int axis_a, int axis_b, const std::string& frame,
                           const std::string& title, int width_px) {
  static constexpr std::array<const char*, 3> kAxisNames = {"x", "y", "z"};
  PlotOptions options;
  options.title = title;
  options.x_label = kAxisNames[axis_a] + frame + " [m]";
  options.y_label = kAxisNames[axis_b] + frame + " [m]";
  options.equal_aspect = true;
  options.width_px = width_px;
  options.height_px = 1000;
  return options;
}

std::string WithValue(const char* name, double value, const std::string& unit) {
  char text[96];
  std::snprintf(text, sizeof(text), "%s %.4g %s", name, value, unit.c_str());
  return text;
}

}  // namespace

std::pair<int, int> LargestExtentAxes(const Trajectory& trajectory) {
  if (trajectory.empty()) return {0, 1};
  Eigen::Vector3d low = trajectory.front().world_from_cam.translation;
  Eigen::Vector3d high = low;
  for (const StampedPose& pose : trajectory) {
    low = low.cwiseMin(pose.world_from_cam.translation);
    high = high.cwiseMax(pose.world_from_cam.translation);
  }
  const Eigen::Vector3d extent = high - low;
  // Drop the axis of least extent (the earliest one on ties keeps x-y for planar paths).
  int smallest = 2;
  for (int axis = 1; axis >= 0; --axis) {
    if (extent(axis) < extent(smallest)) smallest = axis;
  }
  if (smallest == 0) return {1, 2};
  if (smallest == 1) return {0, 2};
  return {0, 1};
}

Status WriteTrajectoryTopViewPng(const std::string& path, const Trajectory& gt,
                                 const Trajectory& est_aligned, const std::string& title) {
  const auto [axis_a, axis_b] = LargestExtentAxes(gt.empty() ? est_aligned : gt);
  return WriteLinePlotPng(
      path,
      {TopViewSeries(gt, axis_a, axis_b, "ground truth", kGroundTruthColor),
       TopViewSeries(est_aligned, axis_a, axis_b, "estimate (aligned)", kEstimateColor)},
      TopViewOptions(axis_a, axis_b, "", title, 1100));
}

Status WriteMapTopViewPng(const std::string& path, const std::vector<Eigen::Vector3d>& map_points,
                          const Trajectory& gt,
                          const std::vector<std::pair<std::string, Trajectory>>& estimates,
                          const std::string& title) {
  if (gt.empty()) {
    return InvalidArgument("map top view " + path + ": the ground truth has no poses");
  }
  const auto [axis_a, axis_b] = LargestExtentAxes(gt);
  std::vector<Series> series;
  if (!map_points.empty()) series.push_back(MapPointSeries(map_points, gt, axis_a, axis_b));
  series.push_back(TopViewSeries(gt, axis_a, axis_b, "ground truth", kMapGroundTruthColor));
  // Wider than the estimates drawn on top, so that an estimate on the ground truth shows as a
  // coloured line inside a dark band instead of hiding it.
  series.back().thickness_px = 6;
  for (size_t i = 0; i < estimates.size(); ++i) {
    series.push_back(
        TopViewSeries(estimates[i].second, axis_a, axis_b, estimates[i].first, EstimateColor(i)));
  }
  return WriteLinePlotPng(path, series,
                          TopViewOptions(axis_a, axis_b, " in the map frame", title, 1200));
}

Color EstimateColor(size_t index) { return kEstimatePalette[index % kEstimatePalette.size()]; }

Status WriteErrorOverTimePng(const std::string& path, const std::vector<double>& timestamps_s,
                             const std::vector<double>& errors, const ErrorStatistics& stats,
                             const std::string& title, const std::string& y_label,
                             const std::string& unit) {
  VLOC_CHECK(timestamps_s.size() == errors.size() && !errors.empty())
      << "error plot needs one timestamp per error";
  Series error_series;
  error_series.label = "error";
  error_series.color = kErrorColor;
  error_series.thickness_px = 1;
  error_series.points.reserve(errors.size());
  const double gap_s = GapThreshold(timestamps_s);
  double previous_stamp = 0.0;
  for (size_t k = 0; k < errors.size(); ++k) {
    AppendWithGaps({timestamps_s[k] - timestamps_s.front(), errors[k]}, timestamps_s[k],
                   &previous_stamp, gap_s, &error_series.points);
  }
  const auto [t_min, t_max] = std::minmax_element(timestamps_s.begin(), timestamps_s.end());
  const double t0 = *t_min - timestamps_s.front();
  const double t1 = *t_max - timestamps_s.front();
  PlotOptions options;
  options.title = title;
  options.x_label = "time since the first pair [s]";
  options.y_label = y_label;
  options.y_from_zero = true;
  options.width_px = 1400;
  options.height_px = 700;
  return WriteLinePlotPng(
      path,
      {error_series,
       HorizontalLine(stats.rmse, t0, t1, WithValue("rmse", stats.rmse, unit), kRmseColor),
       HorizontalLine(stats.mean, t0, t1, WithValue("mean", stats.mean, unit), kMeanColor),
       HorizontalLine(stats.median, t0, t1, WithValue("median", stats.median, unit), kMedianColor)},
      options);
}

}  // namespace vloc::viz
