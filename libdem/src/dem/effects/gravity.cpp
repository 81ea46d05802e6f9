// gravity: F += m g on every free particle.
#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

OptionErrors Gravity::check(const Options&) { return {}; }  // any finite g (the reader checks finiteness)

void Gravity::force(World& w) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(w.particles().size());
  const Vec3 g = o_.g;
#pragma omp parallel for schedule(static) if (n > w.par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k)
    if (w.particles().inv_mass[k] != 0) w.particles().f[k] += w.particles().mass[k] * g;
}

double Gravity::potential_energy(const World& w) const {
  ExactSum e;
  for (std::size_t k = 0; k < w.owned(); ++k) e.add(-w.particles().mass[k] * o_.g.dot(w.particles().x[k] - w.domain_lo));
  return w.total(e);
}

namespace {
const RegisterEffect kRegister("gravity", [](OptionReader& r) {
  Gravity::Options o;
  o.g = r.vec3("g", o.g);
  return make_checked<Gravity>(r, o);
});
}  // namespace

}  // namespace grains::dem
