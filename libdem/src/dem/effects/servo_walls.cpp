// servo_walls: stress-controlled plane walls.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "grains/dem/effects.h"
#include "dem/servo_law.h"
#include "grains/dem/world.h"

namespace grains::dem {

OptionErrors ServoWalls::check(const Options& o) {
  OptionErrors e;
  if (o.walls.empty()) e.push_back({"walls", "at least one wall name is needed"});
  if (o.stress.size() != 1 && o.stress.size() != o.walls.size())
    e.push_back({"stress", "give one value or one per wall (" + std::to_string(o.walls.size()) + ")"});
  for (double s : o.stress)
    if (!(s > 0) || !std::isfinite(s)) {
      e.push_back({"stress", "= " + option_value(s) + " must be > 0"});
      break;
    }
  if (!(o.gain > 0 && o.gain <= 1)) e.push_back({"gain", "= " + option_value(o.gain) + " must be in (0, 1]"});
  if (!(o.max_velocity >= 0)) e.push_back({"max_velocity", "= " + option_value(o.max_velocity) + " must be >= 0"});
  if (!(o.tolerance > 0)) e.push_back({"tolerance", "= " + option_value(o.tolerance) + " must be > 0"});
  return e;
}

double ServoWalls::wall_stress(const World& w, int k) { return plane_wall_stress(w, k); }

void ServoWalls::validate(const World& w) const { (void)find_walls(w, o_.walls, name(), true); }

void ServoWalls::attach(World& w) {
  idx_ = find_walls(w, o_.walls, name(), true);
  vmax_ = servo_speed_cap(w, o_.max_velocity);
}

void ServoWalls::before_step(World& w) {
  for (std::size_t s = 0; s < idx_.size(); ++s) {
    Wall& W = w.wall(idx_[s]);
    const double target = o_.stress.size() == 1 ? o_.stress[0] : o_.stress[s];
    const double sigma = wall_stress(w, idx_[s]);
    const double area = plane_wall_area(w, idx_[s]);
    const double v = servo_speed(W, o_.gain, target, sigma, area, w.opt.dt, vmax_);
    W.velocity = v * W.normal;
  }
}

bool ServoWalls::converged(const World& w) const {
  for (std::size_t s = 0; s < idx_.size(); ++s) {
    const double target = o_.stress.size() == 1 ? o_.stress[0] : o_.stress[s];
    if (std::abs(wall_stress(w, idx_[s]) / target - 1) >= o_.tolerance) return false;
  }
  return true;
}

std::string ServoWalls::status(const World& w) const {
  std::ostringstream o;
  o << "servo";
  for (std::size_t s = 0; s < idx_.size(); ++s) o << " " << w.wall(idx_[s]).name << "=" << wall_stress(w, idx_[s]);
  return o.str();
}

namespace {
const RegisterEffect kRegister("servo_walls", [](OptionReader& r) {
  ServoWalls::Options o;
  o.walls = r.strings("walls");
  if (o.walls.size() == 1 && o.walls[0] == "box") o.walls = {"x-", "x+", "y-", "y+", "z-", "z+"};
  o.stress = r.is_array("stress") ? r.numbers("stress", 1, 64) : std::vector<double>{r.number("stress")};
  o.gain = r.number("gain", o.gain);
  o.max_velocity = r.number("max_velocity", o.max_velocity);
  o.tolerance = r.number("tolerance", o.tolerance);
  return make_checked<ServoWalls>(r, o);
});
}  // namespace

}  // namespace grains::dem
