#include "vloc/synth/session_renderer.h"

#include <cmath>

#include "vloc/synth/random.h"

namespace vloc::synth {

PinholeIntrinsics DefaultIntrinsics(int width, int height) {
  PinholeIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 0.59375 * width;
  k.cx = 0.5 * width - 0.5;
  k.cy = 0.5 * height - 0.5;
  return k;
}

Result<std::unique_ptr<SessionRenderer>> SessionRenderer::Create(const World& world,
                                                                 const SessionSpec& spec,
                                                                 const PinholeIntrinsics& intrinsics,
                                                                 double baseline_m,
                                                                 std::uint64_t seed,
                                                                 float max_anisotropy,
                                                                 int msaa_samples) {
  if (world.options().variant != spec.world_variant) {
    return InvalidArgument("synth: session '" + spec.name + "' needs world variant " +
                           std::to_string(spec.world_variant));
  }
  GlRendererOptions options;
  options.width = intrinsics.width;
  options.height = intrinsics.height;
  options.max_anisotropy = max_anisotropy;
  options.msaa_samples = msaa_samples;
  VLOC_ASSIGN_OR_RETURN(auto gl, GlRenderer::Create(options));
  VLOC_RETURN_IF_ERROR(gl->LoadScene(world, spec.lighting));
  std::unique_ptr<SessionRenderer> renderer(new SessionRenderer());
  renderer->renderer_ = std::move(gl);
  renderer->spec_ = spec;
  renderer->intrinsics_ = intrinsics;
  renderer->baseline_m_ = baseline_m;
  renderer->seed_ = seed;
  return renderer;
}

Status SessionRenderer::Render(double timestamp_s, const Rigid3d& world_from_cam,
                               const std::optional<Rigid3d>& previous,
                               const std::optional<Rigid3d>& next, double frame_interval_s,
                               bool with_right, bool with_depth, StereoFrame* frame) {
  std::vector<Rigid3d> poses;
  // Without neighbouring poses every sub-exposure would be the same image.
  const int samples = previous || next ? std::max(1, spec_.motion_blur_samples) : 1;
  for (int s = 0; s < samples; ++s) {
    const double offset_s =
        samples == 1 ? 0.0 : spec_.exposure_time_s * (static_cast<double>(s) / (samples - 1) - 0.5);
    const double fraction = frame_interval_s > 0 ? std::abs(offset_s) / frame_interval_s : 0.0;
    if (offset_s > 0 && next) {
      poses.push_back(Interpolate(world_from_cam, *next, fraction));
    } else if (offset_s < 0 && previous) {
      poses.push_back(Interpolate(world_from_cam, *previous, fraction));
    } else {
      poses.push_back(world_from_cam);
    }
  }
  const double exposure_scale =
      1.0 + spec_.exposure_variation *
                std::sin(2.0 * 3.14159265358979 * timestamp_s / spec_.exposure_period_s);
  const auto frame_key = static_cast<std::int64_t>(std::llround(timestamp_s * 1e6));
  std::vector<ColorView> views(with_right ? 2 : 1);
  for (size_t v = 0; v < views.size(); ++v) {
    // right_from_left: the right camera sits at +baseline along the left camera's x axis.
    const Rigid3d shift(Eigen::Quaterniond::Identity(),
                        Eigen::Vector3d(v == 0 ? 0.0 : -baseline_m_, 0, 0));
    for (const Rigid3d& pose : poses) views[v].cam_from_worlds.push_back(shift * pose.Inverse());
    views[v].noise_seed = HashInts(seed_, frame_key, static_cast<std::int64_t>(v));
  }
  std::vector<RgbImage> images;
  VLOC_RETURN_IF_ERROR(
      renderer_->RenderColor(views, intrinsics_, spec_.sensor, exposure_scale, &images));
  frame->left = std::move(images[0]);
  frame->right = with_right ? std::move(images[1]) : RgbImage();
  if (!with_depth) {
    frame->depth = DepthImage();
    return Status::Ok();
  }
  return renderer_->RenderDepth(world_from_cam.Inverse(), intrinsics_, &frame->depth);
}

}  // namespace vloc::synth
