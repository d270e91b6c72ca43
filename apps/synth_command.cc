// vloc synth: renders the synthetic garage world in several conditions (synth/synth.h), and
// `vloc synth check DIR` measures how hard matching across its conditions is (synth/check.h).

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>

#include "command_table.h"
#include "flag_parsing.h"
#include "vloc/synth/check.h"
#include "vloc/synth/synth.h"
#include "vloc/util/file.h"

namespace vloc::apps {
namespace {

struct SynthArgs {
  std::string out_dir;
  std::string preset = "small";
  long long seed = 1;
  int frames = 0;
  std::string sessions;
  std::string size;
  std::string check_dir;
  int check_pairs = 12;
};

Status RunSynth(const SynthArgs& args) {
  VLOC_ASSIGN_OR_RETURN(synth::SynthOptions options, synth::PresetOptions(args.preset));
  options.out_dir = args.out_dir;
  if (args.seed < 0) return InvalidArgument("synth: --seed must be >= 0");
  options.seed = static_cast<std::uint64_t>(args.seed);
  if (args.frames != 0) options.num_frames = args.frames;
  if (!args.sessions.empty()) options.sessions = SplitFields(args.sessions, ",");
  if (!args.size.empty()) {
    // The range synth::RenderSynthDataset accepts.
    VLOC_ASSIGN_OR_RETURN(const ImageSize size, ParseImageSize(args.size, 32, 4096));
    options.width = size.width;
    options.height = size.height;
  }
  VLOC_ASSIGN_OR_RETURN(const synth::SynthStats stats, synth::RenderSynthDataset(options));
  spdlog::info("synth: {} frames in {:.1f} s ({:.1f} frames/s rendering, {:.1f} frames/s with "
               "writing) to {}",
               stats.frames, stats.total_seconds, stats.frames / std::max(stats.render_seconds, 1e-9),
               stats.frames / std::max(stats.total_seconds, 1e-9), options.out_dir);
  return Status::Ok();
}

Status RunCheck(const SynthArgs& args) {
  synth::CheckOptions options;
  options.max_pairs_per_session = args.check_pairs;
  VLOC_ASSIGN_OR_RETURN(const synth::CheckReport report, synth::CheckDifficulty(args.check_dir, options));
  std::printf("%s", synth::FormatCheckReport(report).c_str());
  return Status::Ok();
}

}  // namespace

void RegisterSynthCommands(CLI::App& root, CommandTable& table) {
  auto args = std::make_shared<SynthArgs>();
  auto check = std::make_shared<CLI::App*>(nullptr);
  // CLI11 runs the parent's final callback after the child's, so the synth action dispatches to
  // the check when that subcommand was given.
  CLI::App* synth = table.Add(root, "synth",
                              "Render the synthetic garage world in several conditions with exact "
                              "ground truth (one vloc sequence per session)",
                              [args, check]() -> Status {
                                if (*check != nullptr && (*check)->parsed()) return RunCheck(*args);
                                if (args->out_dir.empty()) {
                                  return InvalidArgument("synth: --out DIR is required");
                                }
                                return RunSynth(*args);
                              });
  synth->add_option("--out", args->out_dir, "Output folder (DIR/<session>/ per session)");
  synth->add_option("--preset", args->preset, "small | small_rgbd | benchmark")->capture_default_str();
  synth->add_option("--seed", args->seed, "World seed")->capture_default_str();
  synth->add_option("--frames", args->frames, "Frames per session (default: the preset's)");
  synth->add_option("--sessions", args->sessions,
                    "Comma-separated sessions: day, night, dusk, season, fog (each also _reverse)");
  synth->add_option("--size", args->size, "Image size WxH (default 640x480)");
  *check = table.Add(*synth, "check",
                     "Measure ORB correct matches within and across conditions of a synth folder",
                     [args]() { return RunCheck(*args); });
  (*check)->add_option("dir", args->check_dir, "Folder written by vloc synth")->required();
  (*check)->add_option("--pairs", args->check_pairs, "Frame pairs per session")->capture_default_str();
}

}  // namespace vloc::apps
