#pragma once

// The two pictures of a trajectory evaluation (vloc eval --plot):
//   - a top view of the ground truth and the aligned estimate, on the two world axes along which
//     the ground truth extends most (x-y for a ground vehicle, whatever it is for a hand-held
//     camera), same scale on both axes, start points marked;
//   - the per-pair error over time, with its RMSE, mean and median as dashed lines.
// Lines break where the timestamps jump by more than 10 median sampling intervals (lost tracking),
// rather than bridging the gap with a straight segment.

#include <string>
#include <vector>

#include "vloc/eval/statistics.h"
#include "vloc/geometry/trajectory.h"
#include "vloc/util/status.h"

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

}  // namespace vloc::viz
