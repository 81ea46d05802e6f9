// Built-in effects that other code (tests, benches) uses by name, one class per scene key
// (`type = "..."` in [[effects]]), each in its own file libdem/src/dem/effects/KEY.cpp that
// registers the key (effect.h: RegisterEffect), with a plain options struct whose static
// check() is the one place its values are validated. The triaxial pair is in triaxial.h.
#pragma once

#include <string>
#include <vector>

#include "grains/dem/effect.h"
#include "grains/shape/poly_superellipsoid.h"

namespace grains::dem {

// F += m g on every free particle. Potential energy -sum m g.(x - domain_lo).
class Gravity final : public Effect {
 public:
  struct Options {
    Vec3 g{0, 0, -9.81};
  };
  static OptionErrors check(const Options& o);
  explicit Gravity(Options o) : o_(o) {}
  const char* name() const override { return "gravity"; }
  unsigned phases() const override { return Phase::Force; }
  void force(World& w) override;
  double potential_energy(const World& w) const override;
  const Options& options() const { return o_; }

 private:
  Options o_;
};

// Cundall's local (non-viscous) damping: F_a -= alpha |F_a| sign(v_a) per component, the
// same for torques with the angular velocity. The seed uses alpha = 0.3.
class LocalDamping final : public Effect {
 public:
  struct Options {
    double alpha = 0.3;
  };
  static OptionErrors check(const Options& o);
  explicit LocalDamping(Options o) : o_(o) {}
  const char* name() const override { return "local_damping"; }
  unsigned phases() const override { return Phase::Damping; }
  void damping(World& w) override;

 private:
  Options o_;
};

// Background viscous damping: F -= c m v, T -= c I w (c in 1/s).
class ViscousDamping final : public Effect {
 public:
  struct Options {
    double coefficient = 1;
  };
  static OptionErrors check(const Options& o);
  explicit ViscousDamping(Options o) : o_(o) {}
  const char* name() const override { return "viscous_damping"; }
  unsigned phases() const override { return Phase::Damping; }
  void damping(World& w) override;

 private:
  Options o_;
};

// Stress-controlled plane walls. Each step a servo wall moves along its normal (into the
// packing when the measured stress is below the target) by
//   dx = gain * (sigma_target - sigma) * A / k_sum,
// k_sum the sum of the normal stiffnesses of the wall's REAL contacts (touching ones only),
// A the wall's area (from the box extents), capped at max_velocity * dt. With gain <= 1 a
// wall never overshoots by more than one contact's compliance.
class ServoWalls final : public Effect {
 public:
  struct Options {
    std::vector<std::string> walls;   // wall names (box walls: x-, x+, y-, y+, z-, z+)
    std::vector<double> stress;       // target per wall (Pa, compressive > 0); one value = all
    double gain = 0.5;
    double max_velocity = 0;          // m/s; 0: 1e-3 mean radius per step
    double tolerance = 0.01;          // converged when |sigma/target - 1| < tolerance for all
  };
  static OptionErrors check(const Options& o);
  explicit ServoWalls(Options o) : o_(std::move(o)) {}
  const char* name() const override { return "servo_walls"; }
  unsigned phases() const override { return Phase::BeforeStep; }
  void attach(World& w) override;
  void validate(const World& w) const override;
  void before_step(World& w) override;
  bool converged(const World& w) const override;
  std::string status(const World& w) const override;
  // Measured normal stress on wall index w (compressive > 0).
  static double wall_stress(const World& w, int wall);

 private:
  Options o_;
  std::vector<int> idx_;
  double vmax_ = 0;
};

// Grows (or shrinks) every shape of the world from its current scale to `target_scale`,
// by `rate` (scale per second) or within `duration` seconds.
class RadiusExpansion final : public Effect {
 public:
  struct Options {
    double target_scale = 1;
    double rate = 0;      // 1/s; 0: from duration
    double duration = 0;  // s
  };
  static OptionErrors check(const Options& o);
  explicit RadiusExpansion(Options o) : o_(o) {}
  const char* name() const override { return "radius_expansion"; }
  unsigned phases() const override { return Phase::BeforeStep; }
  void attach(World& w) override;
  void before_step(World& w) override;
  bool converged(const World& w) const override;
  void save(std::ostream& os) const override;
  void load(std::istream& is) override;

 private:
  Options o_;
  double rate_ = 0;
};

// Sets every velocity and angular velocity to zero every `every` steps.
class VelocityReset final : public Effect {
 public:
  struct Options {
    long every = 100;
  };
  static OptionErrors check(const Options& o);
  explicit VelocityReset(Options o) : o_(o) {}
  const char* name() const override { return "velocity_reset"; }
  unsigned phases() const override { return Phase::BeforeStep; }
  void before_step(World& w) override;

 private:
  Options o_;
};

// Sets the velocity of named walls while the stage runs (strain-controlled walls); the
// velocity goes back to zero when the stage ends only if the next stage says so.
class WallVelocity final : public Effect {
 public:
  struct Options {
    std::vector<std::string> walls;
    std::vector<Vec3> velocity;  // one per wall, or one for all
  };
  static OptionErrors check(const Options& o);
  explicit WallVelocity(Options o) : o_(std::move(o)) {}
  const char* name() const override { return "wall_velocity"; }
  unsigned phases() const override { return Phase::BeforeStep; }
  void attach(World& w) override;
  void validate(const World& w) const override;
  void before_step(World& w) override;

 private:
  Options o_;
  std::vector<int> idx_;
};

// Index of the wall called `name`, or -1.
int find_wall(const World& w, const std::string& name);
// Indices of the walls `names`; std::invalid_argument "EFFECT: no wall named ..." for a
// missing one (or one that is not a plane, with planes_only).
std::vector<int> find_walls(const World& w, const std::vector<std::string>& names, const std::string& effect,
                            bool planes_only);

}  // namespace grains::dem
