// target_void_ratio: brings a stress-controlled specimen to a requested void ratio by the
// friction-controlled method (YADE's triaxial scripts): the grains are consolidated with a
// high interparticle friction (loose), then the friction is lowered step by step, the
// specimen re-equilibrated under the stage's servo after each step, until the void ratio at
// equilibrium is within `tolerance` of the target. Lowering the friction only densifies, so
// a target looser than the first equilibrium, or denser than the frictionless one, cannot be
// reached: the effect then stops the run with the loosest and densest states it found.
// Protocol and keys: docs/triaxial.md "A chosen density".
#include <algorithm>
#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/dem/effect.h"
#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {
namespace {

class TargetVoidRatio final : public Effect {
 public:
  struct Options {
    double void_ratio = std::numeric_limits<double>::quiet_NaN();  // the target e (or from relative_density)
    double relative_density = std::numeric_limits<double>::quiet_NaN();
    double e_min = std::numeric_limits<double>::quiet_NaN(), e_max = std::numeric_limits<double>::quiet_NaN();
    double tolerance = 0.005;  // |e - target| at equilibrium
    double friction = std::numeric_limits<double>::quiet_NaN();  // starting friction (absent: the material's at the stage start)
    std::vector<std::string> materials;  // empty: every material a grain is made of
    double factor = 0.7;       // the first step (and any step without a usable slope) multiplies the friction by this
    double relax = 0.6;        // later steps take this fraction of the secant's predicted step
    double min_friction = 0.005;  // a friction below this becomes 0 (the densest end)
    double unbalanced = 0.01;  // equilibrium: mean |net force| / mean contact normal force below this
    std::int64_t settle_steps = 1000;  // at least this many steps at each friction
    std::int64_t check_every = 100;
    std::int64_t max_levels = 40;  // friction levels before giving up
    std::int64_t max_steps = 2000000;  // steps of the effect before giving up
    double target() const { return std::isfinite(void_ratio) ? void_ratio : e_max - relative_density * (e_max - e_min); }
  };

  static OptionErrors check(const Options& o) {
    OptionErrors e;
    const bool by_e = std::isfinite(o.void_ratio), by_dr = std::isfinite(o.relative_density);
    if (by_e == by_dr) e.push_back({"", "give void_ratio, or relative_density with e_min and e_max (one of the two)"});
    if (by_e && !(o.void_ratio > 0)) e.push_back({"void_ratio", "= " + option_value(o.void_ratio) + " must be > 0"});
    if (by_dr) {
      if (!std::isfinite(o.e_min) || !std::isfinite(o.e_max))
        e.push_back({std::isfinite(o.e_min) ? "e_max" : "e_min", "is needed with relative_density"});
      else if (!(o.e_min > 0 && o.e_min < o.e_max))
        e.push_back({"e_min", "= " + option_value(o.e_min) + " must be > 0 and below e_max = " + option_value(o.e_max)});
      else if (!(o.target() > 0))
        e.push_back({"relative_density", "= " + option_value(o.relative_density) + " gives a void ratio " +
                                             option_value(o.target()) + " <= 0"});
    } else if (std::isfinite(o.e_min) || std::isfinite(o.e_max)) {
      e.push_back({std::isfinite(o.e_min) ? "e_min" : "e_max", "is only read with relative_density"});
    }
    if (std::isfinite(o.friction) && !(o.friction >= 0))
      e.push_back({"friction", "= " + option_value(o.friction) + " must be >= 0"});
    if (!(o.tolerance > 0)) e.push_back({"tolerance", "= " + option_value(o.tolerance) + " must be > 0"});
    if (!(o.factor > 0 && o.factor < 1)) e.push_back({"factor", "= " + option_value(o.factor) + " must be in (0, 1)"});
    if (!(o.relax > 0 && o.relax <= 1)) e.push_back({"relax", "= " + option_value(o.relax) + " must be in (0, 1]"});
    if (!(o.min_friction >= 0)) e.push_back({"min_friction", "= " + option_value(o.min_friction) + " must be >= 0"});
    if (!(o.unbalanced > 0)) e.push_back({"unbalanced", "= " + option_value(o.unbalanced) + " must be > 0"});
    if (o.settle_steps < 1) e.push_back({"settle_steps", "= " + std::to_string(o.settle_steps) + " must be >= 1"});
    if (o.check_every < 1) e.push_back({"check_every", "= " + std::to_string(o.check_every) + " must be >= 1"});
    if (o.max_levels < 1) e.push_back({"max_levels", "= " + std::to_string(o.max_levels) + " must be >= 1"});
    if (o.max_steps < 1) e.push_back({"max_steps", "= " + std::to_string(o.max_steps) + " must be >= 1"});
    return e;
  }

  explicit TargetVoidRatio(Options o) : o_(std::move(o)) {}
  const char* name() const override { return "target_void_ratio"; }
  unsigned phases() const override { return BeforeStep; }

  void validate(const World& w) const override {
    for (const std::string& m : o_.materials)
      if (w.materials.find(m) < 0) throw std::invalid_argument("target_void_ratio: no material named '" + m + "'");
  }

  void attach(World& w) override {
    mats_.clear();
    for (const std::string& m : o_.materials) mats_.push_back(w.materials.find(m));
    if (mats_.empty()) {
      // The materials of the grains, of every rank's.
      std::vector<double> used(w.materials.materials.size(), 0.0);
      for (std::size_t k = 0; k < w.owned(); ++k) used[w.particles().material[k]] = 1;
      w.max_over_ranks(used.data(), static_cast<int>(used.size()));
      for (std::size_t m = 0; m < used.size(); ++m)
        if (used[m] > 0) mats_.push_back(static_cast<int>(m));
    }
    double mu = 0;
    for (int m : mats_) mu = std::max(mu, w.materials.materials[m].friction);
    s_ = State{};
    s_.mu = std::isfinite(o_.friction) ? o_.friction : mu;
    s_.mu0 = s_.mu;
    applied_ = false;
  }

  void before_step(World& w) override {
    if (!applied_) set_friction(w, s_.arrested && s_.since < o_.settle_steps ? s_.mu0 : s_.mu);
    if (s_.done) return;
    ++s_.steps;
    ++s_.since;
    if (s_.steps > o_.max_steps)
      fail("no equilibrium at the target within max_steps = " + std::to_string(o_.max_steps) + " steps (friction now " +
           num(s_.mu) + ", void ratio " + num(w.void_ratio()) + ")");
    if (s_.arrested && s_.since == o_.settle_steps) set_friction(w, s_.mu);
    if (s_.since % o_.check_every != 0) return;
    const double e = w.void_ratio();
    // A collapse after a friction step that enters the tolerance band is arrested: the
    // grains stop (velocities zeroed) and take the starting friction, which held the
    // loosest state, so that the specimen comes to rest near where it was stopped instead of
    // at the lower friction's density. After settle_steps it goes on at the friction before
    // the step.
    if (!s_.arrested && s_.prev_mu > s_.mu && e < o_.target() + o_.tolerance) {
      s_.arrested = true;
      s_.since = 0;
      s_.mu_low = s_.mu;
      s_.mu = s_.prev_mu;
      set_friction(w, s_.mu0);
      VelocityReset({1}).before_step(w);
      return;
    }
    if (s_.since < o_.settle_steps || !equilibrated(w)) return;
    evaluate(w, e);
  }

  bool converged(const World&) const override { return s_.done; }

  std::string status(const World& w) const override {
    std::ostringstream o;
    o << "target_void_ratio e=" << w.void_ratio() << " target=" << o_.target() << " friction=" << s_.mu
      << " level=" << s_.levels << (s_.done ? " reached" : "");
    return o.str();
  }

  // Field by field (no padding bytes in the checkpoint).
  void save(std::ostream& os) const override {
    for (double x : {s_.mu, s_.mu0, s_.prev_mu, s_.prev_e, s_.mu_low, s_.loose_e, s_.loose_mu, s_.dense_e, s_.dense_mu})
      os.write(reinterpret_cast<const char*>(&x), sizeof x);
    const std::int64_t ints[] = {s_.steps, s_.since, s_.levels, s_.done, s_.arrested};
    os.write(reinterpret_cast<const char*>(ints), sizeof ints);
  }
  void load(std::istream& is) override {
    for (double* x : {&s_.mu, &s_.mu0, &s_.prev_mu, &s_.prev_e, &s_.mu_low, &s_.loose_e, &s_.loose_mu, &s_.dense_e,
                      &s_.dense_mu})
      is.read(reinterpret_cast<char*>(x), sizeof *x);
    std::int64_t ints[5] = {};
    is.read(reinterpret_cast<char*>(ints), sizeof ints);
    s_.steps = ints[0];
    s_.since = ints[1];
    s_.levels = static_cast<int>(ints[2]);
    s_.done = ints[3] != 0;
    s_.arrested = ints[4] != 0;
    applied_ = false;  // the stage start reset the materials to the scene's friction
  }

 private:
  // Everything that evolves (what a checkpoint holds).
  struct State {
    double mu = 0, mu0 = 0;                    // friction now, at the start
    double prev_mu = -1, prev_e = 0;           // the previous equilibrium
    double mu_low = 0;                         // the friction whose collapse was arrested
    double loose_e = -1, loose_mu = 0;         // loosest equilibrium found
    double dense_e = 1e300, dense_mu = 0;      // densest equilibrium found
    std::int64_t steps = 0, since = 0;         // steps of the effect, since the last friction change
    int levels = 0;                            // equilibria evaluated
    bool done = false;
    bool arrested = false;                     // a collapse past the target was stopped at this level
  };

  static std::string num(double x) {
    std::ostringstream o;
    o.precision(4);
    o << x;
    return o.str();
  }

  [[noreturn]] void fail(const std::string& why) const {
    std::ostringstream o;
    o << "target_void_ratio: void ratio " << num(o_.target()) << " +- " << num(o_.tolerance) << " not reached: " << why;
    if (s_.levels > 0)
      o << "; loosest state found e = " << num(s_.loose_e) << " at friction " << num(s_.loose_mu)
        << ", densest e = " << num(s_.dense_e) << " at friction " << num(s_.dense_mu);
    throw std::runtime_error(o.str());
  }

  void set_friction(World& w, double mu) {
    for (int m : mats_) w.materials.materials[m].friction = mu;
    w.materials_changed();
    applied_ = true;
  }

  // The stage's other effects (the servo) at their targets, and the grains' net forces small
  // against their contact forces (YADE's unbalanced force).
  bool equilibrated(const World& w) const {
    for (const Effect* e : w.active_effects)
      if (e != this && !e->converged(w)) return false;
    // Exact sums over every rank's own grains and pairs (a pair: its grain i's rank).
    ExactSum fn_sum, net_sum;
    std::int64_t c = 0, n = 0;
    const std::size_t own = w.owned();
    for (std::size_t k = 0; k < w.pairs().size(); ++k)
      if (w.pairs().touching[k] && w.pairs().i[k] < own) fn_sum.add(w.pairs().fn[k]), ++c;
    for (std::size_t k = 0; k < own; ++k)
      if (!w.particles().fixed[k]) net_sum.add(w.particles().f[k].norm()), ++n;
    c = w.total(c);
    n = w.total(n);
    const double fn = w.total(fn_sum), net = w.total(net_sum);
    if (c == 0 || !(fn > 0)) return false;
    return n > 0 && (net / static_cast<double>(n)) / (fn / static_cast<double>(c)) < o_.unbalanced;
  }

  void evaluate(World& w, double e) {
    const double target = o_.target(), mu = s_.mu;
    ++s_.levels;
    if (e > s_.loose_e) s_.loose_e = e, s_.loose_mu = mu;
    if (e < s_.dense_e) s_.dense_e = e, s_.dense_mu = mu;
    if (std::abs(e - target) <= o_.tolerance) {
      s_.done = true;
      return;
    }
    if (e < target) {
      if (s_.arrested)
        fail("the step from friction " + num(mu) + " to " + num(s_.mu_low) +
             " set off a collapse that, stopped and held at friction " + num(s_.mu0) + ", came to rest at e = " +
             num(e) + " (a metastable specimen; smaller steps: lower relax, raise factor)");
      if (s_.levels == 1)
        fail("the target is looser than the consolidation at the starting friction " + num(mu) +
             " (e = " + num(e) + "): start from a higher friction (key friction) or a looser generated state");
      fail("the last friction step overshot it (e = " + num(e) + " at friction " + num(mu) + " after e = " +
           num(s_.prev_e) + " at " + num(s_.prev_mu) + "): smaller steps: lower relax, raise factor");
    }
    if (s_.levels >= o_.max_levels) fail("max_levels = " + std::to_string(o_.max_levels) + " friction levels used");
    if (s_.arrested) {
      // Resting looser than the target after an arrest: the next step goes half as far.
      s_.arrested = false;
      s_.prev_mu = mu;
      s_.prev_e = e;
      s_.mu = 0.5 * (mu + s_.mu_low);
      s_.since = 0;
      set_friction(w, s_.mu);
      return;
    }
    if (mu <= 0) fail("the target is denser than the frictionless consolidation (e = " + num(e) + ")");
    // Secant in friction through the last two equilibria, under-relaxed (the void ratio falls
    // ever faster as the friction nears 0); without a falling pair, a fixed factor.
    double next = mu * o_.factor;
    if (s_.prev_mu > mu && s_.prev_e > e) {
      const double slope = (s_.prev_e - e) / (s_.prev_mu - mu);
      next = std::clamp(mu - o_.relax * (e - target) / slope, mu * o_.factor, mu * 0.98);
    }
    if (next < o_.min_friction) next = 0;
    s_.prev_mu = mu;
    s_.prev_e = e;
    s_.mu = next;
    s_.since = 0;
    set_friction(w, next);
  }

  Options o_;
  State s_;
  std::vector<int> mats_;
  bool applied_ = false;
};

const RegisterEffect kRegister("target_void_ratio", [](OptionReader& r) {
  TargetVoidRatio::Options o;
  o.void_ratio = r.number("void_ratio", o.void_ratio);
  o.relative_density = r.number("relative_density", o.relative_density);
  o.e_min = r.number("e_min", o.e_min);
  o.e_max = r.number("e_max", o.e_max);
  o.tolerance = r.number("tolerance", o.tolerance);
  o.friction = r.number("friction", o.friction);
  if (r.has("materials")) o.materials = r.strings("materials");
  o.factor = r.number("factor", o.factor);
  o.relax = r.number("relax", o.relax);
  o.min_friction = r.number("min_friction", o.min_friction);
  o.unbalanced = r.number("unbalanced", o.unbalanced);
  o.settle_steps = r.integer("settle_steps", o.settle_steps);
  o.check_every = r.integer("check_every", o.check_every);
  o.max_levels = r.integer("max_levels", o.max_levels);
  o.max_steps = r.integer("max_steps", o.max_steps);
  return make_checked<TargetVoidRatio>(r, o);
});

}  // namespace
}  // namespace grains::dem
