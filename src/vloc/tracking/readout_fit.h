#pragma once

// How well the keyframes of a local map fit together when their keypoints are placed with a
// given rolling-shutter readout: a measure of the readout that needs no ground truth.
//
// The map's keyframes keep their keypoints as detected (MapKeyframe::detected_pixels) and their
// associations to points. For a candidate readout r, every keypoint is moved to the principal
// row's time with its keyframe's angular velocity w (CompensatedPixel: row time
// tau = (v - cy) * r / height), and one bundle adjustment over all keyframes (the oldest fixed)
// and all points seen by two or more of them fits poses and points to those keypoints. With the
// wrong readout the keypoints keep a shear of r_error * w that differs from keyframe to keyframe,
// which no poses and points absorb; the residual (optim::BundleResidualStats: truncated at the
// chi-square bounds, outliers counted at the bound) is least near the true readout.
//
// The associations are held fixed across readouts, so the residual is a smooth function of r,
// unlike that of a whole odometry run per readout, whose keyframes and points change from run to
// run (on TUM fr1_rpy its run-to-run scatter was larger than the readout's effect). The angular
// velocities must not come from the readout being tested: pass rates from the trajectory (e.g.
// central differences of the frames' poses), not the tracker's estimates, which absorb part of
// the readout it tracked with.

#include <Eigen/Core>

#include <map>

#include "vloc/optim/bundle_adjustment.h"
#include "vloc/tracking/ids.h"
#include "vloc/tracking/local_map.h"
#include "vloc/tracking/tracking_frame.h"

namespace vloc::tracking {

// Angular velocity of each keyframe's camera (rad/s, camera frame:
// cam(t + dt) = Exp(w * dt) * cam(t)). Keyframes without one take part as detected (w = 0).
using KeyframeRates = std::map<KeyframeId, Eigen::Vector3d>;

struct ReadoutFit {
  optim::BundleResidualStats residuals;
  int keyframes = 0;  // in the adjustment
  int points = 0;
};

// `camera`: the map's camera; its rolling_shutter_readout_s is replaced by `readout_s` (>= 0).
// A map with fewer than two keyframes gives an empty fit.
ReadoutFit FitMapAtReadout(const LocalMap& map, const TrackingCamera& camera,
                           const KeyframeRates& rates, double readout_s,
                           const optim::BundleOptions& options = {});

}  // namespace vloc::tracking
