#pragma once

// Estimates a camera's rolling-shutter readout from a recording, without ground truth
// (`vloc odometry estimate-readout`):
//   1. the odometry runs once, single-threaded, at a reference readout, and keeps its final local
//      map (keyframes with their keypoints as detected, associations, points) and trajectory;
//   2. each keyframe's angular velocity is taken from the trajectory (central difference of the
//      frames before and after it), not from the tracker, whose estimate absorbs part of the
//      readout it tracked with;
//   3. for each readout of a grid, the map is adjusted anew with the keypoints placed at that
//      readout (tracking/readout_fit.h), and the truncated residual recorded; then, up to
//      `refine_evaluations` times, the vertex of the parabola through the best readout and its
//      neighbours is tried;
//   4. the pass's estimate is the readout of least residual. The associations were found and
//      gated by tracking at the reference readout, which pulls the estimate towards it (TUM
//      fr1_rpy: reference 0 -> 12.2 ms, 20 -> 26.5, 26.5 -> 27.8), so the whole is repeated with
//      the reference at the previous estimate until it moves less than converged_ms (at most
//      `passes` runs): the estimate is the readout that tracking at it confirms.
// Why not a whole odometry run per readout: on TUM fr1_rpy the local BAs' residual of such runs
// (OdometryResult::local_ba_residuals, 0-40 ms) scattered by 0.01 px from run to run, as much as
// the readout changed it; with the associations held the residual is smooth in the readout.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "vloc/dataset/sequence.h"
#include "vloc/optim/bundle_adjustment.h"
#include "vloc/pipeline/odometry_pipeline.h"
#include "vloc/util/status.h"

namespace vloc::pipeline {

struct ReadoutEstimationOptions {
  // Candidate readouts in milliseconds: >= 0, < 1000, at least three, distinct, in any order.
  std::vector<double> grid_ms = {0, 5, 10, 15, 20, 25, 30, 35, 40};
  int refine_evaluations = 4;  // parabola steps after the grid (0: the grid's best)
  // A vertex nearer than this to a readout already tried ends the refinement.
  double min_step_ms = 0.1;
  // Readout of the first reference run; < 0: the odometry options' (and so the calibration's).
  double reference_readout_ms = -1.0;
  int passes = 4;  // reference runs at most; each after the first at the previous estimate
  double converged_ms = 1.0;  // a pass whose estimate is this near its reference ends the search
  // The adjustment of the whole map per readout (more iterations than a local BA: the residual
  // must be that of a converged fit to compare readouts).
  optim::BundleOptions bundle = [] {
    optim::BundleOptions b;
    b.robust_iterations = 10;
    b.inlier_iterations = 20;
    return b;
  }();
  Status Validate() const;
};

// The map's fit at one readout.
struct ReadoutSample {
  double readout_ms = 0.0;
  optim::BundleResidualStats residuals;
  bool refinement = false;  // a parabola vertex, not a grid point
};

// One reference run and the fits of its map.
struct ReadoutPass {
  double reference_readout_ms = 0.0;
  int tracked_frames = 0;  // frames with a pose from tracking
  int losses = 0;
  int keyframes = 0;       // in the final map, adjusted
  int points = 0;
  std::vector<ReadoutSample> samples;  // in the order they were fitted
  double readout_ms = 0.0;             // the sample of least residual
  bool at_grid_end = false;            // that sample is the lowest or highest of the grid
};

struct ReadoutEstimate {
  std::vector<ReadoutPass> passes;
  double readout_ms = 0.0;  // the last pass's
  bool converged = false;   // the last pass's estimate is within converged_ms of its reference
};

// Frame `index` of the recording, 0 <= index < num_frames (e.g. Sequence::LoadFrame).
using FrameSource = std::function<Result<Frame>(size_t index)>;
// Progress: `stage` (e.g. "odometry at 20 ms"), items done of `total` in it.
using ReadoutProgress = std::function<void(const std::string& stage, size_t done, size_t total)>;

// `options`: the odometry to run (made single-threaded; its readout is the reference's). Fails
// when the options are invalid, a frame fails to load or does not fit the calibration, or the
// reference run leaves fewer than two keyframes (kInvalidArgument: nothing to fit).
Result<ReadoutEstimate> EstimateReadout(const OdometryOptions& options,
                                        const SequenceCalibration& calibration, SensorType sensor,
                                        size_t num_frames, const FrameSource& frames,
                                        const ReadoutEstimationOptions& estimation,
                                        const ReadoutProgress& progress = {});

// The vertex of the parabola through (x[i], y[i]), i = 0..2, x increasing; empty when y[1] is
// above y[0] or y[2], or all three are equal.
std::optional<double> ParabolaMinimum(const double x[3], const double y[3]);

}  // namespace vloc::pipeline
