// velocity_reset: every `every` steps all velocities to zero (used with the radius expansion).
#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

OptionErrors VelocityReset::check(const Options& o) {
  if (o.every > 0) return {};
  return {{"every", "= " + std::to_string(o.every) + " must be > 0"}};
}

void VelocityReset::before_step(World& w) {
  if (w.step_count % o_.every != 0) return;
  for (std::size_t k = 0; k < w.particles().size(); ++k) {
    w.particles().v[k].setZero();
    w.particles().omega[k].setZero();
  }
}

namespace {
const RegisterEffect kRegister("velocity_reset", [](OptionReader& r) {
  VelocityReset::Options o;
  o.every = r.integer("every", o.every);
  return make_checked<VelocityReset>(r, o);
});
}  // namespace

}  // namespace grains::dem
