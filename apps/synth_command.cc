// vloc synth: renders the synthetic garage world in several conditions (synth/synth.h), and
// `vloc synth check DIR [--model orb,xfeat]` measures how hard matching across its conditions is
// (synth/check.h), for each feature with mutual nearest neighbours and the ratio test.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "command_table.h"
#include "extractor_by_name.h"
#include "flag_parsing.h"
#include "vloc/matching/descriptor_matcher.h"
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
  int msaa = 1;
  std::string check_dir;
  int check_pairs = 12;
  // The check's features: `name` is a comma-separated list (each built with the other flags).
  ExtractorFlags features = [] {
    ExtractorFlags flags;
    flags.name = "orb";
    return flags;
  }();
  // Matching: < 0 = the feature's default (ORB: ratio 0.8, no distance bound; learned features:
  // mutual nearest neighbours only with cosine similarity >= 0.82, as XFeat's own matcher).
  float ratio = -1.0F;
  float max_distance = -1.0F;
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
  options.msaa_samples = args.msaa;
  VLOC_ASSIGN_OR_RETURN(const synth::SynthStats stats, synth::RenderSynthDataset(options));
  spdlog::info("synth: {} frames in {:.1f} s ({:.1f} s setup, {:.1f} frames/s rendering, {:.1f} "
               "frames/s with writing) to {}",
               stats.frames, stats.total_seconds, stats.setup_seconds,
               stats.frames / std::max(stats.render_seconds, 1e-9),
               stats.frames / std::max(stats.total_seconds, 1e-9), options.out_dir);
  return Status::Ok();
}

// The check's matcher for one feature: its extractor on both images, then mutual nearest
// neighbours with the ratio test (matching/descriptor_matcher.h).
Result<synth::CheckFeature> MakeCheckFeature(const SynthArgs& args, const std::string& name) {
  ExtractorFlags flags = args.features;
  flags.name = name;
  VLOC_ASSIGN_OR_RETURN(ExtractorFunction extract, MakeExtractorByName(flags));
  DescriptorMatchOptions match_options;
  const bool orb = name == "orb";
  match_options.ratio = args.ratio >= 0 ? args.ratio : (orb ? 0.8F : 1.0F);
  // |a - b| = sqrt(2 - 2 cos) for unit descriptors: cos >= 0.82 is |a - b| <= 0.6.
  if (args.max_distance >= 0) {
    match_options.max_distance = args.max_distance;
  } else if (!orb) {
    match_options.max_distance = 0.6F;
  }
  match_options.mutual = true;
  VLOC_RETURN_IF_ERROR(match_options.Validate());
  synth::CheckFeature feature;
  feature.name = name;
  char description[160];
  std::snprintf(description, sizeof(description), "%d keypoints, mutual nearest neighbours%s%s",
                flags.max_keypoints,
                match_options.ratio < 1 ? (", ratio " + std::to_string(match_options.ratio).substr(0, 4)).c_str() : "",
                std::isfinite(match_options.max_distance)
                    ? (", distance <= " + std::to_string(match_options.max_distance).substr(0, 4)).c_str()
                    : "");
  feature.matching = description;
  feature.matcher = synth::PairMatcher(
      [extract, match_options](const cv::Mat& a, const cv::Mat& b)
          -> Result<std::vector<synth::PointMatch>> {
        VLOC_ASSIGN_OR_RETURN(const FeatureSet fa, extract(a));
        VLOC_ASSIGN_OR_RETURN(const FeatureSet fb, extract(b));
        VLOC_ASSIGN_OR_RETURN(const std::vector<Match> matches, MatchFeatures(fa, fb, match_options));
        std::vector<synth::PointMatch> points;
        points.reserve(matches.size());
        for (const Match& m : matches) {
          const Keypoint& ka = fa.keypoints[m.query];
          const Keypoint& kb = fb.keypoints[m.train];
          points.push_back({ka.x, ka.y, kb.x, kb.y});
        }
        return points;
      });
  return feature;
}

Status RunCheck(const SynthArgs& args) {
  synth::CheckOptions options;
  options.max_pairs_per_session = args.check_pairs;
  std::vector<synth::CheckFeature> features;
  for (const std::string& name : SplitFields(args.features.name, ",")) {
    VLOC_ASSIGN_OR_RETURN(synth::CheckFeature feature, MakeCheckFeature(args, name));
    features.push_back(std::move(feature));
  }
  if (features.empty()) return InvalidArgument("synth check: --model names no feature");
  VLOC_ASSIGN_OR_RETURN(const synth::CheckReport report,
                        synth::CheckDifficulty(args.check_dir, options, features));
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
  synth->add_option("--msaa", args->msaa, "Multisamples per pixel for edges, 1..16 (textures are "
                                          "mipmapped either way)")->capture_default_str();
  *check = table.Add(*synth, "check",
                     "Measure correct matches (ORB, learned features) within and across "
                     "conditions of a synth folder",
                     [args]() { return RunCheck(*args); });
  (*check)->add_option("dir", args->check_dir, "Folder written by vloc synth")->required();
  (*check)->add_option("--pairs", args->check_pairs, "Frame pairs per session")->capture_default_str();
  AddExtractorOptions(*check, &args->features,
                      "Comma-separated features: orb, xfeat, superpoint, alike_t, disk, d2net");
  (*check)->add_option("--ratio", args->ratio,
                       "Lowe's ratio test for every feature (1 disables it; default: 0.8 for orb, "
                       "1 for learned features)");
  (*check)->add_option("--max-distance", args->max_distance,
                       "Largest descriptor distance of a match (bits for orb, L2 for learned; "
                       "default: none for orb, 0.6 = cosine 0.82 for learned)");
}

}  // namespace vloc::apps
