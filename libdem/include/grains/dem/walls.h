// Walls: infinite planes (optionally grouped into a box) and triangle meshes. Each wall
// may move with a velocity (set by the scene or by an effect such as servo_walls each
// step); the world integrates wall positions and measures the force, contact count and
// stiffness sum on every wall, which the servo and the stress output read.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"
#include "grains/shape/posed_shape.h"

namespace grains::dem {

struct FacetMesh;  // grains/dem/mesh_wall.h

struct Wall {
  enum class Kind : std::uint8_t { Plane, Mesh } kind = Kind::Plane;
  std::string name;
  std::uint32_t material = 0;
  Vec3 point = Vec3::Zero();    // plane: a point on it; mesh: translation of the vertices
  Vec3 normal = Vec3::UnitZ();  // plane: unit, pointing to the side the particles are on
  Vec3 velocity = Vec3::Zero();
  // Mesh walls: triangles in the mesh's own coordinates, welded, with their adjacency and
  // facet grid (shared: copies of a world share one mesh; the grid stays in mesh
  // coordinates, and a particle is looked up there, so a rotating mesh needs no rebuild).
  // The mesh moves rigidly: it translates with `velocity` and turns with `angular_velocity`
  // (rad/s, world frame) about its pivot `centre` (mesh coordinates), which moves with it:
  //   world = point + centre + R (vertex - centre),   R = orientation (mesh -> world).
  // Without rotation R = I exactly and world = point + vertex, bit for bit.
  Vec3 angular_velocity = Vec3::Zero();
  Vec3 centre = Vec3::Zero();
  Quat orientation = Quat::Identity();
  Mat3 rot = Mat3::Identity();  // orientation's matrix (a cache, set by set_orientation)
  std::shared_ptr<const FacetMesh> mesh;

  void set_orientation(const Quat& q) {
    orientation = q;
    rot = q.toRotationMatrix();
  }
  bool rotates() const { return angular_velocity != Vec3::Zero() || orientation.coeffs() != Quat::Identity().coeffs(); }
  // world = R v + shift(): R v + point + (centre - R centre); with R = I exactly point + v.
  Vec3 shift() const { return point + (centre - rot * centre); }
  Vec3 to_world(const Vec3& v) const { return rot * v + shift(); }
  Vec3 to_mesh(const Vec3& x) const { return rot.transpose() * (x - shift()); }
  // The wall's velocity at world point x (a rigid motion).
  Vec3 velocity_at(const Vec3& x) const { return velocity + angular_velocity.cross(x - (point + centre)); }
  // Advances the rigid motion by h: translation, then the exact rotation by |w| h about w.
  void move(double h) {
    point += h * velocity;
    if (angular_velocity == Vec3::Zero()) return;
    const double wn = angular_velocity.norm(), a = 0.5 * wn * h;
    const Vec3 u = (std::sin(a) / wn) * angular_velocity;
    set_orientation((Quat(std::cos(a), u.x(), u.y(), u.z()) * orientation).normalized());
  }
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
