#pragma once

// The pictures of a trajectory evaluation (vloc eval --plot, vloc eval plot):
//   - a top view of the ground truth and the aligned estimate, on the two world axes along which
//     the ground truth extends most (x-y for a ground vehicle, whatever it is for a hand-held
//     camera), same scale on both axes, start points marked;
//   - the per-pair error over time, with its RMSE, mean and median as dashed lines;
//   - a top view of a localized run: the prior map's points, the ground truth and any number of
//     named estimates, all in the map frame, on the ground truth's axes as above.
// Lines break where the timestamps jump by more than 10 median sampling intervals (lost tracking),
// rather than bridging the gap with a straight segment.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "vloc/eval/statistics.h"
#include "vloc/geometry/trajectory.h"
#include "vloc/util/status.h"
#include "vloc/viz/plot.h"

namespace vloc::viz {

// Indices (0 = x, 1 = y, 2 = z) of the two axes with the largest extent of `trajectory`, in
// increasing order; (0, 1) for an empty trajectory.
std::pair<int, int> LargestExtentAxes(const Trajectory& trajectory);

// Top view PNG of `gt` and `est_aligned` (both in the ground-truth frame, metres). Fails as
// WriteLinePlotPng does.
Status WriteTrajectoryTopViewPng(const std::string& path, const Trajectory& gt,
                                 const Trajectory& est_aligned, const std::string& title);

// Errors against seconds since `timestamps_s[0]`. Precondition: equally long, non-empty lists
// (checked); `stats` their statistics. `y_label` names the error and its unit, `unit` follows the
// statistics in the legend ("m", "deg").
Status WriteErrorOverTimePng(const std::string& path, const std::vector<double>& timestamps_s,
                             const std::vector<double>& errors, const ErrorStatistics& stats,
                             const std::string& title, const std::string& y_label,
                             const std::string& unit);

// Top view PNG of a localized run, everything in the map frame (metres) and nothing aligned: the
// map's points as small grey dots, `gt` and each of `estimates` (name, trajectory) as a line of
// its own colour (EstimateColor(i)), listed in the legend. The axes are LargestExtentAxes(gt),
// same scale on both.
//
// Map points farther than 20 % of the ground truth's larger extent (at least 1 m) beyond its
// bounding box on the two axes drawn are left out, so that outliers do not shrink the picture
// (the axis looked along does not change the scale and is not clipped); of the rest, at most
// 20,000 are drawn, evenly subsampled, and the legend says how many. Estimates are drawn whole.
// InvalidArgument when `gt` is empty; otherwise fails as WriteLinePlotPng does.
Status WriteMapTopViewPng(const std::string& path, const std::vector<Eigen::Vector3d>& map_points,
                          const Trajectory& gt,
                          const std::vector<std::pair<std::string, Trajectory>>& estimates,
                          const std::string& title);

// Colour of the `index`-th estimate in WriteMapTopViewPng: colour-blind-safe (Okabe-Ito), cycling
// after six.
Color EstimateColor(size_t index);

}  // namespace vloc::viz
