#pragma once

// Renders the frames of one session: rectified stereo pair (right camera = left moved
// +baseline along its x axis, same intrinsics) through the session's sensor model, and the left
// camera's depth (metres along z, 0 = nothing hit) at the frame's pose.
//
// Motion blur: with spec.motion_blur_samples > 1, the radiance is averaged over poses spread
// across spec.exposure_time_s around the frame time, interpolated towards the neighbouring
// frames' poses; the depth and the ground-truth pose are those at the frame time.

#include <memory>
#include <optional>

#include "vloc/synth/gl_renderer.h"
#include "vloc/synth/session.h"

namespace vloc::synth {

struct StereoFrame {
  RgbImage left;
  RgbImage right;
  DepthImage depth;  // left camera
};

// fx = fy = 0.59375 * width (about 80 degrees horizontal field of view), principal point at the
// image centre.
PinholeIntrinsics DefaultIntrinsics(int width, int height);

class SessionRenderer {
 public:
  // Builds nothing: `world` must outlive the renderer and be the session's variant.
  // `msaa_samples` 1 (the default, as SynthOptions's) renders edges without multisampling; the
  // textures are mipmapped either way.
  static Result<std::unique_ptr<SessionRenderer>> Create(const World& world, const SessionSpec& spec,
                                                         const PinholeIntrinsics& intrinsics,
                                                         double baseline_m, std::uint64_t seed,
                                                         float max_anisotropy = 1.0f,
                                                         int msaa_samples = 1);

  // Frame at time `timestamp_s` and pose `world_from_cam`; `previous`/`next` are the poses of
  // the neighbouring frames (for motion blur; may be empty: both empty = no blur) and
  // `frame_interval_s` their spacing. The right image and the depth only when asked for (else
  // they are left empty).
  Status Render(double timestamp_s, const Rigid3d& world_from_cam,
                const std::optional<Rigid3d>& previous, const std::optional<Rigid3d>& next,
                double frame_interval_s, bool with_right, bool with_depth, StereoFrame* frame);

  const PinholeIntrinsics& intrinsics() const { return intrinsics_; }

 private:
  SessionRenderer() = default;

  std::unique_ptr<GlRenderer> renderer_;
  SessionSpec spec_;
  PinholeIntrinsics intrinsics_;
  double baseline_m_ = 0.12;
  std::uint64_t seed_ = 1;
};

}  // namespace vloc::synth
