#pragma once

// The synthetic test world: one level of a parking garage, about 48 m x 36 m x 2.8 m, built from
// textured axis-aligned quads and boxes (floor with bay lines and arrows, pillars with numbers,
// walls with posters and signs, ceiling beams, pipes and lamps, parked cars, openings in the
// south and east walls with vegetation and facades outside).
//
// Frames and units: world frame z up, floor at z = 0, metres. Each World knows its exact
// geometry: Triangles() is the full triangle list and RayCast() the exact first hit.
//
// A world is a pure function of WorldOptions: `seed` decides the layout, textures and parked
// cars; `variant` > 0 gives the same place after long-term change (posters replaced, markings
// repainted, vegetation in another season, cars moved, walls repainted), keeping the structure.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vloc/synth/texture.h"

namespace vloc::synth {

struct WorldOptions {
  std::uint64_t seed = 1;
  int variant = 0;  // 0 = reference; 1, 2, ... = changed versions of the same place
};

enum class MaterialKind {
  kIndoor,    // lit by ambient, lamps and sun through the openings
  kOutdoor,   // outside the building: lit by the sky and the sun
  kEmissive,  // lamp tubes: their own radiance
};

struct Material {
  std::string name;
  Texture texture;
  MaterialKind kind = MaterialKind::kIndoor;
  int lamp_group = -1;  // kEmissive lamp tubes: the Lamp::group they belong to
};

struct Vertex {
  float position[3];
  float normal[3];
  float uv[2];
};

// Triangles of one material, indexed: a list of planar quads, quad q being vertices 4q..4q+3 at
// the corners c, c + edge_u, c + edge_u + edge_v, c + edge_v (the normal edge_u x edge_v points
// to the side the quad is seen from), and indices 6q..6q+5 its two triangles.
struct Mesh {
  int material = 0;
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;
};

struct Triangle {
  Eigen::Vector3d a, b, c;
  int material = 0;
};

// The point of `triangle` nearest to `p` (vertex, edge or interior region; Ericson, Real-Time
// Collision Detection, 5.1.5). For checks against the world's true geometry.
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Triangle& triangle);
// Distance from `p` to the nearest of `triangles` (+inf when there are none).
double DistanceToSurface(const Eigen::Vector3d& p, const std::vector<Triangle>& triangles);

struct Lamp {
  Eigen::Vector3d position;  // world, metres
  int group = 0;             // lamps of one circuit share a group (switched together)
};

// The axis-aligned bounding box of a driving loop around the central block: the loop runs along
// the rectangle [x_min, x_max] x [y_min, y_max] at floor level with rounded corners.
struct DrivingLoop {
  double x_min = 8.0, x_max = 40.0, y_min = 8.0, y_max = 28.0;
  double corner_radius = 3.0;
};

struct RayHit {
  double distance = 0.0;  // along the unit direction, metres
  Eigen::Vector3d point;
  int material = 0;
};

class World {
 public:
  static World Build(const WorldOptions& options);

  const WorldOptions& options() const { return options_; }
  const std::vector<Material>& materials() const { return materials_; }
  const std::vector<Mesh>& meshes() const { return meshes_; }
  const std::vector<Lamp>& lamps() const { return lamps_; }
  const DrivingLoop& loop() const { return loop_; }
  // Interior extent: [0, size.x] x [0, size.y] x [0, size.z].
  Eigen::Vector3d size() const { return size_; }

  // Every triangle of every mesh, in world coordinates.
  std::vector<Triangle> Triangles() const;
  // First surface hit by the ray origin + t * direction, t in (min_distance, max_distance];
  // `direction` need not be unit (distance is then in units of |direction|). Brute force over
  // all triangles: for tests and checks, not for rendering.
  std::optional<RayHit> RayCast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                double min_distance = 1e-6, double max_distance = 1e3) const;
  // Number of triangles.
  size_t triangle_count() const;

 private:
  friend class WorldBuilder;
  WorldOptions options_;
  std::vector<Material> materials_;
  std::vector<Mesh> meshes_;  // one per material, same order
  std::vector<Lamp> lamps_;
  DrivingLoop loop_;
  Eigen::Vector3d size_ = Eigen::Vector3d(48.0, 36.0, 2.8);
};

}  // namespace vloc::synth
