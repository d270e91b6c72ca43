#include "vloc/synth/check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

#include "vloc/dataset/vloc_format.h"
#include "vloc/synth/session.h"
#include "vloc/synth/synth.h"
#include "vloc/synth/world.h"
#include "vloc/util/file.h"

namespace vloc::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct View {
  cv::Mat image;  // BGR
  Rigid3d world_from_cam;
  const World* world = nullptr;
};

Eigen::Vector3d RayDirection(const Camera& camera, double u, double v, const Rigid3d& world_from_cam) {
  const Eigen::Vector3d in_cam((u - camera.cx()) / camera.fx(), (v - camera.cy()) / camera.fy(), 1.0);
  return world_from_cam.rotation * in_cam;
}

// Correct matches of a pair (see the header).
int CountCorrect(const View& a, const View& b, const Camera& camera,
                 const std::vector<PointMatch>& matches, double max_px) {
  int correct = 0;
  const Eigen::Vector3d origin_a = a.world_from_cam.translation;
  const Eigen::Vector3d origin_b = b.world_from_cam.translation;
  const Rigid3d b_from_world = b.world_from_cam.Inverse();
  for (const PointMatch& m : matches) {
    const auto hit = a.world->RayCast(origin_a, RayDirection(camera, m.xa, m.ya, a.world_from_cam));
    if (!hit) continue;
    const Eigen::Vector3d in_b = b_from_world * hit->point;
    if (in_b.z() <= 0.05) continue;
    const double u = camera.fx() * in_b.x() / in_b.z() + camera.cx();
    const double v = camera.fy() * in_b.y() / in_b.z() + camera.cy();
    if (std::hypot(u - m.xb, v - m.yb) > max_px) continue;
    const Eigen::Vector3d to_point = hit->point - origin_b;
    const auto hit_b = b.world->RayCast(origin_b, to_point.normalized());
    if (!hit_b || hit_b->distance < to_point.norm() * 0.98 - 0.02) continue;  // occluded in b
    ++correct;
  }
  return correct;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Median(const std::vector<int>& values) {
  return Median(std::vector<double>(values.begin(), values.end()));
}

double Heading(const Rigid3d& world_from_cam) {
  const Eigen::Vector3d forward = world_from_cam.rotation * Eigen::Vector3d::UnitZ();
  return std::atan2(forward.y(), forward.x());
}

void Summarize(double same_median, SessionDifficulty* row) {
  row->median_correct = Median(row->correct_matches);
  row->median_total = Median(row->total_matches);
  row->ratio_to_same = same_median > 0 ? row->median_correct / same_median : 0.0;
}

}  // namespace

Result<CheckReport> CheckDifficulty(const std::string& dir, const CheckOptions& options,
                                    const std::vector<CheckFeature>& features) {
  if (features.empty()) return InvalidArgument("synth check: no features to evaluate");
  VLOC_ASSIGN_OR_RETURN(const SynthManifest manifest, ReadSynthManifest(dir));
  if (std::find(manifest.sessions.begin(), manifest.sessions.end(), options.map_session) ==
      manifest.sessions.end()) {
    return NotFound(JoinPath(dir, "synth.yaml") + ": no session '" + options.map_session + "'");
  }
  std::map<int, std::unique_ptr<World>> worlds;
  auto world_for = [&](int variant) -> const World* {
    auto& w = worlds[variant];
    if (!w) w = std::make_unique<World>(World::Build({manifest.seed, variant}));
    return w.get();
  };
  VLOC_ASSIGN_OR_RETURN(const Sequence map, ReadVlocSequence(JoinPath(dir, options.map_session)));
  const Camera camera = map.calibration().camera;
  auto load_view = [&](const Sequence& sequence, size_t index, int variant) -> Result<View> {
    VLOC_ASSIGN_OR_RETURN(Frame frame, sequence.LoadFrame(index));
    const auto pose = sequence.ReferencePoseAt(index);
    if (!pose) return NotFound(sequence.info().directory + ": frame " + std::to_string(index) + " has no pose");
    View view;
    view.image = frame.left;
    view.world_from_cam = *pose;
    view.world = world_for(variant);
    return view;
  };

  CheckReport report;
  for (const CheckFeature& feature : features) {
    report.features.emplace_back();
    report.features.back().feature = feature.name;
    report.features.back().matching = feature.matching;
    report.features.back().same_condition.session = options.map_session + " (same condition)";
  }
  // Every feature sees the same pairs.
  auto evaluate = [&](const View& a, const View& b, int session_index) -> Status {
    for (size_t f = 0; f < features.size(); ++f) {
      VLOC_ASSIGN_OR_RETURN(const std::vector<PointMatch> matches, features[f].matcher(a.image, b.image));
      FeatureDifficulty& fd = report.features[f];
      SessionDifficulty& row = session_index < 0 ? fd.same_condition : fd.cross_condition[session_index];
      row.correct_matches.push_back(CountCorrect(a, b, camera, matches, options.max_reprojection_px));
      row.total_matches.push_back(static_cast<int>(matches.size()));
    }
    return Status::Ok();
  };

  const int pairs = std::max(1, options.max_pairs_per_session);
  const size_t n = map.size();
  for (int p = 0; p < pairs && n > 2; ++p) {
    const size_t i = (n - 2) * p / pairs;
    VLOC_ASSIGN_OR_RETURN(const View a, load_view(map, i, 0));
    VLOC_ASSIGN_OR_RETURN(const View b, load_view(map, i + 2, 0));
    VLOC_RETURN_IF_ERROR(evaluate(a, b, -1));
  }

  std::vector<Rigid3d> map_poses;
  for (size_t i = 0; i < n; ++i) map_poses.push_back(map.ReferencePoseAt(i).value_or(Rigid3d()));
  int session_index = 0;
  for (const std::string& name : manifest.sessions) {
    if (name == options.map_session || name.find("_reverse") != std::string::npos) continue;
    VLOC_ASSIGN_OR_RETURN(const SessionSpec spec, MakeSessionSpec(name));
    VLOC_ASSIGN_OR_RETURN(const Sequence query, ReadVlocSequence(JoinPath(dir, name)));
    for (FeatureDifficulty& fd : report.features) {
      fd.cross_condition.emplace_back();
      fd.cross_condition.back().session = name;
    }
    for (int p = 0; p < pairs && query.size() > 0; ++p) {
      const size_t qi = query.size() * p / pairs;
      const auto q_pose = query.ReferencePoseAt(qi);
      if (!q_pose) continue;
      size_t best = n;
      double best_distance = options.max_pair_distance_m;
      for (size_t i = 0; i < n; ++i) {
        double dh = std::abs(Heading(map_poses[i]) - Heading(*q_pose));
        dh = std::min(dh, 2 * kPi - dh);
        const double d = (map_poses[i].translation - q_pose->translation).norm();
        if (dh < 20.0 * kPi / 180.0 && d < best_distance) {
          best_distance = d;
          best = i;
        }
      }
      if (best == n) continue;
      VLOC_ASSIGN_OR_RETURN(const View a, load_view(map, best, 0));
      VLOC_ASSIGN_OR_RETURN(const View b, load_view(query, qi, spec.world_variant));
      VLOC_RETURN_IF_ERROR(evaluate(a, b, session_index));
    }
    ++session_index;
  }
  for (FeatureDifficulty& fd : report.features) {
    Summarize(Median(fd.same_condition.correct_matches), &fd.same_condition);
    std::vector<double> ratios, corrects;
    for (SessionDifficulty& row : fd.cross_condition) {
      Summarize(fd.same_condition.median_correct, &row);
      ratios.push_back(row.ratio_to_same);
      corrects.push_back(row.median_correct);
    }
    fd.median_cross_ratio = Median(ratios);
    fd.median_cross_correct = Median(corrects);
  }
  return report;
}

std::string FormatCheckReport(const CheckReport& report) {
  std::ostringstream out;
  char line[256];
  out << "correct = true reprojection within 3 px; medians over frame pairs\n";
  for (const FeatureDifficulty& fd : report.features) {
    if (!fd.matching.empty()) out << fd.feature << ": " << fd.matching << "\n";
  }
  std::snprintf(line, sizeof(line), "%-8s %-22s %6s %10s %10s %10s\n", "feature", "session", "pairs",
                "correct", "matches", "% of same");
  out << line;
  for (const FeatureDifficulty& fd : report.features) {
    auto row = [&](const SessionDifficulty& r) {
      std::snprintf(line, sizeof(line), "%-8s %-22s %6zu %10.1f %10.1f %10d\n", fd.feature.c_str(),
                    r.session.c_str(), r.correct_matches.size(), r.median_correct, r.median_total,
                    static_cast<int>(std::lround(100 * r.ratio_to_same)));
      out << line;
    };
    row(fd.same_condition);
    for (const SessionDifficulty& r : fd.cross_condition) row(r);
  }
  for (const FeatureDifficulty& fd : report.features) {
    std::snprintf(line, sizeof(line),
                  "%s across conditions: median %.1f correct matches, %d %% of same condition%s\n",
                  fd.feature.c_str(), fd.median_cross_correct,
                  static_cast<int>(std::lround(100 * fd.median_cross_ratio)),
                  fd.feature == "orb" ? " (aim: below 25 %)" : "");
    out << line;
  }
  return out.str();
}

}  // namespace vloc::synth
