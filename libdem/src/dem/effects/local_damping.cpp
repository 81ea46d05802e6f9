#include <cmath>
#include <sstream>

#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

bool LocalDamping::Options::is_valid(std::string* why) const {
  if (alpha >= 0 && alpha < 1) return true;
  if (why) *why = "alpha = " + std::to_string(alpha) + " must be in [0, 1)";
  return false;
}

void LocalDamping::damping(World& w) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(w.p.size());
  const double a = o_.alpha;
  auto damp = [a](Vec3& f, const Vec3& v) {
    for (int c = 0; c < 3; ++c)
      if (v[c] != 0) f[c] -= a * std::abs(f[c]) * (v[c] > 0 ? 1.0 : -1.0);
  };
#pragma omp parallel for schedule(static) if (n > w.par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    damp(w.p.f[k], w.p.v[k]);
    damp(w.p.t[k], w.p.w[k]);
  }
}

bool ViscousDamping::Options::is_valid(std::string* why) const {
  if (coefficient >= 0 && std::isfinite(coefficient)) return true;
  if (why) *why = "coefficient = " + std::to_string(coefficient) + " must be >= 0";
  return false;
}

void ViscousDamping::damping(World& w) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(w.p.size());
  const double c = o_.coefficient;
#pragma omp parallel for schedule(static) if (n > w.par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    w.p.f[k] -= (c * w.p.mass[k]) * w.p.v[k];
    const Vec3 wb = w.p.q[k].conjugate() * w.p.w[k];
    w.p.t[k] -= c * (w.p.q[k] * w.p.inertia[k].cwiseProduct(wb));
  }
}

}  // namespace grains::dem
