// Walls: infinite planes (optionally grouped into a box) and triangle meshes. Each wall
// may move with a velocity (set by the scene or by an effect such as servo_walls each
// step); the world integrates wall positions and measures the force, contact count and
// stiffness sum on every wall, which the servo and the stress output read.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::dem {

struct FacetMesh;  // grains/dem/mesh_wall.h

struct Wall {
  enum class Kind : std::uint8_t { Plane, Mesh } kind = Kind::Plane;
  std::string name;
  std::uint32_t material = 0;
  Vec3 point = Vec3::Zero();    // plane: a point on it; mesh: translation of the vertices
  Vec3 normal = Vec3::UnitZ();  // plane: unit, pointing to the side the particles are on
  Vec3 velocity = Vec3::Zero();
  // Mesh walls: triangles in the mesh's own coordinates (world = point + vertex), welded,
  // with their adjacency and facet grid (shared: copies of a world share one mesh). The
  // mesh translates with `velocity`; it does not rotate.
  std::shared_ptr<const FacetMesh> mesh;
  // Measured each step (after the contact phase):
  Vec3 force = Vec3::Zero();    // total force the particles exert on the wall
  double stiffness_sum = 0;     // sum of normal stiffness of its touching contacts
  int contacts = 0;
};

// The axis-aligned box of six planes, if the scene made one: indices of its walls
// in the order x-, x+, y-, y+, z-, z+ (normals point inwards).
struct Box {
  std::array<int, 6> wall{-1, -1, -1, -1, -1, -1};
  // Current extents from the wall positions.
  Vec3 lo(const std::vector<Wall>& w) const {
    return {w[wall[0]].point.x(), w[wall[2]].point.y(), w[wall[4]].point.z()};
  }
  Vec3 hi(const std::vector<Wall>& w) const {
    return {w[wall[1]].point.x(), w[wall[3]].point.y(), w[wall[5]].point.z()};
  }
  double volume(const std::vector<Wall>& w) const {
    const Vec3 d = hi(w) - lo(w);
    return d.x() * d.y() * d.z();
  }
  // Area of box wall k (0..5) from the current extents of the other two axes.
  double area(const std::vector<Wall>& w, int k) const {
    const Vec3 d = hi(w) - lo(w);
    const int axis = k / 2;
    return d[(axis + 1) % 3] * d[(axis + 2) % 3];
  }
};

}  // namespace grains::dem
