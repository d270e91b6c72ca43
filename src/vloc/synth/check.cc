#include "vloc/synth/check.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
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

struct View {
  cv::Mat gray;
  Rigid3d world_from_cam;
  const World* world = nullptr;
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};

Features Detect(const cv::Mat& gray, int num_features) {
  Features f;
  cv::Ptr<cv::ORB> orb = cv::ORB::create(num_features);
  orb->detectAndCompute(gray, cv::noArray(), f.keypoints, f.descriptors);
  return f;
}

// Mutual nearest neighbours that pass the ratio test in the a -> b direction.
std::vector<cv::DMatch> MatchMutual(const Features& a, const Features& b, double ratio) {
  std::vector<cv::DMatch> result;
  if (a.descriptors.empty() || b.descriptors.empty() || b.descriptors.rows < 2) return result;
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> ab, ba;
  matcher.knnMatch(a.descriptors, b.descriptors, ab, 2);
  matcher.knnMatch(b.descriptors, a.descriptors, ba, 1);
  for (const auto& m : ab) {
    if (m.size() < 2 || m[0].distance >= ratio * m[1].distance) continue;
    const auto& back = ba[m[0].trainIdx];
    if (!back.empty() && back[0].trainIdx == m[0].queryIdx) result.push_back(m[0]);
  }
  return result;
}

Eigen::Vector3d RayDirection(const Camera& camera, double u, double v, const Rigid3d& world_from_cam) {
  const Eigen::Vector3d in_cam((u - camera.cx()) / camera.fx(), (v - camera.cy()) / camera.fy(), 1.0);
  return world_from_cam.rotation * in_cam;
}

// Correct matches of a pair (see the header).
int CountCorrect(const View& a, const View& b, const Camera& camera, const Features& fa,
                 const Features& fb, const std::vector<cv::DMatch>& matches, double max_px) {
  int correct = 0;
  const Eigen::Vector3d origin_a = a.world_from_cam.translation;
  const Eigen::Vector3d origin_b = b.world_from_cam.translation;
  const Rigid3d b_from_world = b.world_from_cam.Inverse();
  for (const cv::DMatch& m : matches) {
    const cv::Point2f pa = fa.keypoints[m.queryIdx].pt;
    const auto hit = a.world->RayCast(origin_a, RayDirection(camera, pa.x, pa.y, a.world_from_cam));
    if (!hit) continue;
    const Eigen::Vector3d in_b = b_from_world * hit->point;
    if (in_b.z() <= 0.05) continue;
    const double u = camera.fx() * in_b.x() / in_b.z() + camera.cx();
    const double v = camera.fy() * in_b.y() / in_b.z() + camera.cy();
    const cv::Point2f pb = fb.keypoints[m.trainIdx].pt;
    if (std::hypot(u - pb.x, v - pb.y) > max_px) continue;
    const Eigen::Vector3d to_point = hit->point - origin_b;
    const auto hit_b = b.world->RayCast(origin_b, to_point.normalized());
    if (!hit_b || hit_b->distance < to_point.norm() * 0.98 - 0.02) continue;  // occluded in b
    ++correct;
  }
  return correct;
}

double Median(std::vector<int> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Heading(const Rigid3d& world_from_cam) {
  const Eigen::Vector3d forward = world_from_cam.rotation * Eigen::Vector3d::UnitZ();
  return std::atan2(forward.y(), forward.x());
}

}  // namespace

Result<CheckReport> CheckDifficulty(const std::string& dir, const CheckOptions& options) {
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
    VLOC_ASSIGN_OR_RETURN(const Frame frame, sequence.LoadFrame(index));
    const auto pose = sequence.ReferencePoseAt(index);
    if (!pose) return NotFound(sequence.info().directory + ": frame " + std::to_string(index) + " has no pose");
    View view;
    cv::cvtColor(frame.left, view.gray, cv::COLOR_BGR2GRAY);
    view.world_from_cam = *pose;
    view.world = world_for(variant);
    return view;
  };
  auto evaluate = [&](const View& a, const View& b, SessionDifficulty* row) {
    const Features fa = Detect(a.gray, options.num_features);
    const Features fb = Detect(b.gray, options.num_features);
    const auto matches = MatchMutual(fa, fb, options.ratio);
    row->correct_matches.push_back(
        CountCorrect(a, b, camera, fa, fb, matches, options.max_reprojection_px));
    row->total_matches.push_back(static_cast<int>(matches.size()));
  };

  CheckReport report;
  report.same_condition.session = options.map_session + " (same condition)";
  const int pairs = std::max(1, options.max_pairs_per_session);
  const size_t n = map.size();
  for (int p = 0; p < pairs && n > 2; ++p) {
    const size_t i = (n - 2) * p / pairs;
    VLOC_ASSIGN_OR_RETURN(const View a, load_view(map, i, 0));
    VLOC_ASSIGN_OR_RETURN(const View b, load_view(map, i + 2, 0));
    evaluate(a, b, &report.same_condition);
  }
  report.same_condition.median_correct = Median(report.same_condition.correct_matches);
  report.same_condition.ratio_to_same = 1.0;

  std::vector<Rigid3d> map_poses;
  for (size_t i = 0; i < n; ++i) map_poses.push_back(map.ReferencePoseAt(i).value_or(Rigid3d()));
  std::vector<int> ratios_x1000;
  for (const std::string& name : manifest.sessions) {
    if (name == options.map_session || name.find("_reverse") != std::string::npos) continue;
    VLOC_ASSIGN_OR_RETURN(const SessionSpec spec, MakeSessionSpec(name));
    VLOC_ASSIGN_OR_RETURN(const Sequence query, ReadVlocSequence(JoinPath(dir, name)));
    SessionDifficulty row;
    row.session = name;
    for (int p = 0; p < pairs && query.size() > 0; ++p) {
      const size_t qi = query.size() * p / pairs;
      const auto q_pose = query.ReferencePoseAt(qi);
      if (!q_pose) continue;
      size_t best = n;
      double best_distance = options.max_pair_distance_m;
      for (size_t i = 0; i < n; ++i) {
        double dh = std::abs(Heading(map_poses[i]) - Heading(*q_pose));
        dh = std::min(dh, 2 * 3.14159265358979 - dh);
        const double d = (map_poses[i].translation - q_pose->translation).norm();
        if (dh < 20.0 * 3.14159265358979 / 180.0 && d < best_distance) {
          best_distance = d;
          best = i;
        }
      }
      if (best == n) continue;
      VLOC_ASSIGN_OR_RETURN(const View a, load_view(map, best, 0));
      VLOC_ASSIGN_OR_RETURN(const View b, load_view(query, qi, spec.world_variant));
      evaluate(a, b, &row);
    }
    row.median_correct = Median(row.correct_matches);
    row.ratio_to_same = report.same_condition.median_correct > 0
                            ? row.median_correct / report.same_condition.median_correct
                            : 0.0;
    ratios_x1000.push_back(static_cast<int>(std::lround(row.ratio_to_same * 1000)));
    report.cross_condition.push_back(std::move(row));
  }
  report.median_cross_ratio = Median(ratios_x1000) / 1000.0;
  return report;
}

std::string FormatCheckReport(const CheckReport& report) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  auto row = [&](const SessionDifficulty& r) {
    out << "  " << r.session << ": pairs " << r.correct_matches.size() << ", median correct ORB matches "
        << r.median_correct << " (of median " << Median(r.total_matches) << " mutual matches), "
        << static_cast<int>(std::lround(100 * r.ratio_to_same)) << " % of same condition\n";
  };
  out << "ORB (1000 features, mutual NN + ratio test), correct = true reprojection within 3 px:\n";
  row(report.same_condition);
  for (const auto& r : report.cross_condition) row(r);
  out << "median across conditions: " << static_cast<int>(std::lround(100 * report.median_cross_ratio))
      << " % of same condition (aim: below 25 %)\n";
  return out.str();
}

}  // namespace vloc::synth
