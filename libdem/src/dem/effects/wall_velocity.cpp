// wall_velocity: named walls move at set velocities while the stage runs.
#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

OptionErrors WallVelocity::check(const Options& o) {
  OptionErrors e;
  if (o.walls.empty()) e.push_back({"walls", "at least one wall name is needed"});
  if (o.velocity.size() != 1 && o.velocity.size() != o.walls.size())
    e.push_back({"velocity", "give one vector or one per wall (" + std::to_string(o.walls.size()) + ")"});
  return e;
}

void WallVelocity::validate(const World& w) const { (void)find_walls(w, o_.walls, name(), false); }

void WallVelocity::attach(World& w) { idx_ = find_walls(w, o_.walls, name(), false); }

void WallVelocity::before_step(World& w) {
  for (std::size_t s = 0; s < idx_.size(); ++s)
    w.wall(idx_[s]).velocity = o_.velocity.size() == 1 ? o_.velocity[0] : o_.velocity[s];
}

namespace {
const RegisterEffect kRegister("wall_velocity", [](OptionReader& r) {
  WallVelocity::Options o;
  o.walls = r.strings("walls");
  o.velocity = r.vec3s("velocity");
  return make_checked<WallVelocity>(r, o);
});
}  // namespace

}  // namespace grains::dem
