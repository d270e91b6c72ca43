#include "vloc/pipeline/readout_estimation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "vloc/tracking/readout_fit.h"

namespace vloc::pipeline {

Status ReadoutEstimationOptions::Validate() const {
  if (grid_ms.size() < 3) {
    return InvalidArgument("readout estimation: the grid needs >= 3 readouts");
  }
  for (const double r : grid_ms) {
    if (!(r >= 0.0 && r < 1000.0)) {
      return InvalidArgument("readout estimation: grid readouts must be in [0, 1000) ms, got " +
                             std::to_string(r));
    }
  }
  std::vector<double> sorted = grid_ms;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
    return InvalidArgument("readout estimation: the grid repeats a readout");
  }
  if (refine_evaluations < 0) {
    return InvalidArgument("readout estimation: refine_evaluations must be >= 0");
  }
  if (!(min_step_ms > 0.0)) return InvalidArgument("readout estimation: min_step_ms must be > 0");
  if (!(reference_readout_ms < 1000.0)) {
    return InvalidArgument("readout estimation: reference_readout_ms must be < 1000");
  }
  if (passes < 1) return InvalidArgument("readout estimation: passes must be >= 1");
  if (!(converged_ms > 0.0)) return InvalidArgument("readout estimation: converged_ms must be > 0");
  return bundle.Validate();
}

std::optional<double> ParabolaMinimum(const double x[3], const double y[3]) {
  if (!(x[0] < x[1] && x[1] < x[2]) || y[1] > y[0] || y[1] > y[2]) return std::nullopt;
  // Vertex of the interpolating parabola (Numerical Recipes, eq. 10.3.1).
  const double a = (x[1] - x[0]) * (y[1] - y[2]);
  const double b = (x[1] - x[2]) * (y[1] - y[0]);
  const double denominator = a - b;
  if (!(std::abs(denominator) > 0.0)) return std::nullopt;  // flat: no single minimum
  const double vertex = x[1] - 0.5 * ((x[1] - x[0]) * a - (x[1] - x[2]) * b) / denominator;
  return std::clamp(vertex, x[0], x[2]);
}

namespace {

std::string MsText(double ms) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f ms", ms);
  return text;
}

// Camera rate of each keyframe from the trajectory: the rotation from the frame before it to the
// frame after it over their time apart (one side at the ends of the recording).
tracking::KeyframeRates RatesFromTrajectory(const tracking::LocalMap& map,
                                            const OdometryResult& result) {
  std::map<size_t, size_t> position;  // frame index -> position in the trajectory
  for (size_t i = 0; i < result.outcomes.size(); ++i) {
    const tracking::FrameState state = result.outcomes[i].state;
    if (state != tracking::FrameState::kLost && state != tracking::FrameState::kNotInitialized) {
      position[result.outcomes[i].index] = i;
    }
  }
  tracking::KeyframeRates rates;
  for (const auto& [id, kf] : map.keyframes()) {
    const auto at = position.find(kf.frame_index);
    if (at == position.end()) continue;
    auto before = at;
    auto after = std::next(at);
    if (before != position.begin() && std::prev(before)->first + 1 == kf.frame_index) --before;
    if (after == position.end() || after->first != kf.frame_index + 1) after = at;
    if (before == after) continue;
    const StampedPose& a = result.trajectory[before->second];
    const StampedPose& b = result.trajectory[after->second];
    const double dt = b.timestamp_s - a.timestamp_s;
    if (!(dt > 0.0)) continue;
    // cam_b_from_cam_a = Exp(w * dt).
    const Rigid3d b_from_a = b.world_from_cam.Inverse() * a.world_from_cam;
    rates[id] = LogSO3(b_from_a.rotation) / dt;
  }
  return rates;
}

const ReadoutSample& Best(const std::vector<ReadoutSample>& samples) {
  return *std::min_element(samples.begin(), samples.end(),
                           [](const ReadoutSample& a, const ReadoutSample& b) {
                             return a.residuals.RmsPx() < b.residuals.RmsPx();
                           });
}

// The vertex of the parabola through the best sample and its nearest neighbours in readout, when
// they bracket it and it is new.
std::optional<double> NextReadout(const std::vector<ReadoutSample>& samples, double min_step_ms) {
  std::vector<const ReadoutSample*> sorted;
  for (const ReadoutSample& s : samples) sorted.push_back(&s);
  std::sort(sorted.begin(), sorted.end(), [](const ReadoutSample* a, const ReadoutSample* b) {
    return a->readout_ms < b->readout_ms;
  });
  const ReadoutSample* best = &Best(samples);
  const size_t i =
      static_cast<size_t>(std::find(sorted.begin(), sorted.end(), best) - sorted.begin());
  if (i == 0 || i + 1 == sorted.size()) return std::nullopt;
  const double x[3] = {sorted[i - 1]->readout_ms, sorted[i]->readout_ms, sorted[i + 1]->readout_ms};
  const double y[3] = {sorted[i - 1]->residuals.RmsPx(), sorted[i]->residuals.RmsPx(),
                       sorted[i + 1]->residuals.RmsPx()};
  const std::optional<double> vertex = ParabolaMinimum(x, y);
  if (!vertex) return std::nullopt;
  for (const ReadoutSample* s : sorted) {
    if (std::abs(s->readout_ms - *vertex) < min_step_ms) return std::nullopt;
  }
  return vertex;
}

Result<ReadoutPass> RunPass(double reference_ms, OdometryOptions options,
                            const SequenceCalibration& calibration, SensorType sensor,
                            size_t num_frames, const FrameSource& frames,
                            const ReadoutEstimationOptions& estimation,
                            const ReadoutProgress& progress) {
  options.frame.rolling_shutter_readout_ms = reference_ms;
  options.threaded = false;
  VLOC_ASSIGN_OR_RETURN(std::unique_ptr<OdometryPipeline> odometry,
                        OdometryPipeline::Create(options, calibration, sensor));
  ReadoutPass pass;
  pass.reference_readout_ms = reference_ms;
  const std::string stage = "odometry at " + MsText(reference_ms);
  for (size_t i = 0; i < num_frames; ++i) {
    VLOC_ASSIGN_OR_RETURN(const Frame frame, frames(i));
    VLOC_ASSIGN_OR_RETURN(const tracking::FrameOutcome outcome, odometry->Process(frame));
    if (outcome.state != tracking::FrameState::kLost &&
        outcome.state != tracking::FrameState::kNotInitialized) {
      ++pass.tracked_frames;
    }
    if (progress) progress(stage, i + 1, num_frames);
  }
  const OdometryResult result = odometry->Finish();
  pass.losses = result.losses;
  const tracking::LocalMap& map = odometry->local_map();
  if (map.keyframes().size() < 2) {
    return InvalidArgument("readout estimation: the odometry kept fewer than two keyframes, "
                           "nothing to fit (a recording without motion or texture?)");
  }
  const tracking::KeyframeRates rates = RatesFromTrajectory(map, result);
  const size_t num_fits = estimation.grid_ms.size() + estimation.refine_evaluations;
  auto fit = [&](double readout_ms, bool refinement) {
    const tracking::ReadoutFit f = tracking::FitMapAtReadout(
        map, odometry->camera(), rates, readout_ms / 1000.0, estimation.bundle);
    pass.keyframes = f.keyframes;
    pass.points = f.points;
    pass.samples.push_back({readout_ms, f.residuals, refinement});
    if (progress) progress("map fits", pass.samples.size(), num_fits);
  };
  for (const double readout_ms : estimation.grid_ms) fit(readout_ms, false);
  for (int step = 0; step < estimation.refine_evaluations; ++step) {
    const std::optional<double> next = NextReadout(pass.samples, estimation.min_step_ms);
    if (!next) break;
    fit(*next, true);
  }
  if (progress) progress("map fits", num_fits, num_fits);
  const ReadoutSample& best = Best(pass.samples);
  pass.readout_ms = best.readout_ms;
  const auto [lowest, highest] =
      std::minmax_element(estimation.grid_ms.begin(), estimation.grid_ms.end());
  pass.at_grid_end = best.readout_ms == *lowest || best.readout_ms == *highest;
  return pass;
}

}  // namespace

Result<ReadoutEstimate> EstimateReadout(const OdometryOptions& options,
                                        const SequenceCalibration& calibration, SensorType sensor,
                                        size_t num_frames, const FrameSource& frames,
                                        const ReadoutEstimationOptions& estimation,
                                        const ReadoutProgress& progress) {
  VLOC_RETURN_IF_ERROR(estimation.Validate());
  VLOC_RETURN_IF_ERROR(options.Validate());
  if (num_frames == 0) return InvalidArgument("readout estimation: no frames");
  double reference_ms = estimation.reference_readout_ms;
  if (reference_ms < 0.0) {
    reference_ms = options.frame.rolling_shutter_readout_ms >= 0.0
                       ? options.frame.rolling_shutter_readout_ms
                       : calibration.rolling_shutter_readout_s * 1000.0;
  }
  ReadoutEstimate estimate;
  for (int p = 0; p < estimation.passes; ++p) {
    VLOC_ASSIGN_OR_RETURN(ReadoutPass pass, RunPass(reference_ms, options, calibration, sensor,
                                                    num_frames, frames, estimation, progress));
    estimate.converged = std::abs(pass.readout_ms - reference_ms) < estimation.converged_ms;
    reference_ms = pass.readout_ms;
    estimate.readout_ms = pass.readout_ms;
    estimate.passes.push_back(std::move(pass));
    if (estimate.converged) break;
  }
  return estimate;
}

}  // namespace vloc::pipeline
