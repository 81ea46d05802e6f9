// Measurements for the time series: energies, coordination, void ratio, contact stress.
#include <cmath>

#include "grains/dem/world.h"

namespace grains::dem {

double World::kinetic_translational() const {
  double e = 0;
  for (std::size_t k = 0; k < p.size(); ++k) e += 0.5 * p.mass[k] * p.v[k].squaredNorm();
  return e;
}

double World::kinetic_rotational() const {
  double e = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Vec3 wb = p.q[k].conjugate() * p.omega[k];
    e += 0.5 * wb.dot(p.inertia[k].cwiseProduct(wb));
  }
  return e;
}

double World::elastic_energy() const {
  const bool hertz = law.normal == NormalModel::Hertz;
  auto energy = [&](const PairParams& pp, double depth, double fn, const Vec3* spring) {
    double e = hertz ? 0.4 * fn * depth : 0.5 * pp.kn * depth * depth;
    if (spring && !hertz && pp.kt > 0) e += 0.5 * spring->squaredNorm() / pp.kt;
    return e;
  };
  double e = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (!pairs_.touching[k]) continue;
    const PairParams& pp = materials.pair(p.material[pairs_.i[k]], p.material[pairs_.j[k]]);
    e += energy(pp, pairs_.depth[k], pairs_.fn[k], pairs_.spring.empty() ? nullptr : &pairs_.spring[k]);
  }
  const std::size_t n = p.size();
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t idx = w * n + k;
      if (idx >= plane_contacts_.touching.size() || !plane_contacts_.touching[idx]) continue;
      const PairParams& pp = materials.pair(p.material[k], walls_[w].material);
      const double depth = hertz ? 0.0 : plane_contacts_.fn[idx] / pp.kn;
      e += hertz ? 0.0 : energy(pp, depth, plane_contacts_.fn[idx],
                                plane_contacts_.spring.empty() ? nullptr : &plane_contacts_.spring[idx]);
    }
  // Facet walls: the spring of each contact is kept whether or not friction is on.
  for (std::size_t m = 0; m < mesh_contacts_.size(); ++m)
    for (std::size_t k = 0; k < n; ++k)
      for (int s = 0; s < mesh_contacts_.count[m * n + k]; ++s) {
        const MeshContacts::Slot& c = mesh_contacts_.cur[(m * n + k) * MeshContacts::kSlots + s];
        const PairParams& pp = materials.pair(p.material[k], walls_[mesh_contacts_.wall[m]].material);
        e += hertz ? 0.4 * c.fn * c.depth : energy(pp, c.fn / pp.kn, c.fn, pp.friction > 0 ? &c.spring : nullptr);
      }
  return e;
}

double World::solid_volume() const {
  double v = 0;
  for (std::size_t k = 0; k < p.size(); ++k) v += shapes_[p.shape[k]].volume();
  return v;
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
  return z;
}

double World::mean_coordination() const {
  if (p.size() == 0) return 0;
  std::size_t c = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) c += pairs_.touching[k];
  return 2.0 * static_cast<double>(c) / static_cast<double>(p.size());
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
  Mat3 s = Mat3::Zero();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (!pairs_.touching[k]) continue;
    const Vec3 l = p.x[pairs_.j[k]] - p.x[pairs_.i[k]];
    s += pairs_.force[k] * l.transpose();
  }
  const std::size_t n = p.size();
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t idx = w * n + k;
      if (idx >= plane_contacts_.touching.size() || !plane_contacts_.touching[idx]) continue;
      const Vec3 l = p.x[k] - plane_contacts_.point[idx];
      s += plane_contacts_.force[idx] * l.transpose();
    }
  for (std::size_t m = 0; m < mesh_contacts_.size(); ++m)
    for (std::size_t k = 0; k < n; ++k)
      for (int c = 0; c < mesh_contacts_.count[m * n + k]; ++c) {
        const MeshContacts::Slot& o = mesh_contacts_.cur[(m * n + k) * MeshContacts::kSlots + c];
        s += o.force * (p.x[k] - o.point).transpose();
      }
  return volume > 0 ? Mat3(s / volume) : s;
}

}  // namespace grains::dem
