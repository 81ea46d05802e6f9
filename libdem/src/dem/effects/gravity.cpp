#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

void Gravity::force(World& w) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(w.p.size());
  const Vec3 g = o_.g;
#pragma omp parallel for schedule(static) if (n > w.par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k)
    if (w.p.inv_mass[k] != 0) w.p.f[k] += w.p.mass[k] * g;
}

double Gravity::potential_energy(const World& w) const {
  double e = 0;
  for (std::size_t k = 0; k < w.p.size(); ++k) e -= w.p.mass[k] * o_.g.dot(w.p.x[k] - w.domain_lo);
  return e;
}

int find_wall(const World& w, const std::string& name) {
  for (std::size_t k = 0; k < w.walls.size(); ++k)
    if (w.walls[k].name == name) return static_cast<int>(k);
  return -1;
}

}  // namespace grains::dem
