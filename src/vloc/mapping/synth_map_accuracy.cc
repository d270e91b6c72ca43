// vloc_mapping_synth_accuracy SYNTH_DIR SESSION MAP: the error of a map built on a session of the
// synthetic world (`vloc synth`) against the world's exact geometry. For every map point, the
// ray from the nearest observing keyframe's centre through the point is cast into the world;
// the error is the distance between the point and the first surface hit (along that ray). Prints
// RMS, median and 90th percentile, and the same for points within 5 m and 10 m of their camera.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "vloc/map/map_io.h"
#include "vloc/synth/session.h"
#include "vloc/synth/synth.h"
#include "vloc/synth/world.h"

namespace {

void Print(const char* label, std::vector<double> errors) {
  if (errors.empty()) {
    std::printf("%-12s no points\n", label);
    return;
  }
  std::sort(errors.begin(), errors.end());
  double sum = 0;
  for (double e : errors) sum += e * e;
  std::printf("%-12s %6zu points  rms %.4f m  median %.4f m  p90 %.4f m\n", label, errors.size(),
              std::sqrt(sum / errors.size()), errors[errors.size() / 2], errors[errors.size() * 9 / 10]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s SYNTH_DIR SESSION MAP\n", argv[0]);
    return 2;
  }
  const auto manifest = vloc::synth::ReadSynthManifest(argv[1]);
  if (!manifest.ok()) return std::fprintf(stderr, "%s\n", manifest.status().ToString().c_str()), 3;
  const auto spec = vloc::synth::MakeSessionSpec(argv[2]);
  if (!spec.ok()) return std::fprintf(stderr, "%s\n", spec.status().ToString().c_str()), 3;
  const auto map = vloc::LoadMap(argv[3]);
  if (!map.ok()) return std::fprintf(stderr, "%s\n", map.status().ToString().c_str()), 3;
  const vloc::synth::World world = vloc::synth::World::Build({manifest->seed, spec->world_variant});
  std::vector<double> all, near5, near10, missed;
  for (const vloc::MapPoint& p : map->points()) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    for (const vloc::MapObservation& o : p.observations) {
      const Eigen::Vector3d c = map->FindKeyframe(o.keyframe)->center_in_map();
      if ((c - p.position_in_map).norm() < best) {
        best = (c - p.position_in_map).norm();
        center = c;
      }
    }
    const Eigen::Vector3d direction = (p.position_in_map - center).normalized();
    const auto hit = world.RayCast(center, direction);
    if (!hit) {
      missed.push_back(0);
      continue;
    }
    const double error = std::abs(hit->distance - best);
    all.push_back(error);
    if (best <= 5) near5.push_back(error);
    if (best <= 10) near10.push_back(error);
  }
  Print("all", all);
  Print("within 10 m", near10);
  Print("within 5 m", near5);
  std::printf("rays without a hit: %zu\n", missed.size());
  return 0;
}
