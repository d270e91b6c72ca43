#pragma once

// Test support: a small world of textured planes rendered by ray casting, with exact depth, for
// tracking tests (the synth module's renderer is not used so that tracking tests stay small and
// self-contained). Frames are what dataset::Sequence::LoadFrame returns: gray left image, and a
// rectified right image (stereo) or a CV_32FC1 depth image in metres (RGB-D).
//
// World frame: the first camera's (x right, y down, z forward). Planes: a back wall at z = 3 m, a
// floor at y = 1.2 m and a side wall at x = 2.5 m, each with its own texture of random rectangles
// and blobs (fixed seed), so ORB finds well spread corners.

#include <opencv2/core.hpp>

#include <vector>

#include "vloc/dataset/sequence.h"
#include "vloc/geometry/rigid3d.h"

namespace vloc::tracking::testing {

struct SyntheticCamera {
  int width = 640;
  int height = 480;
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;
  double baseline_m = 0.1;  // stereo
  // > 0: a rolling shutter, rows top to bottom; the pose of a frame is that of row cy.
  double rolling_shutter_readout_s = 0.0;
};

class SyntheticScene {
 public:
  explicit SyntheticScene(const SyntheticCamera& camera, unsigned seed = 7);

  // Gray image and depth (metres, 0 where no plane is hit) seen from world_from_cam. With a
  // rolling shutter each row is seen by the camera turned on at `angular_velocity` (rad/s, camera
  // frame) for that row's time; the depth image is read with the same rows.
  void Render(const Rigid3d& world_from_cam, cv::Mat* gray, cv::Mat* depth,
              const Eigen::Vector3d& angular_velocity = Eigen::Vector3d::Zero()) const;

  // A frame of the given sensor (kStereo or kRgbd).
  Frame MakeFrame(size_t index, double timestamp_s, const Rigid3d& world_from_cam,
                  SensorType sensor,
                  const Eigen::Vector3d& angular_velocity = Eigen::Vector3d::Zero()) const;

  SequenceCalibration Calibration(SensorType sensor) const;
  const SyntheticCamera& camera() const { return camera_; }

 private:
  struct Plane {
    Eigen::Vector3d origin;  // corner of the texture
    Eigen::Vector3d axis_u;  // unit, along texture columns
    Eigen::Vector3d axis_v;  // unit, along texture rows
    Eigen::Vector3d normal;
    double texel_m = 0.005;
    cv::Mat texture;  // CV_8UC1
  };
  SyntheticCamera camera_;
  std::vector<Plane> planes_;
};

// A smooth trajectory of `count` poses (world_from_cam), starting at the identity, moving
// `step_m` per frame sideways and forward while turning and rolling slightly.
std::vector<Rigid3d> SmoothTrajectory(size_t count, double step_m = 0.02,
                                      double step_rad = 0.006);

}  // namespace vloc::tracking::testing
