// local_damping: Cundall's local (non-viscous) damping.
#include <cmath>

#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

OptionErrors LocalDamping::check(const Options& o) {
  if (o.alpha >= 0 && o.alpha < 1) return {};
  return {{"alpha", "= " + option_value(o.alpha) + " must be in [0, 1)"}};
}

void LocalDamping::damping(World& w) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(w.particles().size());
  const double a = o_.alpha;
  auto damp = [a](Vec3& f, const Vec3& v) {
    for (int c = 0; c < 3; ++c)
      if (v[c] != 0) f[c] -= a * std::abs(f[c]) * (v[c] > 0 ? 1.0 : -1.0);
  };
#pragma omp parallel for schedule(static) if (n > w.par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    damp(w.particles().f[k], w.particles().v[k]);
    damp(w.particles().t[k], w.particles().omega[k]);
  }
}

namespace {
const RegisterEffect kRegister("local_damping", [](OptionReader& r) {
  LocalDamping::Options o;
  o.alpha = r.number("alpha", o.alpha);
  return make_checked<LocalDamping>(r, o);
});
}  // namespace

}  // namespace grains::dem
