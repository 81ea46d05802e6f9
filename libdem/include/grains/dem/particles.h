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

class World;
struct Particles;
struct CheckpointIO;
struct GrainRows;
struct Decomposition;

// A particle column only the engine writes: what World derives from the shapes and
// materials (masses, radii, the rotation cache, ...) or keeps as the grain's identity and
// orientation. Anyone reads it; World writes it through mut(); its length changes only with
// the store's, through World (add_particle, initialise).
template <class T>
class EngineColumn {
 public:
  const T& operator[](std::size_t k) const { return v_[k]; }
  std::size_t size() const { return v_.size(); }
  bool empty() const { return v_.empty(); }
  const T* data() const { return v_.data(); }
  auto begin() const { return v_.begin(); }
  auto end() const { return v_.end(); }
  const std::vector<T>& vector() const { return v_; }

 protected:
  std::vector<T> v_;

 private:
  friend struct Particles;
  friend class World;
  friend struct CheckpointIO;
  friend struct Decomposition;
  friend struct GrainRows;
  std::vector<T>& mut() { return v_; }
};

// A particle column whose values anyone may change (positions, velocities, forces), of the
// store's length like any other.
template <class T>
class Column : public EngineColumn<T> {
 public:
  using EngineColumn<T>::operator[];
  using EngineColumn<T>::data;
  using EngineColumn<T>::begin;
  using EngineColumn<T>::end;
  T& operator[](std::size_t k) { return this->v_[k]; }
  T* data() { return this->v_.data(); }
  auto begin() { return this->v_.begin(); }
  auto end() { return this->v_.end(); }
};

// Hot columns: positions are of the MASS CENTRE. Angular velocity and torque are world
// frame. `rot` caches world <- shape for non-spherical particles (refreshed after every
// drift), so that every contact of a particle reuses it. The store's length and every
// derived column change only through World, which keeps them consistent.
struct Particles {
  Column<Vec3> x, v;
  Column<Vec3> omega;                  // angular velocity
  Column<Vec3> f, t;
  EngineColumn<Quat> q;                // world <- principal
  EngineColumn<Mat3> rot;              // world <- shape (cache)
  EngineColumn<double> mass, inv_mass;
  EngineColumn<Vec3> inertia;          // principal moments
  EngineColumn<double> radius;         // bounding radius about the mass centre
  EngineColumn<std::uint32_t> shape, material;
  EngineColumn<std::int64_t> id;       // stable over spatial sorting
  EngineColumn<std::uint8_t> fixed;    // 1: not integrated (boundary grains)
  // Copies of the particle's shape entry that every step reads (World::refresh_shape_columns):
  // the entries are ~600 bytes each, one per grain in a random packing, and the load of
  // `sphere` per near pair and of `principal_to_shape` per drift missed the cache (perf on
  // the 5000-grain poly shear: 14 % of the step's samples on those two loads; the copies
  // made the carried step ~0.8x as long, bit-identical).
  EngineColumn<std::uint8_t> sphere;   // shapes[shape[k]].sphere
  EngineColumn<Mat3> axes;             // shapes[shape[k]].principal_to_shape
  // Upper bound of how far any point of the grain moved in the last drift (worlds with
  // non-spherical grains only; not saved: every step's drift rewrites it before use).
  EngineColumn<double> motion;

  std::size_t size() const { return x.size(); }

 private:
  friend class World;
  friend struct CheckpointIO;
  friend struct GrainRows;
  friend struct Decomposition;
  // THE list of the columns: f(info, column of each store given, as its std::vector) for
  // every column, in the order checkpoints write them.
  template <class F, class... S>
  static void columns(F&& f, S&... s) {
    f(ColumnInfo{"x", 1}, s.x.v_...);
    f(ColumnInfo{"v", 1}, s.v.v_...);
    f(ColumnInfo{"omega", 1}, s.omega.v_...);
    f(ColumnInfo{"f", 1}, s.f.v_...);
    f(ColumnInfo{"t", 1}, s.t.v_...);
    f(ColumnInfo{"q", 1}, s.q.v_...);
    f(ColumnInfo{"rot", 1}, s.rot.v_...);
    f(ColumnInfo{"mass", 1}, s.mass.v_...);
    f(ColumnInfo{"inv_mass", 1}, s.inv_mass.v_...);
    f(ColumnInfo{"inertia", 1}, s.inertia.v_...);
    f(ColumnInfo{"radius", 1}, s.radius.v_...);
    f(ColumnInfo{"shape", 1}, s.shape.v_...);
    f(ColumnInfo{"material", 1}, s.material.v_...);
    f(ColumnInfo{"id", 1}, s.id.v_...);
    f(ColumnInfo{"fixed", 1}, s.fixed.v_...);
    f(ColumnInfo{"sphere", 0}, s.sphere.v_...);
    f(ColumnInfo{"axes", 0}, s.axes.v_...);
    f(ColumnInfo{"motion", 0}, s.motion.v_...);
  }
  template <class F>
  void for_each_column(F&& f) { columns(f, *this); }
  template <class F>
  void for_each_column(F&& f) const { columns(f, *this); }

  void resize(std::size_t n);
  // Appends a particle at rest. mass and inertia are filled by World::refresh_mass(), sphere
  // and axes by World::refresh_shape_columns().
  std::size_t add(std::uint32_t shape_id, std::uint32_t material_id, const Vec3& pos, const Quat& q);
  // new index k holds old particle perm[k].
  void permute(const std::vector<std::uint32_t>& perm);
};

}  // namespace grains::dem
