#pragma once

// Scene lighting of one session, in linear radiance units (1 = a white surface under the
// reference lamp at 1 m). Used by the renderer's shaders; the camera's response is separate
// (synth/sensor.h).

#include <Eigen/Core>
#include <array>

namespace vloc::synth {

struct Lighting {
  Eigen::Vector3d ambient = Eigen::Vector3d::Constant(0.05);  // everywhere indoors
  // Skylight: outdoors, and indoors falling off with the distance to the open walls (y = 0 and
  // x = world width) over `sky_falloff_m`.
  Eigen::Vector3d sky = Eigen::Vector3d::Zero();
  double sky_falloff_m = 5.0;
  // Direct sun with hard shadows; zero colour = no sun. Direction is unit, towards the sun.
  Eigen::Vector3d sun_direction = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  Eigen::Vector3d sun_color = Eigen::Vector3d::Zero();
  // Ceiling lamps: point lights with inverse-square falloff, emitting mostly downwards. Lamps of
  // groups switched off stay dark (their tubes too).
  Eigen::Vector3d lamp_color = Eigen::Vector3d::Constant(1.0);
  std::array<bool, 3> lamp_groups_on = {true, true, true};
  Eigen::Vector3d lamp_tube_radiance = Eigen::Vector3d::Constant(4.0);
  // Colour of pixels where no surface is hit (sky).
  Eigen::Vector3d background = Eigen::Vector3d(0.6, 0.7, 0.9);
  // Exponential fog: radiance = mix(fog_color, surface, exp(-fog_density * distance)).
  Eigen::Vector3d fog_color = Eigen::Vector3d::Constant(0.5);
  double fog_density_per_m = 0.0;
};

}  // namespace vloc::synth
