#include "grains/dem/particles.h"

#include <algorithm>
#include <cmath>

namespace grains::dem {

ShapeEntry::ShapeEntry(const PolySuperellipsoid& s) : base(s), shape(s), unit(mass_properties(s, 1.0)) {
  sphere = s.kind() == ShapeKind::Sphere;
  if (sphere) {
    // Exact: the closed form leaves round-off in the axes of an isotropic tensor.
    unit.mass_centre.setZero();
    principal_to_shape.setIdentity();
    const double r = s.radius(RxPos);
    unit.principal_moments.setConstant(0.4 * unit.volume * r * r);
  } else {
    principal_to_shape = unit.principal_axes;
  }
  // Exact (grains/shape/bounds.h via contact::bound), computed once per shape.
  base_bound = contact::bound(s, unit.mass_centre);
  if (sphere) base_bound.radius = s.radius(RxPos);  // exact: the analytic sphere path's radius
  bound = base_bound;
  unit_equivalent_radius_ = std::cbrt(3 * unit.volume / (4 * M_PI));
  refresh_equivalent_radius();
}

void ShapeEntry::set_scale(double s) {
  if (s == scale) return;
  scale = s;
  bound = base_bound.scaled(s);
  auto r = base.radii();
  for (double& v : r) v *= s;
  shape = PolySuperellipsoid(r, base.e1(), base.e2());
  // From the scaled shape itself, not scaled(): the detector's tolerances stay the ones a
  // shape made at this size would get.
  bound.length_scale = contact::cheap_bounding_radius(shape, mass_centre());
  refresh_equivalent_radius();
}

std::uint32_t ShapeTable::add(const PolySuperellipsoid& s) {
  // Deduplicate only the common case (the last shape again): a full search would make
  // generation quadratic for thousands of random shapes.
  if (!entries.empty() && entries.back().base == s && entries.back().scale == 1)
    return static_cast<std::uint32_t>(entries.size() - 1);
  for (std::size_t k = 0; k < entries.size() && k < 64; ++k)
    if (entries[k].base == s && entries[k].scale == 1) return static_cast<std::uint32_t>(k);
  entries.emplace_back(s);
  return static_cast<std::uint32_t>(entries.size() - 1);
}

bool ShapeTable::all_spheres() const {
  return std::all_of(entries.begin(), entries.end(), [](const ShapeEntry& e) { return e.sphere; });
}

void Particles::resize(std::size_t n) {
  for_each_column([&](const ColumnInfo&, auto& col) {
    col.resize(n, column_fill<typename std::decay_t<decltype(col)>::value_type>());
  });
}

std::size_t Particles::add(std::uint32_t shape_id, std::uint32_t material_id, const Vec3& pos, const Quat& orientation) {
  const std::size_t k = size();
  resize(k + 1);
  shape.v_[k] = shape_id;
  material.v_[k] = material_id;
  x.v_[k] = pos;
  q.v_[k] = orientation.normalized();
  id.v_[k] = static_cast<std::int64_t>(k);
  return k;
}

void Particles::permute(const std::vector<std::uint32_t>& perm) {
  for_each_column([&](const ColumnInfo&, auto& col) {
    if (col.size() != perm.size()) return;  // `motion` before the first drift
    std::decay_t<decltype(col)> out(col.size());
    for (std::size_t k = 0; k < perm.size(); ++k) out[k] = col[perm[k]];
    col.swap(out);
  });
}

}  // namespace grains::dem
