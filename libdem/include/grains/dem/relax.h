// Overlap relaxation: removes the small overlaps that placing grains at given poses leaves
// (a CT specimen's fitted grains at their scanned poses, docs/ct.md "The digital twin"),
// without letting the energy stored in those overlaps throw the grains about.
#pragma once

#include <cstdint>
#include <string>

#include "grains/dem/effect.h"

namespace grains::dem {

class World;

// The deepest contact of the last contact phase, as a fraction of the smaller grain's
// volume-equivalent diameter (a grain's own against a wall).
struct OverlapReport {
  double relative = 0;     // depth / d_eq of the smaller grain (0: nothing touches)
  double depth = 0;        // the same contact's depth (length)
  std::int64_t a = -1;     // particle id (Particles::id) of one grain, -1 none
  std::int64_t b = -1;     // the other grain's id, or -1 for a wall
  std::string wall;        // the wall's name when b == -1 and a >= 0
  // "0.031 d_eq (depth 2.1e-05, particles 12 and 31)" or "... particle 4 and wall z-".
  std::string text() const;
};
// Over particle pairs, plane walls and mesh walls.
OverlapReport largest_overlap(const World& w);

// relax_overlaps: a quasi-static stage that pushes overlapping grains apart with the
// contact law itself. Each step starts from rest (every velocity and angular velocity set to
// zero, BeforeStep), so a grain moves by dt^2/2 F/m: a steepest descent of the contact
// energy with no inertia, in which a contact loses about (dt / t_c)^2 / 2 of its overlap per
// step (2 % at the default time step, safety 0.2); the force and torque on each grain are
// capped (Damping) so that no grain moves more than `max_step` of its equivalent radius in a
// step, whatever the overlap. Converged once the largest overlap (largest_overlap) is at most
// `tolerance`. Gravity and other loads of the stage act too: list them in the later stages.
class RelaxOverlaps final : public Effect {
 public:
  struct Options {
    double tolerance = 0.005;  // of the smaller grain's equivalent diameter
    double max_step = 0.01;    // largest motion of a grain's surface in one step, of its equivalent radius
  };
  static OptionErrors check(const Options& o);
  explicit RelaxOverlaps(Options o) : o_(o) {}
  const char* name() const override { return "relax_overlaps"; }
  unsigned phases() const override { return Phase::BeforeStep | Phase::Damping; }
  void before_step(World& w) override;
  void damping(World& w) override;
  bool converged(const World& w) const override;
  std::string status(const World& w) const override;
  void save(std::ostream& os) const override;
  void load(std::istream& is) override;
  // The largest overlap when the stage started.
  const OverlapReport& initial() const { return initial_; }

 private:
  Options o_;
  OverlapReport initial_;
  bool have_initial_ = false;
};

}  // namespace grains::dem
