// vloc_mapping_synth_accuracy SYNTH_DIR SESSION MAP: the error of a map built on a session of the
// synthetic world (`vloc synth`) against the world's exact geometry (synth/world.h).
//
// Two errors per map point, each summarised as RMS, median and 90th percentile:
//   to surface  distance from the point to the nearest triangle of the world (the "accuracy" of
//               multi-view-stereo benchmarks); this is the error the 2 cm target means.
//   along ray   |distance to the point - distance to the first surface hit| along the ray from
//               the nearest observing keyframe's centre through the point (a depth error; on
//               grazing surfaces such as floor and ceiling a small angular error makes it large).
// The along-ray error is also broken down by the number of observing keyframes.
// A measurement tool, not a test: it prints, and exits non-zero only on bad input.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "vloc/map/map_io.h"
#include "vloc/mapping/internal/error_summary.h"
#include "vloc/mapping/internal/session_world.h"
#include "vloc/synth/world.h"

namespace {

void Print(const std::string& label, std::vector<double> errors) {
  if (errors.empty()) {
    std::printf("%-18s no points\n", label.c_str());
    return;
  }
  const vloc::internal::ErrorSummary s = vloc::internal::SummarizeErrors(std::move(errors));
  std::printf("%-18s %6zu points  rms %.4f m  median %.4f m  p90 %.4f m\n", label.c_str(), s.n,
              s.rms, s.median, s.p90);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s SYNTH_DIR SESSION MAP\n", argv[0]);
    return 2;
  }
  const auto world = vloc::internal::SessionWorld(argv[1], argv[2]);
  if (!world.ok()) return std::fprintf(stderr, "%s\n", world.status().ToString().c_str()), 3;
  const auto map = vloc::LoadMap(argv[3]);
  if (!map.ok()) return std::fprintf(stderr, "%s\n", map.status().ToString().c_str()), 3;
  const std::vector<vloc::synth::Triangle> triangles = world->Triangles();

  std::vector<double> surface, ray, ray_near5;
  std::vector<std::vector<double>> ray_by_views(6);
  size_t missed = 0;
  for (const vloc::MapPoint& p : map->points()) {
    surface.push_back(vloc::synth::DistanceToSurface(p.position_in_map, triangles));

    double distance = std::numeric_limits<double>::infinity();
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    for (const vloc::MapObservation& o : p.observations) {
      const Eigen::Vector3d c = map->FindKeyframe(o.keyframe)->center_in_map();
      if ((c - p.position_in_map).norm() < distance) {
        distance = (c - p.position_in_map).norm();
        center = c;
      }
    }
    const auto hit = world->RayCast(center, (p.position_in_map - center).normalized());
    if (!hit) {
      ++missed;
      continue;
    }
    const double error = std::abs(hit->distance - distance);
    ray.push_back(error);
    if (distance <= 5) ray_near5.push_back(error);
    ray_by_views[std::min<size_t>(p.observations.size(), 5)].push_back(error);
  }
  std::printf("map %s: %zu points against %zu triangles of %s/%s\n", argv[3], map->points().size(),
              triangles.size(), argv[1], argv[2]);
  Print("to surface", surface);
  Print("along ray", ray);
  Print("along ray <= 5 m", ray_near5);
  for (size_t v = 2; v < ray_by_views.size(); ++v) {
    Print("along ray " + std::to_string(v) + (v == 5 ? "+ views" : " views"), ray_by_views[v]);
  }
  std::printf("rays without a hit: %zu\n", missed);
  return 0;
}
