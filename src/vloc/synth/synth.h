#pragma once

// `vloc synth`: renders sessions of the synthetic garage into DIR/<session>/ in vloc's sequence
// format (dataset/vloc_format.h): sequence.yaml, frames.txt, groundtruth.txt (TUM,
// world_from_cam of the left camera, at every frame time), left/ and right/ (stereo) or depth/
// (RGB-D, 16-bit PNG, raw / 1000 = metres, 0 = invalid). DIR/synth.yaml records the seed and
// the sessions so that `vloc synth check` can rebuild the exact world.
//
// Presets: small (tests and demo: 200 frames = about one lap, stereo), small_rgbd (the same as
// RGB-D), benchmark (1200 frames = six laps per session with lap offsets of up to 1 m, plus
// day_reverse and night_reverse driving the other way).

#include <cstdint>
#include <string>
#include <vector>

#include "vloc/util/status.h"

namespace vloc::synth {

struct SynthOptions {
  std::string out_dir;
  std::uint64_t seed = 1;
  int num_frames = 200;
  int width = 640;
  int height = 480;
  bool rgbd = false;
  int msaa_samples = 1;  // multisampling of edges (textures are mipmapped either way)
  double baseline_m = 0.12;
  double fps = 10.0;
  double speed_mps = 5.0;
  std::vector<double> lap_offsets_m = {0.0};
  std::vector<std::string> sessions = {"day", "night", "dusk", "season", "fog"};
  bool show_progress = true;

  Status Validate() const;
};

// Options of a preset by name (small, small_rgbd, benchmark); InvalidArgument otherwise.
Result<SynthOptions> PresetOptions(const std::string& preset);

struct SynthStats {
  long long frames = 0;
  // Rendering and sensor model on the calling thread; PNG encoding and writing run on another
  // thread beside it (at most four frames behind).
  double render_seconds = 0.0;
  // Building the worlds and the session renderers (textures, light baking).
  double setup_seconds = 0.0;
  double total_seconds = 0.0;
};

Result<SynthStats> RenderSynthDataset(const SynthOptions& options);

// The seed of session `name`'s trajectory wobble and sensor noise in a dataset of `seed`: with
// it, SessionRenderer reproduces the written images bit for bit.
std::uint64_t SessionSeed(std::uint64_t seed, const std::string& name);

// What DIR/synth.yaml says.
struct SynthManifest {
  std::uint64_t seed = 1;
  std::vector<std::string> sessions;
};
Result<SynthManifest> ReadSynthManifest(const std::string& dir);

}  // namespace vloc::synth
