// vloc odometry estimate-readout: the rolling-shutter readout of a camera from a recording of it,
// without ground truth (pipeline/readout_estimation.h).
//
//   vloc odometry estimate-readout --sequence DIR [--grid 0,5,...,40] [--refine N] [--passes N]
//                                  [--reference-ms R] [--config FILE] [--format F]
//                                  [--max-frames N] [--features N] [--json FILE]
//
// Prints, per pass (a reference odometry run), one row per readout fitted (readout, the map's
// truncated residual, observations, those beyond the chi-square bound) and the estimate.
// --json: {"sequence", "frames", "readout_ms", "converged", "passes": [{"reference_readout_ms",
// "tracked_frames", "losses", "keyframes", "points", "readout_ms", "at_grid_end", "samples":
// [{"readout_ms", "rms_px", "observations", "beyond_bound", "refinement"}]}]}.

#include "odometry_command.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flag_parsing.h"
#include "vloc/pipeline/readout_estimation.h"
#include "vloc/util/file.h"
#include "vloc/util/progress.h"

namespace vloc::apps {
namespace {

struct ReadoutFlags {
  OdometryInputFlags input;
  std::string grid = "0,5,10,15,20,25,30,35,40";
  std::string json_path;
  int refine = 4;
  int passes = 4;
  double reference_ms = -1.0;
};

double Percent(const optim::BundleResidualStats& r) {
  return r.observations > 0
             ? 100.0 * static_cast<double>(r.beyond_bound) / static_cast<double>(r.observations)
             : 0.0;
}

void PrintPass(const pipeline::ReadoutPass& pass) {
  std::printf("reference run at %.2f ms: %d frames tracked, %d losses; map of %d keyframes, "
              "%d points\n",
              pass.reference_readout_ms, pass.tracked_frames, pass.losses, pass.keyframes,
              pass.points);
  std::vector<const pipeline::ReadoutSample*> rows;
  for (const pipeline::ReadoutSample& s : pass.samples) rows.push_back(&s);
  std::sort(rows.begin(), rows.end(),
            [](const auto* a, const auto* b) { return a->readout_ms < b->readout_ms; });
  std::printf("  readout_ms  residual_px  observations  beyond_bound\n");
  for (const pipeline::ReadoutSample* s : rows) {
    std::printf("  %10.2f  %11.5f  %12lld  %11.2f%%%s%s\n", s->readout_ms, s->residuals.RmsPx(),
                static_cast<long long>(s->residuals.observations), Percent(s->residuals),
                s->refinement ? "  (parabola)" : "",
                s->readout_ms == pass.readout_ms ? "  <- least" : "");
  }
  std::printf("  least residual at %.2f ms%s\n", pass.readout_ms,
              pass.at_grid_end ? " (an end of the grid: widen --grid)" : "");
}

std::string EstimateJson(const std::string& sequence, size_t frames,
                         const pipeline::ReadoutEstimate& estimate) {
  nlohmann::ordered_json j;
  j["sequence"] = sequence;
  j["frames"] = frames;
  j["readout_ms"] = estimate.readout_ms;
  j["converged"] = estimate.converged;
  nlohmann::ordered_json passes = nlohmann::ordered_json::array();
  for (const pipeline::ReadoutPass& pass : estimate.passes) {
    nlohmann::ordered_json p;
    p["reference_readout_ms"] = pass.reference_readout_ms;
    p["tracked_frames"] = pass.tracked_frames;
    p["losses"] = pass.losses;
    p["keyframes"] = pass.keyframes;
    p["points"] = pass.points;
    p["readout_ms"] = pass.readout_ms;
    p["at_grid_end"] = pass.at_grid_end;
    nlohmann::ordered_json samples = nlohmann::ordered_json::array();
    for (const pipeline::ReadoutSample& s : pass.samples) {
      samples.push_back({{"readout_ms", s.readout_ms},
                         {"rms_px", s.residuals.RmsPx()},
                         {"observations", s.residuals.observations},
                         {"beyond_bound", s.residuals.beyond_bound},
                         {"refinement", s.refinement}});
    }
    p["samples"] = samples;
    passes.push_back(p);
  }
  j["passes"] = passes;
  return j.dump(2) + "\n";
}

Status RunEstimateReadout(const ReadoutFlags& flags) {
  pipeline::ReadoutEstimationOptions estimation;
  VLOC_ASSIGN_OR_RETURN(estimation.grid_ms,
                        ParseNumberList(flags.grid, SplitFields(flags.grid, ",").size(),
                                        "--grid " + flags.grid, "readouts in ms"));
  estimation.refine_evaluations = flags.refine;
  estimation.passes = flags.passes;
  estimation.reference_readout_ms = flags.reference_ms;
  if (Status valid = estimation.Validate(); !valid.ok()) {
    return InvalidArgument("--grid/--refine/--passes/--reference-ms: " + valid.message());
  }
  VLOC_ASSIGN_OR_RETURN(const OdometryInput input,
                        OpenOdometryInput(flags.input));
  const Sequence& sequence = input.sequence;
  const size_t count = input.frames;
  // One bar per stage (each reference run, then its map fits).
  std::unique_ptr<ProgressBar> bar;
  std::string bar_stage;
  auto on_progress = [&](const std::string& stage, size_t done, size_t total) {
    if (bar == nullptr || stage != bar_stage) {
      if (bar != nullptr) bar->Finish();
      bar = std::make_unique<ProgressBar>(stage, static_cast<long long>(total));
      bar_stage = stage;
    }
    bar->Update(static_cast<long long>(done));
  };
  Result<pipeline::ReadoutEstimate> estimate = pipeline::EstimateReadout(
      input.options, sequence.calibration(), sequence.sensor(), count,
      [&sequence](size_t i) { return sequence.LoadFrame(i); }, estimation, on_progress);
  if (bar != nullptr) bar->Finish();
  VLOC_RETURN_IF_ERROR(estimate.status());
  for (const pipeline::ReadoutPass& pass : estimate->passes) PrintPass(pass);
  std::printf("estimated readout: %.2f ms%s (calibration: %.2f ms)\n", estimate->readout_ms,
              estimate->converged ? "" : ", not converged (more --passes)",
              sequence.calibration().rolling_shutter_readout_s * 1000.0);
  if (!flags.json_path.empty()) {
    VLOC_RETURN_IF_ERROR(WriteFileAtomically(
        flags.json_path, EstimateJson(sequence.info().name, count, *estimate)));
  }
  return Status::Ok();
}

}  // namespace

RegisteredSubcommand RegisterOdometryReadoutCommand(CLI::App& odometry, CommandTable& table) {
  auto flags = std::make_shared<ReadoutFlags>();
  CommandTable::Action action = [flags]() { return RunEstimateReadout(*flags); };
  CLI::App* command = table.Add(
      odometry, "estimate-readout",
      "Estimate a camera's rolling-shutter readout from a recording, without ground truth: one "
      "single-thread odometry run, then its map adjusted with the keypoints placed at each "
      "readout of a grid (and parabola steps); the readout of least truncated residual is chosen",
      action);
  // The odometry command's own required options do not apply to this subcommand.
  command->preparse_callback([&odometry](size_t /*arguments*/) {
    for (CLI::Option* option : odometry.get_options()) option->required(false);
  });
  command->add_option("--sequence", flags->input.sequence_dir, "Stereo or RGB-D sequence folder")
      ->required();
  command->add_option("--grid", flags->grid,
                      "Comma-separated readouts to fit, in ms (>= 3, distinct, each in [0, 1000))")
      ->capture_default_str();
  command->add_option("--refine", flags->refine,
                      "Parabola steps after the grid: each fits the vertex through the best "
                      "readout and its neighbours (0: the grid's best)")
      ->capture_default_str();
  command->add_option("--passes", flags->passes,
                      "Reference odometry runs at most: the first at --reference-ms, each further "
                      "one at the previous estimate, until it moves < 1 ms")
      ->capture_default_str();
  command->add_option("--reference-ms", flags->reference_ms,
                      "Readout of the first reference run (default: the config's, else the "
                      "sequence calibration's)");
  command->add_option("--config", flags->input.config_path,
                      "YAML odometry options over the sensor's defaults (configs/odometry_*.yaml)");
  AddOdometryInputOptions(command, &flags->input);
  command->add_option("--json", flags->json_path, "Every pass's fits and the estimate (JSON)");
  return {command, action};
}

}  // namespace vloc::apps
