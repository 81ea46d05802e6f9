// The particle store: one struct-of-arrays (hot columns the step touches every time) and a
// table of shared shapes (many grains, few shapes). libdem never looks inside a shape: it
// asks the shape table for a PosedShape and calls the support map through it.
//
// Frames (one place to get them right):
//  - shape frame: the poly-superellipsoid's own axes, origin at its geometric centre;
//  - principal frame: origin at the mass centre, axes = principal axes of inertia;
//  - particle orientation q rotates principal-frame vectors into the world;
//  - world <- shape = R(q) * P^T, where P = principal_to_shape (columns = principal axes
//    expressed in the shape frame). PosedShape wants exactly that matrix.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include <Eigen/Geometry>

#include "grains/contact/contact.h"
#include "grains/shape/mass_properties.h"
#include "grains/shape/posed_shape.h"

namespace grains::dem {

// One shared shape. `scale` multiplies every length of `base` (radius expansion scales all
// shapes of a world at once, so it lives here and not per particle).
struct ShapeEntry {
  PolySuperellipsoid base;       // as generated / read from the library
  PolySuperellipsoid shape;      // base scaled by `scale`: what contact detection sees
  double scale = 1;
  MassProperties unit;           // of `base` at density 1
  Mat3 principal_to_shape = Mat3::Identity();
  contact::Bound base_bound;     // of `base` about its mass centre: exact radius + box (once per shape)
  contact::Bound bound;          // the same at the current scale: what collide() is given
  bool sphere = false;

  explicit ShapeEntry(const PolySuperellipsoid& s);
  void set_scale(double s);
  double volume() const { return unit.volume * scale * scale * scale; }
  Vec3 mass_centre() const { return unit.mass_centre * scale; }  // shape frame
  // Principal moments per unit density at the current scale (length^5).
  // (s^5 as products: pow() per particle per step was a tenth of a radius-expansion step)
  Vec3 moments_per_density() const {
    const double s2 = scale * scale;
    return unit.principal_moments * (s2 * s2 * scale);
  }
  double bounding_radius() const { return bound.radius; }
  // Radius of the sphere of equal volume (Hertz contact radius of non-spherical grains).
  // Cached (set by the constructor and set_scale): the contact loop needs it per contact,
  // and a cube root per contact was a quarter of a settled Hertz sphere step.
  double equivalent_radius() const { return equivalent_radius_; }

 private:
  // The unit shape's cube root once; set_scale multiplies (a cbrt per shape per step of
  // radius growth was another tenth of the step).
  void refresh_equivalent_radius() { equivalent_radius_ = unit_equivalent_radius_ * scale; }
  double unit_equivalent_radius_ = 0;
  double equivalent_radius_ = 0;
};

struct ShapeTable {
  std::vector<ShapeEntry> entries;
  std::uint32_t add(const PolySuperellipsoid& s);  // deduplicates identical shapes
  const ShapeEntry& operator[](std::uint32_t i) const { return entries[i]; }
  ShapeEntry& operator[](std::uint32_t i) { return entries[i]; }
  std::size_t size() const { return entries.size(); }
  bool all_spheres() const;
};

// What every walk over a store's columns (resize, permute, copy, the spatial sort, both
// directions of a checkpoint) needs to know of one column: each store lists its columns ONCE,
// in its `columns` function, and every such walk goes through that list, so that a new
// column cannot be forgotten by one of them.
struct ColumnInfo {
  // Optional columns are either empty or full length, after what the world uses:
  enum Only : std::uint8_t { Always, Friction, SupportCache, Carry };
  const char* name;
  // The checkpoint version that first saved the column (the file's sections are written in
  // this order, oldest first); 0: not saved, derived again when a checkpoint is read.
  std::uint32_t saved_since;
  Only only = Always;
  // The pair's own indices (PairStore::i, j): not contact state, copy_state leaves them.
  bool key = false;
};

// The value a new row of a column starts with.
template <class T>
T column_fill() {
  if constexpr (std::is_same_v<T, Vec3>) return Vec3::Zero();
  else if constexpr (std::is_same_v<T, Mat3>) return Mat3::Identity();
  else if constexpr (std::is_same_v<T, Quat>) return Quat::Identity();
  else return T{};
}

// Hot columns: positions are of the MASS CENTRE. Angular velocity and torque are world
// frame. `rot` caches world <- shape for non-spherical particles (refreshed after every
// drift), so that every contact of a particle reuses it.
struct Particles {
  std::vector<Vec3> x, v;
  std::vector<Vec3> omega;             // angular velocity
  std::vector<Vec3> f, t;
  std::vector<Quat> q;                 // world <- principal
  std::vector<Mat3> rot;               // world <- shape (cache)
  std::vector<double> mass, inv_mass;
  std::vector<Vec3> inertia;           // principal moments
  std::vector<double> radius;          // bounding radius about the mass centre
  std::vector<std::uint32_t> shape, material;
  std::vector<std::int64_t> id;        // stable over spatial sorting
  std::vector<std::uint8_t> fixed;     // 1: not integrated (boundary grains)
  // Copies of the particle's shape entry that every step reads (World::refresh_shape_columns):
  // the entries are ~600 bytes each, one per grain in a random packing, and the load of
  // `sphere` per near pair and of `principal_to_shape` per drift missed the cache (perf on
  // the 5000-grain poly shear: 14 % of the step's samples on those two loads; the copies
  // made the carried step ~0.8x as long, bit-identical).
  std::vector<std::uint8_t> sphere;    // shapes[shape[k]].sphere
  std::vector<Mat3> axes;              // shapes[shape[k]].principal_to_shape
  // Upper bound of how far any point of the grain moved in the last drift (worlds with
  // non-spherical grains only; not saved: every step's drift rewrites it before use).
  std::vector<double> motion;

  // THE list of the columns: f(info, column of each store given) for every column, in the
  // order checkpoints write them.
  template <class F, class... S>
  static void columns(F&& f, S&... s) {
    f(ColumnInfo{"x", 1}, s.x...);
    f(ColumnInfo{"v", 1}, s.v...);
    f(ColumnInfo{"omega", 1}, s.omega...);
    f(ColumnInfo{"f", 1}, s.f...);
    f(ColumnInfo{"t", 1}, s.t...);
    f(ColumnInfo{"q", 1}, s.q...);
    f(ColumnInfo{"rot", 1}, s.rot...);
    f(ColumnInfo{"mass", 1}, s.mass...);
    f(ColumnInfo{"inv_mass", 1}, s.inv_mass...);
    f(ColumnInfo{"inertia", 1}, s.inertia...);
    f(ColumnInfo{"radius", 1}, s.radius...);
    f(ColumnInfo{"shape", 1}, s.shape...);
    f(ColumnInfo{"material", 1}, s.material...);
    f(ColumnInfo{"id", 1}, s.id...);
    f(ColumnInfo{"fixed", 1}, s.fixed...);
    f(ColumnInfo{"sphere", 0}, s.sphere...);
    f(ColumnInfo{"axes", 0}, s.axes...);
    f(ColumnInfo{"motion", 0}, s.motion...);
  }
  template <class F>
  void for_each_column(F&& f) { columns(f, *this); }
  template <class F>
  void for_each_column(F&& f) const { columns(f, *this); }

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  // Appends a particle at rest. mass and inertia are filled by World::refresh_mass(), sphere
  // and axes by World::refresh_shape_columns().
  std::size_t add(std::uint32_t shape_id, std::uint32_t material_id, const Vec3& pos, const Quat& q);
  // new index k holds old particle perm[k].
  void permute(const std::vector<std::uint32_t>& perm);
};

}  // namespace grains::dem
