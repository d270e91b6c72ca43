#include "vloc/synth/world.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vloc/synth/random.h"
#include "vloc/synth/texture_library.h"

namespace vloc::synth {
namespace {

constexpr double kHeight = 2.8;  // floor to ceiling, metres

// How texture coordinates follow a box face: `tile_u`, `tile_v` metres per texture repeat,
// texture v measured downwards from the ceiling height on vertical faces, so that wall bands line
// up across segments. With `stretch` the texture covers each face exactly once.
struct Mapping {
  double tile_u = 1.0;
  double tile_v = 1.0;
  bool stretch = false;
};

}  // namespace

class WorldBuilder {
 public:
  explicit WorldBuilder(const WorldOptions& options) : random_(options.seed) {
    world_.options_ = options;
  }

  int AddMaterial(std::string name, Texture texture, MaterialKind kind = MaterialKind::kIndoor) {
    world_.materials_.push_back({std::move(name), std::move(texture), kind});
    Mesh mesh;
    mesh.material = static_cast<int>(world_.materials_.size()) - 1;
    world_.meshes_.push_back(std::move(mesh));
    return static_cast<int>(world_.materials_.size()) - 1;
  }

  // The quad corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v, with texture
  // coordinates uv0 at the corner and uv1 at the opposite one.
  void AddQuad(int material, const Eigen::Vector3d& corner, const Eigen::Vector3d& edge_u,
               const Eigen::Vector3d& edge_v, const Eigen::Vector2d& uv0,
               const Eigen::Vector2d& uv1) {
    Mesh& mesh = world_.meshes_[material];
    const Eigen::Vector3d normal = edge_u.cross(edge_v).normalized();
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    const Eigen::Vector3d corners[4] = {corner, corner + edge_u, corner + edge_u + edge_v,
                                        corner + edge_v};
    const Eigen::Vector2d uvs[4] = {uv0, {uv1.x(), uv0.y()}, uv1, {uv0.x(), uv1.y()}};
    for (int i = 0; i < 4; ++i) {
      Vertex v;
      for (int k = 0; k < 3; ++k) {
        v.position[k] = static_cast<float>(corners[i][k]);
        v.normal[k] = static_cast<float>(normal[k]);
      }
      v.uv[0] = static_cast<float>(uvs[i].x());
      v.uv[1] = static_cast<float>(uvs[i].y());
      mesh.vertices.push_back(v);
    }
    for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) mesh.indices.push_back(base + i);
  }

  // A vertical quad seen from the side `normal` points to, from (x0, y0) to (x1, y1) along the
  // floor and from z0 to z1; texture u runs from the left end as seen from the front.
  void AddWallQuad(int material, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double z0,
                   double z1, const Mapping& mapping, double u_offset = 0.0) {
    const Eigen::Vector3d corner(a.x(), a.y(), z1);
    const Eigen::Vector3d edge_u(b.x() - a.x(), b.y() - a.y(), 0.0);
    const Eigen::Vector3d edge_v(0.0, 0.0, z0 - z1);
    const double length = edge_u.norm();
    Eigen::Vector2d uv0(0.0, 0.0), uv1(1.0, 1.0);
    if (!mapping.stretch) {
      uv0 = {u_offset / mapping.tile_u, (kHeight - z1) / mapping.tile_v};
      uv1 = {(u_offset + length) / mapping.tile_u, (kHeight - z0) / mapping.tile_v};
    }
    AddQuad(material, corner, edge_u, edge_v, uv0, uv1);
  }

  // An axis-aligned box; faces listed by `faces` bits (1 -x, 2 +x, 4 -y, 8 +y, 16 -z, 32 +z).
  void AddBox(int material, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
              const Mapping& mapping, int faces = 63) {
    // Vertical faces, each wound so that its normal points outwards.
    const Eigen::Vector2d c00(lo.x(), lo.y()), c10(hi.x(), lo.y()), c11(hi.x(), hi.y()),
        c01(lo.x(), hi.y());
    if (faces & 4) AddWallQuad(material, c00, c10, lo.z(), hi.z(), mapping, lo.x());
    if (faces & 2) AddWallQuad(material, c10, c11, lo.z(), hi.z(), mapping, lo.y());
    if (faces & 8) AddWallQuad(material, c11, c01, lo.z(), hi.z(), mapping, -hi.x());
    if (faces & 1) AddWallQuad(material, c01, c00, lo.z(), hi.z(), mapping, -hi.y());
    const Eigen::Vector3d dx(hi.x() - lo.x(), 0, 0), dy(0, hi.y() - lo.y(), 0);
    Eigen::Vector2d uv0(lo.x() / mapping.tile_u, lo.y() / mapping.tile_v);
    Eigen::Vector2d uv1(hi.x() / mapping.tile_u, hi.y() / mapping.tile_v);
    if (mapping.stretch) {
      uv0 = {0, 0};
      uv1 = {1, 1};
    }
    if (faces & 32) AddQuad(material, {lo.x(), lo.y(), hi.z()}, dx, dy, uv0, uv1);
    if (faces & 16) AddQuad(material, {lo.x(), lo.y(), lo.z()}, dy, dx, {uv0.y(), uv0.x()},
                            {uv1.y(), uv1.x()});
  }

  // A horizontal rectangle on the floor (decals, markings) at height z, facing up.
  void AddFloorRect(int material, double x0, double y0, double x1, double y1, double z,
                    bool rotate_texture = false) {
    if (rotate_texture) {
      AddQuad(material, {x0, y0, z}, {0, y1 - y0, 0}, {x1 - x0, 0, 0}, {0, 0}, {1, 1});
    } else {
      AddQuad(material, {x0, y1, z}, {x1 - x0, 0, 0}, {0, y0 - y1, 0}, {0, 0}, {1, 1});
    }
  }

  World Build();

 private:
  bool Changed(int what, int index, double probability) const {
    if (world_.options_.variant == 0) return false;
    return HashToUnit(HashInts(world_.options_.seed, 1000 + what, index,
                               world_.options_.variant)) < probability;
  }
  std::uint64_t VariantSeed(int what, int index, bool changed) const {
    return HashInts(world_.options_.seed, what, index, changed ? world_.options_.variant : 0);
  }

  void BuildShell();
  void BuildPillarsAndBeams();
  void BuildPosters();
  void BuildMarkings();
  void BuildCars();
  void BuildLamps();
  void BuildOutside();
  void AddCar(double cx, double cy, bool along_x, std::uint64_t seed, int index);

  World world_;
  Random random_;
  std::vector<Eigen::Vector2d> pillars_;
  int rubber_ = -1;
};

void WorldBuilder::BuildShell() {
  const std::uint64_t seed = world_.options_.seed;
  const bool changed = world_.options_.variant > 0;
  const double w = world_.size_.x(), d = world_.size_.y();
  // Floor in 8 m tiles drawn from three concrete textures, so the floor repeats only partly.
  int floors[3];
  for (int i = 0; i < 3; ++i) {
    floors[i] = AddMaterial("floor" + std::to_string(i),
                            ConcreteFloorTexture(HashInts(seed, 1, i), changed && i < 2));
  }
  for (double x = 0; x < w; x += 8.0) {
    for (double y = 0; y < d; y += 8.0) {
      const int m = floors[HashInts(seed, 2, static_cast<int>(x), static_cast<int>(y)) % 3];
      const double x1 = std::min(w, x + 8.0), y1 = std::min(d, y + 8.0);
      AddQuad(m, {x, y, 0}, {x1 - x, 0, 0}, {0, y1 - y, 0}, {x / 8.0, y / 8.0},
              {x1 / 8.0, y1 / 8.0});
    }
  }
  const int ceiling = AddMaterial("ceiling", CeilingTexture(HashInts(seed, 3)));
  AddQuad(ceiling, {0, 0, kHeight}, {0, d, 0}, {w, 0, 0}, {0, 0}, {d / 4.0, w / 4.0});

  // Walls: the band colour is repainted in changed variants.
  const Rgb band = changed ? Rgb{0.75f, 0.2f, 0.15f} : Rgb{0.12f, 0.35f, 0.65f};
  const int wall = AddMaterial("wall", WallTexture(HashInts(seed, 4), band, false));
  const int plain = AddMaterial("wall_plain", WallTexture(HashInts(seed, 5), band, true));
  const Mapping wall_map{8.0, kHeight, false};
  // West (x = 0) and north (y = d) walls are solid; part of the north wall is freshly painted.
  AddBox(wall, {-0.25, 0, 0}, {0, d, kHeight}, wall_map, 2);
  AddBox(wall, {0, d, 0}, {w * 0.5, d + 0.25, kHeight}, wall_map, 4);
  AddBox(plain, {w * 0.5, d, 0}, {w, d + 0.25, kHeight}, wall_map, 4);
  // South (y = 0) and east (x = w) walls: parapet, lintel and piers around 3 m openings.
  const double sill = 1.0, head = 2.2;
  AddBox(wall, {0, -0.25, 0}, {w, 0, sill}, wall_map, 8 | 32);
  AddBox(wall, {0, -0.25, head}, {w, 0, kHeight}, wall_map, 8 | 16);
  AddBox(wall, {w, 0, 0}, {w + 0.25, d, sill}, wall_map, 1 | 32);
  AddBox(wall, {w, 0, head}, {w + 0.25, d, kHeight}, wall_map, 1 | 16);
  for (double x = 0; x < w; x += 6.0) {
    AddBox(wall, {x, -0.25, sill}, {x + 3.0, 0, head}, wall_map, 1 | 2 | 8);
  }
  for (double y = 0; y < d; y += 6.0) {
    AddBox(wall, {w, y, sill}, {w + 0.25, y + 3.0, head}, wall_map, 1 | 4 | 8);
  }
  // Outer faces of the shell, so the building is closed for the sun's shadow map.
  const int outer = AddMaterial("facade_outer", WallTexture(HashInts(seed, 6), {0.5f, 0.5f, 0.5f}, false),
                                MaterialKind::kOutdoor);
  AddBox(outer, {-0.25, -0.25, kHeight}, {w + 0.25, d + 0.25, kHeight + 0.3}, {8.0, 8.0, false},
         1 | 2 | 4 | 8 | 32);
  AddBox(outer, {-0.25, -0.25, -0.5}, {w + 0.25, d + 0.25, 0.0}, {8.0, kHeight, false}, 1 | 2 | 4 | 8);

  // The central block (stairs and lifts) with doors.
  const int block = AddMaterial("block", WallTexture(HashInts(seed, 7), band, false));
  AddBox(block, {16, 16, 0}, {32, 20, kHeight}, wall_map, 15);
  const int door = AddMaterial("door", DoorTexture(HashInts(seed, 8)));
  AddWallQuad(door, {23.0, 15.99}, {24.2, 15.99}, 0.0, 2.1, {1, 1, true});
  AddWallQuad(door, {25.0, 20.01}, {23.8, 20.01}, 0.0, 2.1, {1, 1, true});
}

void WorldBuilder::BuildPillarsAndBeams() {
  const std::uint64_t seed = world_.options_.seed;
  auto add_pillar = [&](double x, double y) {
    for (const Eigen::Vector2d& p : pillars_) {
      if ((p - Eigen::Vector2d(x, y)).norm() < 2.0) return;
    }
    pillars_.emplace_back(x, y);
  };
  for (double x = 6; x <= 42; x += 6) {
    add_pillar(x, 4.7);
    add_pillar(x, 31.3);
    if (x > 11 && x < 37) {
      add_pillar(x, 11.3);
      add_pillar(x, 24.7);
    }
  }
  for (double y = 12; y <= 24; y += 6) {
    add_pillar(4.7, y);
    add_pillar(43.3, y);
    add_pillar(11.3, y);
    add_pillar(36.7, y);
  }
  for (size_t i = 0; i < pillars_.size(); ++i) {
    const int m = AddMaterial("pillar" + std::to_string(i),
                              PillarTexture(HashInts(seed, 20, static_cast<int>(i)),
                                            static_cast<int>(i)));
    const Eigen::Vector2d& p = pillars_[i];
    AddBox(m, {p.x() - 0.3, p.y() - 0.3, 0}, {p.x() + 0.3, p.y() + 0.3, kHeight}, {1, 1, true}, 15);
  }
  const int beam = AddMaterial("beam", CeilingTexture(HashInts(seed, 21)));
  for (double x = 6; x <= 42; x += 6) {
    AddBox(beam, {x - 0.2, 0, 2.4}, {x + 0.2, world_.size_.y(), kHeight}, {2, 2, false}, 1 | 2 | 16);
  }
  const int metal = AddMaterial("pipe", MetalTexture(HashInts(seed, 22)));
  for (double y : {9.5, 26.5}) {
    AddBox(metal, {0, y - 0.07, 2.25}, {world_.size_.x(), y + 0.07, 2.38}, {2, 0.5, false}, 63);
  }
  AddBox(metal, {9.5, 0, 2.1}, {9.64, world_.size_.y(), 2.22}, {2, 0.5, false}, 63);
}

void WorldBuilder::BuildPosters() {
  const double w = world_.size_.x(), d = world_.size_.y();
  // Candidate places: along the solid walls and the central block, facing into the garage.
  struct Place {
    Eigen::Vector2d a, b;  // left and right end as seen from the front
  };
  std::vector<Place> places;
  for (double x = 3.0; x + 1.0 < w; x += random_.Uniform(3.5, 7.0)) {
    places.push_back({{x + 1.0, d - 0.01}, {x, d - 0.01}});
  }
  for (double y = 3.0; y + 1.0 < d; y += random_.Uniform(3.5, 7.0)) {
    places.push_back({{0.01, y + 1.0}, {0.01, y}});
  }
  for (double x = 17.0; x + 1.0 < 31.0; x += random_.Uniform(2.5, 4.5)) {
    places.push_back({{x, 15.99}, {x + 1.0, 15.99}});
    places.push_back({{x + 1.0, 20.01}, {x, 20.01}});
  }
  places.push_back({{15.99, 17.5}, {15.99, 18.5}});
  places.push_back({{32.01, 18.5}, {32.01, 17.5}});
  for (size_t i = 0; i < places.size(); ++i) {
    const bool changed = Changed(1, static_cast<int>(i), 0.7);
    const bool present = !Changed(2, static_cast<int>(i), 0.15);
    if (!present) continue;
    const int m = AddMaterial("poster" + std::to_string(i),
                              PosterTexture(VariantSeed(30, static_cast<int>(i), changed)));
    const double z0 = 1.0 + 0.3 * HashToUnit(HashInts(world_.options_.seed, 31, i));
    AddWallQuad(m, places[i].a, places[i].b, z0, z0 + 1.4, {1, 1, true});
  }
  // Hanging signs over the lanes, seen from both directions.
  const Rgb colours[] = {{0.05f, 0.45f, 0.15f}, {0.08f, 0.2f, 0.6f}, {0.6f, 0.08f, 0.08f}};
  const Eigen::Vector2d signs[] = {{14, 8}, {30, 8}, {40, 14}, {40, 24}, {24, 28}, {8, 22}};
  for (int i = 0; i < 6; ++i) {
    const int m = AddMaterial("sign" + std::to_string(i),
                              SignTexture(HashInts(world_.options_.seed, 32, i), colours[i % 3]));
    const Eigen::Vector2d c = signs[i];
    const bool across_x = (c.y() == 8 || c.y() == 28);  // on the x-lanes, face along x
    const Eigen::Vector2d half = across_x ? Eigen::Vector2d(0, 0.7) : Eigen::Vector2d(0.7, 0);
    const Eigen::Vector2d offset = across_x ? Eigen::Vector2d(0.02, 0) : Eigen::Vector2d(0, 0.02);
    AddWallQuad(m, c - half - offset, c + half - offset, 2.05, 2.4, {1, 1, true});
    AddWallQuad(m, c + half + offset, c - half + offset, 2.05, 2.4, {1, 1, true});
  }
}

void WorldBuilder::BuildMarkings() {
  const bool repainted = world_.options_.variant > 0;
  const Rgb paint = repainted ? Rgb{0.9f, 0.75f, 0.1f} : Rgb{0.9f, 0.9f, 0.88f};
  const int line = AddMaterial("bay_line", PaintTexture(HashInts(world_.options_.seed, 40), paint));
  const double z = 0.004, half = 0.06;
  // Bay separators of the outer strips (south/north: along y; west/east: along x) and the inner
  // strips around the central block.
  for (double x = 5.0; x <= 43.0; x += 2.5) {
    AddFloorRect(line, x - half, 0.3, x + half, 5.0, z);
    AddFloorRect(line, x - half, 31.0, x + half, 35.7, z);
  }
  for (double y = 5.0; y <= 31.0; y += 2.5) {
    AddFloorRect(line, 0.3, y - half, 5.0, y + half, z);
    AddFloorRect(line, 43.0, y - half, 47.7, y + half, z);
  }
  for (double x = 12.0; x <= 36.0; x += 2.5) {
    AddFloorRect(line, x - half, 11.0, x + half, 16.0, z);
    AddFloorRect(line, x - half, 20.0, x + half, 25.0, z);
  }
  // Lane edge lines (dashed).
  for (double x = 6.0; x < 42.0; x += 2.0) {
    AddFloorRect(line, x, 5.1, x + 1.0, 5.22, z);
    AddFloorRect(line, x, 30.78, x + 1.0, 30.9, z);
  }
  // Arrows along the loop (counter-clockwise seen from above) and bay numbers.
  const int arrow = AddMaterial("arrow", FloorDecalTexture(HashInts(world_.options_.seed, 41), 0, paint));
  for (double x = 14.0; x <= 34.0; x += 10.0) {
    AddQuad(arrow, {x - 1.0, 7.5, z}, {0, 1.0, 0}, {2.0, 0, 0}, {0, 0}, {1, 1});  // points +x
    AddQuad(arrow, {x + 1.0, 28.5, z}, {0, -1.0, 0}, {-2.0, 0, 0}, {0, 0}, {1, 1});
  }
  for (int i = 0; i < 12; ++i) {
    const int m = AddMaterial("bay_number" + std::to_string(i),
                              FloorDecalTexture(HashInts(world_.options_.seed, 42, i), 1, paint));
    const double x = 6.25 + 2.5 * (i + 1);
    AddFloorRect(m, x - 0.4, 3.6, x + 0.4, 4.8, z, false);
    AddFloorRect(m, x - 0.4, 31.2, x + 0.4, 32.4, z, false);
  }
}

void WorldBuilder::AddCar(double cx, double cy, bool along_x, std::uint64_t seed, int index) {
  Random random(seed);
  static const Rgb kPaints[] = {{0.7f, 0.05f, 0.05f}, {0.05f, 0.1f, 0.35f}, {0.85f, 0.85f, 0.85f},
                                {0.08f, 0.08f, 0.08f}, {0.4f, 0.42f, 0.45f}, {0.1f, 0.35f, 0.15f},
                                {0.75f, 0.55f, 0.1f}};
  const Rgb paint = kPaints[random.Index(7)];
  const int body = AddMaterial("car_body" + std::to_string(index), CarBodyTexture(seed + 1, paint));
  const int cabin = AddMaterial("car_cabin" + std::to_string(index), CarCabinTexture(seed + 2, paint));
  const double half_len = random.Uniform(2.0, 2.35), half_wid = random.Uniform(0.85, 0.95);
  const double hx = along_x ? half_len : half_wid, hy = along_x ? half_wid : half_len;
  AddBox(body, {cx - hx, cy - hy, 0.3}, {cx + hx, cy + hy, 0.95}, {1, 1, true}, 63);
  const double cab = random.Uniform(0.55, 0.7);
  const double cx_len = along_x ? half_len * cab : half_wid * 0.92;
  const double cy_len = along_x ? half_wid * 0.92 : half_len * cab;
  AddBox(cabin, {cx - cx_len, cy - cy_len, 0.95}, {cx + cx_len, cy + cy_len, random.Uniform(1.35, 1.55)},
         {1, 1, true}, 63);
  if (rubber_ < 0) rubber_ = AddMaterial("rubber", RubberTexture(world_.options_.seed + 50));
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      const double wx = along_x ? cx + sx * (half_len - 0.65) : cx + sx * (half_wid - 0.1);
      const double wy = along_x ? cy + sy * (half_wid - 0.1) : cy + sy * (half_len - 0.65);
      const double rx = along_x ? 0.33 : 0.12, ry = along_x ? 0.12 : 0.33;
      AddBox(rubber_, {wx - rx, wy - ry, 0.0}, {wx + rx, wy + ry, 0.62}, {1, 1, true}, 15 | 32);
    }
  }
}

void WorldBuilder::BuildCars() {
  // Bays: centre and orientation. Occupancy and small offsets change between variants.
  struct Bay {
    double x, y;
    bool along_x;
  };
  std::vector<Bay> bays;
  for (double x = 6.25; x < 43.0; x += 2.5) {
    bays.push_back({x, 2.75, false});
    bays.push_back({x, 33.25, false});
  }
  for (double y = 6.25; y < 31.0; y += 2.5) {
    bays.push_back({2.75, y, true});
    bays.push_back({45.25, y, true});
  }
  for (double x = 13.25; x < 36.0; x += 2.5) {
    bays.push_back({x, 13.5, false});
    bays.push_back({x, 22.5, false});
  }
  for (size_t i = 0; i < bays.size(); ++i) {
    const bool moved = Changed(3, static_cast<int>(i), 0.6);
    const std::uint64_t seed = VariantSeed(60, static_cast<int>(i), moved);
    Random random(seed);
    if (!random.Chance(0.6)) continue;
    // No car where a pillar stands in the bay.
    const double reach_x = bays[i].along_x ? 2.6 : 1.3, reach_y = bays[i].along_x ? 1.3 : 2.6;
    bool blocked = false;
    for (const Eigen::Vector2d& p : pillars_) {
      blocked |= std::abs(p.x() - bays[i].x) < reach_x && std::abs(p.y() - bays[i].y) < reach_y;
    }
    if (blocked) continue;
    const double jitter_x = random.Uniform(-0.15, 0.15), jitter_y = random.Uniform(-0.2, 0.2);
    AddCar(bays[i].x + jitter_x, bays[i].y + jitter_y, bays[i].along_x, seed,
           static_cast<int>(i));
  }
}

void WorldBuilder::BuildLamps() {
  int tubes[3];
  for (int g = 0; g < 3; ++g) {
    tubes[g] = AddMaterial("lamp" + std::to_string(g), LampTexture(), MaterialKind::kEmissive);
    world_.materials_[tubes[g]].lamp_group = g;
  }
  int group = 0;
  auto add = [&](double x, double y, bool along_x) {
    for (const Lamp& l : world_.lamps_) {
      if ((l.position.head<2>() - Eigen::Vector2d(x, y)).norm() < 3.0) return;
    }
    const double hx = along_x ? 0.6 : 0.06, hy = along_x ? 0.06 : 0.6;
    AddBox(tubes[group % 3], {x - hx, y - hy, 2.3}, {x + hx, y + hy, 2.36}, {1, 1, true}, 63);
    world_.lamps_.push_back({{x, y, 2.28}, group % 3});
    ++group;
  };
  for (double x = 9.0; x <= 39.0; x += 6.0) {
    add(x, 8.0, true);
    add(x, 28.0, true);
  }
  for (double y = 14.0; y <= 22.0; y += 6.0) {
    add(8.0, y, false);
    add(40.0, y, false);
  }
  add(24.0, 34.0, true);
  add(2.5, 18.0, false);
}

void WorldBuilder::BuildOutside() {
  const std::uint64_t seed = world_.options_.seed;
  const Season season = world_.options_.variant > 0 ? Season::kAutumn : Season::kSummer;
  const int ground = AddMaterial("ground", GroundTexture(HashInts(seed, 70), season), MaterialKind::kOutdoor);
  AddQuad(ground, {-80, -80, -0.5}, {208, 0, 0}, {0, 196, 0}, {0, 0}, {26, 24.5});
  const int leaves = AddMaterial("vegetation", VegetationTexture(HashInts(seed, 71), season),
                                 MaterialKind::kOutdoor);
  Random random(HashInts(seed, 72));
  for (double x = 1.0; x < 48.0; x += random.Uniform(2.0, 4.5)) {
    const double y = -random.Uniform(2.0, 5.0), h = random.Uniform(1.5, 4.0), r = random.Uniform(0.6, 1.4);
    AddBox(leaves, {x - r, y - r, -0.5}, {x + r, y + r, h}, {2, 2, false}, 63);
  }
  for (double y = 1.0; y < 36.0; y += random.Uniform(2.0, 4.5)) {
    const double x = 48.0 + random.Uniform(2.0, 5.0), h = random.Uniform(1.5, 4.0), r = random.Uniform(0.6, 1.4);
    AddBox(leaves, {x - r, y - r, -0.5}, {x + r, y + r, h}, {2, 2, false}, 63);
  }
  const int facade = AddMaterial("buildings", FacadeTexture(HashInts(seed, 73)), MaterialKind::kOutdoor);
  AddBox(facade, {-10, -45, -0.5}, {30, -30, 18}, {10, 10, false}, 63);
  AddBox(facade, {35, -40, -0.5}, {60, -25, 12}, {10, 10, false}, 63);
  AddBox(facade, {75, -10, -0.5}, {95, 50, 20}, {10, 10, false}, 63);
}

World WorldBuilder::Build() {
  BuildShell();
  BuildPillarsAndBeams();
  BuildPosters();
  BuildMarkings();
  BuildCars();
  BuildLamps();
  BuildOutside();
  return std::move(world_);
}

World World::Build(const WorldOptions& options) { return WorldBuilder(options).Build(); }

std::vector<Triangle> World::Triangles() const {
  std::vector<Triangle> triangles;
  for (const Mesh& mesh : meshes_) {
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
      Triangle t;
      Eigen::Vector3d* corners[3] = {&t.a, &t.b, &t.c};
      for (int k = 0; k < 3; ++k) {
        const Vertex& v = mesh.vertices[mesh.indices[i + k]];
        *corners[k] = Eigen::Vector3d(v.position[0], v.position[1], v.position[2]);
      }
      t.material = mesh.material;
      triangles.push_back(t);
    }
  }
  return triangles;
}

size_t World::triangle_count() const {
  size_t n = 0;
  for (const Mesh& mesh : meshes_) n += mesh.indices.size() / 3;
  return n;
}

Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Triangle& triangle) {
  const Eigen::Vector3d& a = triangle.a;
  const Eigen::Vector3d& b = triangle.b;
  const Eigen::Vector3d& c = triangle.c;
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double DistanceToSurface(const Eigen::Vector3d& p, const std::vector<Triangle>& triangles) {
  double nearest_sq = std::numeric_limits<double>::infinity();
  for (const Triangle& t : triangles) {
    nearest_sq = std::min(nearest_sq, (ClosestPointOnTriangle(p, t) - p).squaredNorm());
  }
  return std::sqrt(nearest_sq);
}

std::optional<RayHit> World::RayCast(const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction, double min_distance,
                                     double max_distance) const {
  std::optional<RayHit> best;
  double best_t = max_distance;
  for (const Mesh& mesh : meshes_) {
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
      Eigen::Vector3d p[3];
      for (int k = 0; k < 3; ++k) {
        const Vertex& v = mesh.vertices[mesh.indices[i + k]];
        p[k] = Eigen::Vector3d(v.position[0], v.position[1], v.position[2]);
      }
      // Moller-Trumbore ray/triangle intersection.
      const Eigen::Vector3d e1 = p[1] - p[0], e2 = p[2] - p[0];
      const Eigen::Vector3d pv = direction.cross(e2);
      const double det = e1.dot(pv);
      if (std::abs(det) < 1e-14) continue;
      const double inv = 1.0 / det;
      const Eigen::Vector3d tv = origin - p[0];
      const double u = tv.dot(pv) * inv;
      if (u < 0.0 || u > 1.0) continue;
      const Eigen::Vector3d qv = tv.cross(e1);
      const double v = direction.dot(qv) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      const double t = e2.dot(qv) * inv;
      if (t > min_distance && t <= best_t) {
        best_t = t;
        best = RayHit{t, origin + t * direction, mesh.material};
      }
    }
  }
  return best;
}

}  // namespace vloc::synth
