#include <cmath>
#include <sstream>
#include <stdexcept>

#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

bool ServoWalls::Options::is_valid(std::string* why) const {
  std::ostringstream o;
  if (walls.empty()) o << "walls: at least one wall name is needed";
  else if (stress.size() != 1 && stress.size() != walls.size())
    o << "stress: give one value or one per wall (" << walls.size() << ")";
  else if (!(gain > 0 && gain <= 1)) o << "gain = " << gain << " must be in (0, 1]";
  else if (!(max_velocity >= 0)) o << "max_velocity = " << max_velocity << " must be >= 0";
  else if (!(tolerance > 0)) o << "tolerance = " << tolerance << " must be > 0";
  else {
    for (double s : stress)
      if (!(s > 0) || !std::isfinite(s)) {
        o << "stress = " << s << " must be > 0";
        break;
      }
    if (o.str().empty()) return true;
  }
  if (why) *why = o.str();
  return false;
}

double ServoWalls::wall_stress(const World& w, int k) {
  const Wall& W = w.walls[k];
  double area = 1;
  if (w.box)
    for (int b = 0; b < 6; ++b)
      if (w.box->wall[b] == k) area = w.box->area(w.walls, b);
  return -W.force.dot(W.normal) / area;
}

void ServoWalls::attach(World& w) {
  idx_.clear();
  for (const std::string& name : o_.walls) {
    const int k = find_wall(w, name);
    if (k < 0) throw std::invalid_argument("servo_walls: no wall named '" + name + "'");
    if (w.walls[k].kind != Wall::Kind::Plane) throw std::invalid_argument("servo_walls: wall '" + name + "' is not a plane");
    idx_.push_back(k);
  }
  double r = 0;
  for (double x : w.p.radius) r += x;
  r = w.p.size() ? r / w.p.size() : 1;
  vmax_ = o_.max_velocity > 0 ? o_.max_velocity : 1e-3 * r / w.opt.dt;
}

void ServoWalls::before_step(World& w) {
  for (std::size_t s = 0; s < idx_.size(); ++s) {
    Wall& W = w.walls[idx_[s]];
    const double target = o_.stress.size() == 1 ? o_.stress[0] : o_.stress[s];
    const double sigma = wall_stress(w, idx_[s]);
    double area = 1;
    if (w.box)
      for (int b = 0; b < 6; ++b)
        if (w.box->wall[b] == idx_[s]) area = w.box->area(w.walls, b);
    double v;  // along the inward normal
    if (W.stiffness_sum > 0) v = o_.gain * (target - sigma) * area / (W.stiffness_sum * w.opt.dt);
    else v = vmax_;
    v = std::clamp(v, -vmax_, vmax_);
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
  for (std::size_t s = 0; s < idx_.size(); ++s) o << " " << w.walls[idx_[s]].name << "=" << wall_stress(w, idx_[s]);
  return o.str();
}

}  // namespace grains::dem
