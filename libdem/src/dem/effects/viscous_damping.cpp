// viscous_damping: background viscous damping F -= c m v, T -= c I w.
#include <cmath>

#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

OptionErrors ViscousDamping::check(const Options& o) {
  if (o.coefficient >= 0 && std::isfinite(o.coefficient)) return {};
  return {{"coefficient", "= " + option_value(o.coefficient) + " must be >= 0"}};
}

void ViscousDamping::damping(World& w) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(w.particles().size());
  const double c = o_.coefficient;
#pragma omp parallel for schedule(static) if (n > w.par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    w.particles().f[k] -= (c * w.particles().mass[k]) * w.particles().v[k];
    const Vec3 wb = w.particles().q[k].conjugate() * w.particles().omega[k];
    w.particles().t[k] -= c * (w.particles().q[k] * w.particles().inertia[k].cwiseProduct(wb));
  }
}

namespace {
// No default: a scene that asks for viscous damping says how much.
const RegisterEffect kRegister("viscous_damping", [](OptionReader& r) {
  ViscousDamping::Options o;
  o.coefficient = r.number("coefficient");
  return make_checked<ViscousDamping>(r, o);
});
}  // namespace

}  // namespace grains::dem
