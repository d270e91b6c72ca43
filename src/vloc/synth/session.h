#pragma once

// Sessions of the synthetic world: the same place under another condition, driven along another
// trajectory. A session fixes the world variant (long-term change), the scene lighting, the
// camera's response over time, motion blur and the trajectory's offsets.
//
// Conditions (session names):
//   day     sun through the south/east openings with hard shadows, skylight near them, lamps on
//   night   no sun or sky, one lamp circuit of three off (dark regions), sodium colour, high
//           gain with strong sensor noise, motion blur over a 25 ms exposure (3 sub-exposures)
//   dusk    low orange sun through the east openings, warm white balance, low contrast, haze
//   season  the changed world (posters replaced, markings repainted, autumn vegetation, cars
//           moved, two of three floor concretes wet), low winter sun from the south-south-east
//           (shadows elsewhere than by day), one lamp circuit off
//   fog     dense fog, overcast, auto-exposure drifting by +-35 % within the session
// Suffix "_reverse" (e.g. day_reverse) drives the loop the other way.

#include <cstdint>
#include <string>
#include <vector>

#include "vloc/geometry/trajectory.h"
#include "vloc/synth/lighting.h"
#include "vloc/synth/sensor.h"
#include "vloc/synth/world.h"
#include "vloc/util/status.h"

namespace vloc::synth {

struct SessionSpec {
  std::string name;
  int world_variant = 0;
  Lighting lighting;
  SensorModel sensor;
  double exposure_variation = 0.0;  // relative amplitude of the exposure drift
  double exposure_period_s = 15.0;
  int motion_blur_samples = 1;      // sub-exposures averaged per image
  double exposure_time_s = 0.0;     // spread of the sub-exposures around the frame time
  double lateral_offset_m = 0.0;    // left of the driving direction, added to every lap
  bool reversed = false;
};

// The session of a name listed above; InvalidArgument naming the known sessions otherwise.
Result<SessionSpec> MakeSessionSpec(const std::string& name);
std::vector<std::string> KnownSessionNames();

struct TrajectoryOptions {
  int num_frames = 200;
  double fps = 10.0;
  double speed_mps = 5.0;
  double camera_height_m = 1.3;
  // Lateral offset of lap k (cycled), added to the session's offset.
  std::vector<double> lap_offsets_m = {0.0};
  bool reversed = false;
  std::uint64_t seed = 1;  // small smooth wobble of position and orientation
};

// Poses world_from_cam of the left camera (x right, y down, z forward) at t = i / fps, driving
// the world's loop counter-clockwise (seen from above) or, reversed, clockwise.
Trajectory MakeTrajectory(const DrivingLoop& loop, const TrajectoryOptions& options);

// Length of the loop's centre line, metres.
double LoopLength(const DrivingLoop& loop);

}  // namespace vloc::synth
