// radius_expansion: every shape grows (or shrinks) to target_scale at a rate or within a duration.
#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <string>

#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

OptionErrors RadiusExpansion::check(const Options& o) {
  OptionErrors e;
  if (!(o.target_scale > 0)) e.push_back({"target_scale", "= " + option_value(o.target_scale) + " must be > 0"});
  if (!(o.rate >= 0)) e.push_back({"rate", "= " + option_value(o.rate) + " must be >= 0"});
  if (!(o.duration >= 0)) e.push_back({"duration", "= " + option_value(o.duration) + " must be >= 0"});
  if (o.rate == 0 && o.duration == 0) e.push_back({"", "give rate or duration"});
  return e;
}

void RadiusExpansion::attach(World& w) {
  const double s0 = w.shapes().size() ? w.shapes()[0].scale : 1;
  rate_ = o_.rate > 0 ? o_.rate : std::abs(o_.target_scale - s0) / o_.duration;
}

void RadiusExpansion::before_step(World& w) {
  if (w.shapes().size() == 0) return;
  const double s = w.shapes()[0].scale, t = o_.target_scale;
  if (s == t) return;
  const double step = rate_ * w.opt.dt;
  const double next = s < t ? std::min(t, s + step) : std::max(t, s - step);
  w.rescale_shapes(next);
}

bool RadiusExpansion::converged(const World& w) const {
  return w.shapes().size() == 0 || w.shapes()[0].scale == o_.target_scale;
}

void RadiusExpansion::save(std::ostream& os) const { os.write(reinterpret_cast<const char*>(&rate_), sizeof rate_); }
void RadiusExpansion::load(std::istream& is) { is.read(reinterpret_cast<char*>(&rate_), sizeof rate_); }

namespace {
const RegisterEffect kRegister("radius_expansion", [](OptionReader& r) {
  RadiusExpansion::Options o;
  o.target_scale = r.number("target_scale", o.target_scale);
  o.rate = r.number("rate", o.rate);
  o.duration = r.number("duration", o.duration);
  return make_checked<RadiusExpansion>(r, o);
});
}  // namespace

}  // namespace grains::dem
