// vloc eval: trajectory evaluation with evo's semantics (see src/vloc/eval).
//
//   vloc eval ate --gt GT --est EST [--align none|se3|sim3] [--max-diff 0.01] [--offset 0]
//                 [--relation trans|rot] [--format auto|tum|euroc|kitti]
//                 [--gt-times F] [--est-times F] [--json FILE] [--plot DIR]
//   vloc eval rpe --gt GT --est EST [--delta 1] [--unit frames|m] [--all-pairs] [--delta-tol 0.1]
//                 [same options; --align defaults to none as in evo_rpe]
//
// Both print a table with the translation part (m) and the rotation angle (deg). --relation
// picks the headline line and the "relation" entry of the JSON; both parts are always computed.
//
// JSON written by --json (each statistics object has exactly the keys rmse, mean, median, std,
// min, max, sse, count):
//   { "metric": "ate" | "rpe", "alignment": "none" | "se3" | "sim3", "relation": "trans" | "rot",
//     "pairs": <associated pose pairs>, "gt_poses": N, "est_poses": N,
//     "max_diff_s": x, "offset_s": x,
//     "delta": x, "delta_unit": "frames" | "m", "all_pairs": bool,         (rpe only)
//     "gt_from_est": { "scale": s, "rotation_wxyz": [w, x, y, z], "translation": [x, y, z] },
//     "translation": { statistics in metres, count = number of errors },
//     "rotation_deg": { statistics in degrees } }
// For ATE the error count equals "pairs"; for RPE it is the number of relative pose pairs.
//
// KITTI files without times files pair by index (their stamps are 0, 1, 2, ...) and must hold
// equally many poses, as in evo's kitti mode.
//
// --plot DIR writes DIR/<metric>_top_view.png, DIR/<metric>_translation_error.png and
// DIR/<metric>_rotation_error.png.
//
//   vloc eval plot --map MAP.vmap --gt GT --est NAME=FILE [--est NAME=FILE ...] --out PNG
//                  [--title T] [--format auto|tum|euroc|kitti]
//
// draws a localized run: the map's points, the ground truth and each estimate (legend: NAME), all
// in the map frame and not aligned (viz::WriteMapTopViewPng). A missing or malformed file, an
// --est without NAME=FILE or an unreadable map is one line naming it.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_table.h"
#include "vloc/dataset/trajectory_io.h"
#include "vloc/eval/ate.h"
#include "vloc/eval/rpe.h"
#include "vloc/map/map_io.h"
#include "vloc/util/file.h"
#include "vloc/viz/trajectory_plots.h"

namespace vloc::apps {
namespace {

enum class Metric { kAte, kRpe };

struct EvalFlags {
  std::string gt_path;
  std::string est_path;
  std::string align;
  double max_diff_s = 0.01;
  double offset_s = 0.0;
  std::string relation = "trans";
  std::string format = "auto";
  std::string gt_times;
  std::string est_times;
  std::string json_path;
  std::string plot_dir;
  // RPE only.
  double delta = 1.0;
  std::string unit = "frames";
  bool all_pairs = false;
  double delta_tol = 0.1;
};

// What both metrics produce, for printing, JSON and plots.
struct Evaluation {
  Metric metric = Metric::kAte;
  AlignmentType alignment = AlignmentType::kNone;
  PoseRelation relation = PoseRelation::kTranslation;
  size_t num_pairs = 0;
  size_t gt_poses = 0;
  size_t est_poses = 0;
  Sim3d gt_from_est;
  Trajectory gt;           // all ground-truth poses
  Trajectory est_aligned;  // the associated estimate, aligned
  PoseErrors errors;
};

const char* MetricName(Metric metric) { return metric == Metric::kAte ? "ate" : "rpe"; }

Result<Trajectory> ReadInput(const std::string& path, TrajectoryFormat format,
                             const std::string& times_path, const char* role) {
  VLOC_ASSIGN_OR_RETURN(Trajectory trajectory, ReadTrajectory(path, format, times_path));
  if (trajectory.empty()) return ParseError(path + ": the " + std::string(role) + " has no poses");
  return trajectory;
}

nlohmann::ordered_json StatisticsJson(const ErrorStatistics& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"count", s.count}};
}

void PrintTable(const Evaluation& e, const EvalFlags& flags) {
  const char* alignment_text = e.alignment == AlignmentType::kSe3    ? "SE(3) Umeyama alignment"
                               : e.alignment == AlignmentType::kSim3 ? "Sim(3) Umeyama alignment"
                                                                     : "not aligned";
  if (e.metric == Metric::kAte) {
    std::printf("ATE (%s): %zu associated pairs (ground truth %zu poses, estimate %zu poses)\n",
                alignment_text, e.num_pairs, e.gt_poses, e.est_poses);
  } else {
    std::printf("RPE, delta %g %s (%s, %s): %zu relative pairs from %zu associated poses "
                "(ground truth %zu, estimate %zu)\n",
                flags.delta, flags.unit == "m" || flags.unit == "meters" ? "m" : "frames",
                flags.all_pairs ? "all pairs" : "consecutive pairs", alignment_text,
                e.errors.size(), e.num_pairs, e.gt_poses, e.est_poses);
  }
  if (e.alignment == AlignmentType::kSim3) std::printf("Sim(3) scale: %.6f\n", e.gt_from_est.scale);
  const ErrorStatistics& t = e.errors.translation_stats;
  const ErrorStatistics& r = e.errors.rotation_stats;
  std::printf("          translation [m]   rotation [deg]\n");
  const auto row = [](const char* name, double a, double b) {
    std::printf("  %-8s %15.6f %16.6f\n", name, a, b);
  };
  row("rmse", t.rmse, r.rmse);
  row("mean", t.mean, r.mean);
  row("median", t.median, r.median);
  row("std", t.std, r.std);
  row("min", t.min, r.min);
  row("max", t.max, r.max);
  row("sse", t.sse, r.sse);
  std::printf("  %-8s %15zu %16zu\n", "count", t.count, r.count);
  if (e.relation == PoseRelation::kTranslation) {
    std::printf("%s translation RMSE: %.6f m\n", e.metric == Metric::kAte ? "ATE" : "RPE", t.rmse);
  } else {
    std::printf("%s rotation RMSE: %.6f deg\n", e.metric == Metric::kAte ? "ATE" : "RPE", r.rmse);
  }
}

Status WriteJson(const Evaluation& e, const EvalFlags& flags) {
  const Eigen::Quaterniond& q = e.gt_from_est.rotation;
  const Eigen::Vector3d& t = e.gt_from_est.translation;
  nlohmann::ordered_json json = {
      {"metric", MetricName(e.metric)},
      {"alignment", AlignmentTypeName(e.alignment)},
      {"relation", PoseRelationName(e.relation)},
      {"pairs", e.num_pairs},
      {"gt_poses", e.gt_poses},
      {"est_poses", e.est_poses},
      {"max_diff_s", flags.max_diff_s},
      {"offset_s", flags.offset_s},
      {"gt_from_est",
       {{"scale", e.gt_from_est.scale},
        {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
        {"translation", {t.x(), t.y(), t.z()}}}},
      {"translation", StatisticsJson(e.errors.translation_stats)},
      {"rotation_deg", StatisticsJson(e.errors.rotation_stats)}};
  if (e.metric == Metric::kRpe) {
    json["delta"] = flags.delta;
    json["delta_unit"] = flags.unit == "m" || flags.unit == "meters" ? "m" : "frames";
    json["all_pairs"] = flags.all_pairs;
  }
  return WriteFileAtomically(flags.json_path, json.dump(2) + "\n");
}

Status WritePlots(const Evaluation& e, const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return InvalidArgument("cannot create plot folder " + dir + ": " + error.message());
  const std::string prefix = JoinPath(dir, MetricName(e.metric));
  const std::string name = e.metric == Metric::kAte ? "ATE" : "RPE";
  const std::string aligned = e.alignment == AlignmentType::kSe3    ? " (SE(3) alignment)"
                              : e.alignment == AlignmentType::kSim3 ? " (Sim(3) alignment)"
                                                                    : " (not aligned)";
  VLOC_RETURN_IF_ERROR(viz::WriteTrajectoryTopViewPng(
      prefix + "_top_view.png", e.gt, e.est_aligned, "Ground truth and estimate" + aligned));
  VLOC_RETURN_IF_ERROR(viz::WriteErrorOverTimePng(
      prefix + "_translation_error.png", e.errors.timestamps_s, e.errors.translation_m,
      e.errors.translation_stats, name + " translation error" + aligned, "translation error [m]",
      "m"));
  return viz::WriteErrorOverTimePng(prefix + "_rotation_error.png", e.errors.timestamps_s,
                                    e.errors.rotation_deg, e.errors.rotation_stats,
                                    name + " rotation error" + aligned, "rotation error [deg]",
                                    "deg");
}

// KITTI files without times files carry no timestamps: the poses are numbered 0, 1, 2, ... and
// so pair by index. evo (kitti mode) then requires equally many poses; so does this.
Status CheckKittiPairing(const EvalFlags& flags, TrajectoryFormat format, size_t gt_poses,
                         size_t est_poses) {
  if (!flags.gt_times.empty() || !flags.est_times.empty() || gt_poses == est_poses) {
    return Status::Ok();
  }
  TrajectoryFormat gt_format = format;
  TrajectoryFormat est_format = format;
  if (format == TrajectoryFormat::kAuto) {
    VLOC_ASSIGN_OR_RETURN(gt_format, DetectTrajectoryFormat(flags.gt_path));
    VLOC_ASSIGN_OR_RETURN(est_format, DetectTrajectoryFormat(flags.est_path));
  }
  if (gt_format != TrajectoryFormat::kKitti || est_format != TrajectoryFormat::kKitti) {
    return Status::Ok();
  }
  return InvalidArgument("KITTI trajectories without --gt-times/--est-times pair by index and "
                         "need equally many poses: " + flags.gt_path + " has " +
                         std::to_string(gt_poses) + ", " + flags.est_path + " has " +
                         std::to_string(est_poses));
}

Status RunEval(Metric metric, const EvalFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(const TrajectoryFormat format, ParseTrajectoryFormatName(flags.format));
  const std::string align_name =
      flags.align.empty() ? (metric == Metric::kAte ? "se3" : "none") : flags.align;
  Evaluation e;
  e.metric = metric;
  VLOC_ASSIGN_OR_RETURN(e.alignment, ParseAlignmentTypeName(align_name));
  VLOC_ASSIGN_OR_RETURN(e.relation, ParsePoseRelationName(flags.relation));
  AssociationOptions association;
  association.max_diff_s = flags.max_diff_s;
  association.offset_s = flags.offset_s;

  VLOC_ASSIGN_OR_RETURN(e.gt, ReadInput(flags.gt_path, format, flags.gt_times, "ground truth"));
  VLOC_ASSIGN_OR_RETURN(const Trajectory est,
                        ReadInput(flags.est_path, format, flags.est_times, "estimate"));
  e.gt_poses = e.gt.size();
  e.est_poses = est.size();
  VLOC_RETURN_IF_ERROR(CheckKittiPairing(flags, format, e.gt_poses, e.est_poses));

  if (metric == Metric::kAte) {
    AteOptions options;
    options.association = association;
    options.alignment = e.alignment;
    VLOC_ASSIGN_OR_RETURN(AteResult ate, ComputeAte(e.gt, est, options));
    e.num_pairs = ate.pairs.size();
    e.gt_from_est = ate.gt_from_est;
    e.est_aligned = std::move(ate.est_aligned);
    e.errors = std::move(ate.errors);
  } else {
    RpeOptions options;
    options.association = association;
    options.alignment = e.alignment;
    options.delta = flags.delta;
    VLOC_ASSIGN_OR_RETURN(options.delta_unit, ParseDeltaUnitName(flags.unit));
    options.rel_delta_tol = flags.delta_tol;
    options.all_pairs = flags.all_pairs;
    VLOC_ASSIGN_OR_RETURN(RpeResult rpe, ComputeRpe(e.gt, est, options));
    e.num_pairs = rpe.pairs.size();
    e.gt_from_est = rpe.gt_from_est;
    e.est_aligned = std::move(rpe.est_aligned);
    e.errors = std::move(rpe.errors);
  }

  PrintTable(e, flags);
  if (!flags.json_path.empty()) VLOC_RETURN_IF_ERROR(WriteJson(e, flags));
  if (!flags.plot_dir.empty()) VLOC_RETURN_IF_ERROR(WritePlots(e, flags.plot_dir));
  return Status::Ok();
}

struct PlotFlags {
  std::string map_path;
  std::string gt_path;
  std::vector<std::string> estimates;  // NAME=FILE
  std::string out_path;
  std::string title = "Localized run in the map frame (not aligned)";
  std::string format = "auto";
};

// "NAME=FILE" split at the first '='; both parts must be non-empty.
Result<std::pair<std::string, std::string>> ParseNamedFile(const std::string& text) {
  const size_t equals = text.find('=');
  if (equals == std::string::npos || equals == 0 || equals + 1 == text.size()) {
    return InvalidArgument("--est '" + text + "': expected NAME=FILE");
  }
  return std::make_pair(text.substr(0, equals), text.substr(equals + 1));
}

Status RunPlot(const PlotFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(const TrajectoryFormat format, ParseTrajectoryFormatName(flags.format));
  // Every flag is checked before the map, the largest input, is read.
  std::vector<std::pair<std::string, std::string>> estimate_files;
  for (const std::string& text : flags.estimates) {
    VLOC_ASSIGN_OR_RETURN(auto named, ParseNamedFile(text));
    estimate_files.push_back(std::move(named));
  }
  VLOC_ASSIGN_OR_RETURN(const Trajectory gt, ReadInput(flags.gt_path, format, "", "ground truth"));
  std::vector<std::pair<std::string, Trajectory>> estimates;
  for (const auto& [name, path] : estimate_files) {
    VLOC_ASSIGN_OR_RETURN(Trajectory est, ReadInput(path, format, "", "estimate"));
    estimates.emplace_back(name, std::move(est));
  }
  VLOC_ASSIGN_OR_RETURN(const PriorMap map, LoadMap(flags.map_path));
  std::vector<Eigen::Vector3d> points;
  points.reserve(map.points().size());
  for (const MapPoint& point : map.points()) points.push_back(point.position_in_map);
  VLOC_RETURN_IF_ERROR(viz::WriteMapTopViewPng(flags.out_path, points, gt, estimates, flags.title));
  std::printf("wrote %s (%zu map points, ground truth and %zu estimates)\n", flags.out_path.c_str(),
              points.size(), estimates.size());
  return Status::Ok();
}

void AddCommonOptions(CLI::App* command, EvalFlags& flags, const char* default_align) {
  command->add_option("--gt", flags.gt_path, "Ground-truth trajectory file")->required();
  command->add_option("--est", flags.est_path, "Estimated trajectory file")->required();
  command->add_option("--align", flags.align,
                      std::string("Alignment of the estimate onto the ground truth: none, se3 or "
                                  "sim3 (default ") + default_align + ")");
  command->add_option("--max-diff", flags.max_diff_s,
                      "Largest time difference of an associated pair, seconds (default 0.01)");
  command->add_option("--offset", flags.offset_s,
                      "Time offset added to the estimate's timestamps, seconds (default 0)");
  command->add_option("--relation", flags.relation,
                      "Headline error: trans (translation, m) or rot (rotation angle, deg)");
  command->add_option("--format", flags.format,
                      "File format of both trajectories: auto, tum, euroc or kitti (default auto)");
  command->add_option("--gt-times", flags.gt_times, "KITTI times file of the ground truth");
  command->add_option("--est-times", flags.est_times, "KITTI times file of the estimate");
  command->add_option("--json", flags.json_path, "Write the results as JSON to this file");
  command->add_option("--plot", flags.plot_dir,
                      "Write PNG plots (top view, errors over time) into this folder");
}

}  // namespace

void RegisterEvalCommands(CLI::App& root, CommandTable& table) {
  CLI::App* eval = root.add_subcommand("eval", "Evaluate an estimated trajectory (evo-compatible)");
  eval->require_subcommand(1);

  auto ate_flags = std::make_shared<EvalFlags>();
  CLI::App* ate = table.Add(*eval, "ate", "Absolute trajectory error, as evo_ape computes it",
                            [ate_flags]() { return RunEval(Metric::kAte, *ate_flags); });
  AddCommonOptions(ate, *ate_flags, "se3");

  auto rpe_flags = std::make_shared<EvalFlags>();
  CLI::App* rpe = table.Add(*eval, "rpe", "Relative pose error, as evo_rpe computes it",
                            [rpe_flags]() { return RunEval(Metric::kRpe, *rpe_flags); });
  AddCommonOptions(rpe, *rpe_flags, "none");
  rpe->add_option("--delta", rpe_flags->delta, "Pair distance (default 1)");
  rpe->add_option("--unit", rpe_flags->unit, "Unit of --delta: frames or m (default frames)");
  rpe->add_option("--delta-tol", rpe_flags->delta_tol,
                  "Relative tolerance of a metre delta with --all-pairs (default 0.1)");
  rpe->add_flag("--all-pairs", rpe_flags->all_pairs,
                "Use every pair at the delta instead of consecutive pairs");

  auto plot_flags = std::make_shared<PlotFlags>();
  CLI::App* plot = table.Add(*eval, "plot",
                             "Top view of a localized run: map points, ground truth and estimates "
                             "in the map frame (PNG)",
                             [plot_flags]() { return RunPlot(*plot_flags); });
  plot->add_option("--map", plot_flags->map_path, "Prior map (.vmap)")->required();
  plot->add_option("--gt", plot_flags->gt_path, "Ground-truth trajectory file")->required();
  plot->add_option("--est", plot_flags->estimates,
                   "Estimated trajectory as NAME=FILE, NAME in the legend (repeatable)")
      ->required();
  plot->add_option("--out", plot_flags->out_path, "PNG file to write")->required();
  plot->add_option("--title", plot_flags->title, "Title of the picture");
  plot->add_option("--format", plot_flags->format,
                   "File format of the trajectories: auto, tum, euroc or kitti (default auto)");
}

}  // namespace vloc::apps
