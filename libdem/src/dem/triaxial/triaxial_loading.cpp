// The triaxial effect: servo-controlled lateral walls, strain-controlled axial walls.
// See grains/dem/triaxial.h for the control law and docs/triaxial.md for the protocol.
#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "grains/dem/triaxial.h"
#include "dem/servo_law.h"
#include "grains/dem/world.h"

namespace grains::dem {

std::array<int, 6> triaxial_box_walls(const World& w) {
  if (!w.box) throw std::invalid_argument("triaxial needs a box ([[walls]] type = \"box\")");
  for (int k : w.box->wall)
    if (k < 0 || k >= static_cast<int>(w.walls().size()) || w.wall(k).kind != Wall::Kind::Plane)
      throw std::invalid_argument("triaxial: the box walls are not all planes");
  return w.box->wall;
}

double triaxial_wall_stress(const World& w, int k) { return plane_wall_stress(w, k); }

OptionErrors TriaxialLoading::check(const Options& o) {
  OptionErrors e;
  auto finite = [](double x) { return std::isfinite(x); };
  if (!(o.confining > 0) || !finite(o.confining)) e.push_back({"confining", "= " + option_value(o.confining) + " must be > 0"});
  if (o.mode != Mode::Isotropic && (!(o.strain_rate > 0) || !finite(o.strain_rate)))
    e.push_back({"strain_rate", "= " + option_value(o.strain_rate) + " must be > 0"});
  if (o.mode == Mode::Isotropic && (!(o.strain_rate >= 0) || !finite(o.strain_rate)))
    e.push_back({"strain_rate", "= " + option_value(o.strain_rate) + " must be >= 0"});
  if (!(o.target_strain >= 0) || !finite(o.target_strain))
    e.push_back({"target_strain", "= " + option_value(o.target_strain) + " must be >= 0"});
  if (!(o.gain > 0 && o.gain <= 1)) e.push_back({"gain", "= " + option_value(o.gain) + " must be in (0, 1]"});
  if (!(o.max_velocity >= 0) || !finite(o.max_velocity))
    e.push_back({"max_velocity", "= " + option_value(o.max_velocity) + " must be >= 0"});
  if (!(o.tolerance > 0 && o.tolerance < 1)) e.push_back({"tolerance", "= " + option_value(o.tolerance) + " must be in (0, 1)"});
  return e;
}

void TriaxialLoading::validate(const World& w) const { (void)triaxial_box_walls(w); }

void TriaxialLoading::attach(World& w) {
  idx_ = triaxial_box_walls(w);
  vmax_ = servo_speed_cap(w, o_.max_velocity);
  // The reference state of the stage; a resumed run overwrites it in load().
  h0_ = w.wall(idx_[5]).point.z() - w.wall(idx_[4]).point.z();
  v0_ = w.box->volume(w.walls());
}

double TriaxialLoading::axial_strain(const World& w) const {
  const double h = w.wall(idx_[5]).point.z() - w.wall(idx_[4]).point.z();
  return h > 0 && h0_ > 0 ? std::log(h0_ / h) : 0;
}

double TriaxialLoading::servo_velocity(const World& w, int b, double target) const {
  const int k = idx_[b];
  const Wall& W = w.wall(k);
  const double area = w.box->area(w.walls(), b);
  const double sigma = -W.force.dot(W.normal) / area;
  return servo_speed(W, o_.gain, target, sigma, area, w.opt.dt, vmax_);
}

void TriaxialLoading::before_step(World& w) {
  const double dt = w.opt.dt;
  const Vec3 lo = w.box->lo(w.walls()), hi = w.box->hi(w.walls());
  const Vec3 len = hi - lo;
  for (int b = 0; b < 4; ++b) {
    Wall& W = w.wall(idx_[b]);
    if (o_.mode == Mode::Undrained) {
      // Constant volume: each lateral length grows by exp(rate dt / 2) per step while the
      // height shrinks by exp(-rate dt); each wall moves half of its axis' change outwards.
      const double L = len[b / 2];
      const double v_out = L * std::expm1(0.5 * o_.strain_rate * dt) / (2 * dt);
      W.velocity = -v_out * W.normal;
    } else {
      W.velocity = servo_velocity(w, b, o_.confining) * W.normal;
    }
  }
  for (int b = 4; b < 6; ++b) {
    Wall& W = w.wall(idx_[b]);
    if (o_.mode == Mode::Isotropic) {
      W.velocity = servo_velocity(w, b, o_.confining) * W.normal;
    } else {
      // Constant TRUE strain rate: H(t + dt) = H(t) exp(-rate dt) exactly, half per wall.
      const double v_in = -len.z() * std::expm1(-o_.strain_rate * dt) / (2 * dt);
      W.velocity = v_in * W.normal;
    }
  }
}

bool TriaxialLoading::converged(const World& w) const {
  if (o_.mode == Mode::Isotropic) {
    for (int b = 0; b < 6; ++b)
      if (std::abs(triaxial_wall_stress(w, idx_[b]) / o_.confining - 1) >= o_.tolerance) return false;
    return true;
  }
  return o_.target_strain <= 0 || axial_strain(w) >= o_.target_strain;
}

std::string TriaxialLoading::status(const World& w) const {
  std::ostringstream o;
  o << "triaxial eps_a=" << axial_strain(w);
  static const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  for (int b = 0; b < 6; ++b) o << " " << names[b] << "=" << triaxial_wall_stress(w, idx_[b]);
  return o.str();
}

void TriaxialLoading::save(std::ostream& os) const {
  os.write(reinterpret_cast<const char*>(&h0_), sizeof h0_);
  os.write(reinterpret_cast<const char*>(&v0_), sizeof v0_);
}

void TriaxialLoading::load(std::istream& is) {
  is.read(reinterpret_cast<char*>(&h0_), sizeof h0_);
  is.read(reinterpret_cast<char*>(&v0_), sizeof v0_);
}

namespace {
const RegisterEffect kRegister("triaxial", [](OptionReader& r) {
  TriaxialLoading::Options o;
  const std::string mode = r.choice("mode", {"isotropic", "drained", "undrained"}, "drained");
  o.mode = mode == "isotropic"   ? TriaxialLoading::Mode::Isotropic
           : mode == "undrained" ? TriaxialLoading::Mode::Undrained
                                 : TriaxialLoading::Mode::Drained;
  o.confining = r.number("confining");
  // Consolidation needs no strain rate; a shear defaults to the struct's.
  o.strain_rate = r.number("strain_rate", mode == "isotropic" ? 0.0 : o.strain_rate);
  o.target_strain = r.number("target_strain", o.target_strain);
  o.gain = r.number("gain", o.gain);
  o.max_velocity = r.number("max_velocity", o.max_velocity);
  o.tolerance = r.number("tolerance", o.tolerance);
  return make_checked<TriaxialLoading>(r, o);
});
}  // namespace

}  // namespace grains::dem
