// Measurements for the time series: energies, coordination, void ratio, contact stress.
// Every sum is exact (ExactSum) and over this rank's own grains, then over the ranks
// (World::total): a measurement does not depend on the grains' order in memory or on how
// many ranks share them. A pair is counted by the rank that owns its grain i.
#include <cmath>

#include "grains/dem/world.h"

namespace grains::dem {

double World::kinetic_translational() const {
  ExactSum e;
  for (std::size_t k = 0; k < owned(); ++k) e.add(0.5 * p.mass[k] * p.v[k].squaredNorm());
  return total(e);
}

double World::kinetic_rotational() const {
  ExactSum e;
  for (std::size_t k = 0; k < owned(); ++k) {
    const Vec3 wb = p.q[k].conjugate() * p.omega[k];
    e.add(0.5 * wb.dot(p.inertia[k].cwiseProduct(wb)));
  }
  return total(e);
}

double World::elastic_energy() const {
  const bool hertz = law.normal == NormalModel::Hertz;
  auto energy = [&](const PairParams& pp, double depth, double fn, const Vec3* spring) {
    double e = hertz ? 0.4 * fn * depth : 0.5 * pp.kn * depth * depth;
    if (spring && !hertz && pp.kt > 0) e += 0.5 * spring->squaredNorm() / pp.kt;
    return e;
  };
  ExactSum e;
  const std::size_t own = owned();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (!pairs_.touching[k] || pairs_.i[k] >= own) continue;
    const PairParams& pp = materials.pair(p.material[pairs_.i[k]], p.material[pairs_.j[k]]);
    e.add(energy(pp, pairs_.depth[k], pairs_.fn[k], pairs_.spring.empty() ? nullptr : &pairs_.spring[k]));
  }
  const std::size_t n = p.size();
  if (!hertz)
    for (std::size_t w = 0; w < walls_.size(); ++w)
      for (std::size_t k = 0; k < own; ++k) {
        const std::size_t idx = w * n + k;
        if (idx >= plane_contacts_.touching.size() || !plane_contacts_.touching[idx]) continue;
        const PairParams& pp = materials.pair(p.material[k], walls_[w].material);
        e.add(energy(pp, plane_contacts_.fn[idx] / pp.kn, plane_contacts_.fn[idx],
                     plane_contacts_.spring.empty() ? nullptr : &plane_contacts_.spring[idx]));
      }
  // Facet walls: the spring of each contact is kept whether or not friction is on.
  for (std::size_t m = 0; m < mesh_contacts_.size(); ++m)
    for (std::size_t k = 0; k < own; ++k)
      for (int s = 0; s < mesh_contacts_.count[m * n + k]; ++s) {
        const MeshContacts::Slot& c = mesh_contacts_.cur[(m * n + k) * MeshContacts::kSlots + s];
        const PairParams& pp = materials.pair(p.material[k], walls_[mesh_contacts_.wall[m]].material);
        e.add(hertz ? 0.4 * c.fn * c.depth : energy(pp, c.fn / pp.kn, c.fn, pp.friction > 0 ? &c.spring : nullptr));
      }
  return total(e);
}

double World::solid_volume() const {
  ExactSum v;
  for (std::size_t k = 0; k < owned(); ++k) v.add(shapes_[p.shape[k]].volume());
  return total(v);
}

std::vector<int> World::coordination() const {
  const std::size_t n = p.size();
  std::vector<int> z(n, 0);
  for (std::size_t k = 0; k < pairs_.size(); ++k)
    if (pairs_.touching[k]) {
      ++z[pairs_.i[k]];
      ++z[pairs_.j[k]];
    }
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (std::size_t k = 0; k < n; ++k)
      if (w * n + k < plane_contacts_.touching.size() && plane_contacts_.touching[w * n + k]) ++z[k];
  for (std::size_t m = 0; m < mesh_contacts_.size(); ++m)
    for (std::size_t k = 0; k < n; ++k) z[k] += mesh_contacts_.count[m * n + k];
  z.resize(owned());  // a ghost's count is its own rank's (its pairs with ghosts are not here)
  return z;
}

double World::mean_coordination() const {
  const std::int64_t grains = total(static_cast<std::int64_t>(owned()));
  if (grains == 0) return 0;
  std::int64_t c = 0;
  const std::size_t own = owned();
  for (std::size_t k = 0; k < pairs_.size(); ++k) c += pairs_.touching[k] && pairs_.i[k] < own;
  return 2.0 * static_cast<double>(total(c)) / static_cast<double>(grains);
}

double World::void_ratio() const {
  const double vs = solid_volume();
  if (!(vs > 0)) return 0;
  double vt;
  if (box) vt = box->volume(walls_);
  else {
    const Vec3 d = domain_hi - domain_lo;
    vt = d.x() * d.y() * d.z();
  }
  return vt / vs - 1;
}

Mat3 World::contact_stress(double volume) const {
  ExactSum3 col[3];  // column c of the tensor: force * l[c]
  auto add = [&](const Vec3& f, const Vec3& l) {
    for (int c = 0; c < 3; ++c) col[c].add(f * l[c]);
  };
  const std::size_t own = owned();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (!pairs_.touching[k] || pairs_.i[k] >= own) continue;
    add(pairs_.force[k], p.x[pairs_.j[k]] - p.x[pairs_.i[k]]);
  }
  const std::size_t n = p.size();
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (std::size_t k = 0; k < own; ++k) {
      const std::size_t idx = w * n + k;
      if (idx >= plane_contacts_.touching.size() || !plane_contacts_.touching[idx]) continue;
      add(plane_contacts_.force[idx], p.x[k] - plane_contacts_.point[idx]);
    }
  for (std::size_t m = 0; m < mesh_contacts_.size(); ++m)
    for (std::size_t k = 0; k < own; ++k)
      for (int c = 0; c < mesh_contacts_.count[m * n + k]; ++c) {
        const MeshContacts::Slot& o = mesh_contacts_.cur[(m * n + k) * MeshContacts::kSlots + c];
        add(o.force, p.x[k] - o.point);
      }
  Mat3 s;
  for (int c = 0; c < 3; ++c) s.col(c) = total(col[c]);
  return volume > 0 ? Mat3(s / volume) : s;
}

}  // namespace grains::dem
