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

// Hot columns: positions are of the MASS CENTRE. Angular velocity and torque are world
// frame. `rot` caches world <- shape for non-spherical particles (refreshed after every
// drift), so that every contact of a particle reuses it.
struct Particles {
  std::vector<Vec3> x, v, w, f, t;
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

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  // Appends a particle at rest. mass and inertia are filled by World::refresh_mass(), sphere
  // and axes by World::refresh_shape_columns().
  std::size_t add(std::uint32_t shape_id, std::uint32_t material_id, const Vec3& pos, const Quat& q);
  // new index k holds old particle perm[k].
  void permute(const std::vector<std::uint32_t>& perm);
};

}  // namespace grains::dem
