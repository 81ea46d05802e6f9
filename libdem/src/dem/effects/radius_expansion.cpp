#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <string>

#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

bool RadiusExpansion::Options::is_valid(std::string* why) const {
  std::string m;
  if (!(target_scale > 0)) m = "target_scale = " + std::to_string(target_scale) + " must be > 0";
  else if (!(rate >= 0)) m = "rate = " + std::to_string(rate) + " must be >= 0";
  else if (!(duration >= 0)) m = "duration = " + std::to_string(duration) + " must be >= 0";
  else if (rate == 0 && duration == 0) m = "give rate or duration";
  else return true;
  if (why) *why = m;
  return false;
}

void RadiusExpansion::attach(World& w) {
  const double s0 = w.shapes.size() ? w.shapes[0].scale : 1;
  rate_ = o_.rate > 0 ? o_.rate : std::abs(o_.target_scale - s0) / o_.duration;
}

void RadiusExpansion::before_step(World& w) {
  if (w.shapes.size() == 0) return;
  const double s = w.shapes[0].scale, t = o_.target_scale;
  if (s == t) return;
  const double step = rate_ * w.opt.dt;
  const double next = s < t ? std::min(t, s + step) : std::max(t, s - step);
  auto& entries = w.shapes.entries;
  const std::ptrdiff_t ns = static_cast<std::ptrdiff_t>(entries.size());
#pragma omp parallel for schedule(static) if (ns > w.par_min())
  for (std::ptrdiff_t k = 0; k < ns; ++k) entries[k].set_scale(next);
  w.refresh_mass();
  w.shapes_rescaled();
}

bool RadiusExpansion::converged(const World& w) const {
  return w.shapes.size() == 0 || w.shapes[0].scale == o_.target_scale;
}

void RadiusExpansion::save(std::ostream& os) const { os.write(reinterpret_cast<const char*>(&rate_), sizeof rate_); }
void RadiusExpansion::load(std::istream& is) { is.read(reinterpret_cast<char*>(&rate_), sizeof rate_); }

bool VelocityReset::Options::is_valid(std::string* why) const {
  if (every > 0) return true;
  if (why) *why = "every = " + std::to_string(every) + " must be > 0";
  return false;
}

void VelocityReset::before_step(World& w) {
  if (w.step_count % o_.every != 0) return;
  for (std::size_t k = 0; k < w.p.size(); ++k) {
    w.p.v[k].setZero();
    w.p.w[k].setZero();
  }
}

bool WallVelocity::Options::is_valid(std::string* why) const {
  if (walls.empty()) {
    if (why) *why = "walls: at least one wall name is needed";
    return false;
  }
  if (velocity.size() != 1 && velocity.size() != walls.size()) {
    if (why) *why = "velocity: give one vector or one per wall";
    return false;
  }
  return true;
}

void WallVelocity::attach(World& w) {
  idx_.clear();
  for (const std::string& name : o_.walls) {
    const int k = find_wall(w, name);
    if (k < 0) throw std::invalid_argument("wall_velocity: no wall named '" + name + "'");
    idx_.push_back(k);
  }
}

void WallVelocity::before_step(World& w) {
  for (std::size_t s = 0; s < idx_.size(); ++s)
    w.walls[idx_[s]].velocity = o_.velocity.size() == 1 ? o_.velocity[0] : o_.velocity[s];
}

}  // namespace grains::dem
