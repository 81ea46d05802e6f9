// Stages: a list of effects plus a stop condition. A simulation is the world, the effects
// active in every stage, and the stages in order. Running a stage builds its per-phase
// effect lists once; an effect no stage lists is never constructed.
//
// A protocol (packing, triaxial) is just stages: e.g. triaxial = consolidate (servo_walls on
// all six walls, stop when converged) -> shear (servo_walls on the four lateral walls +
// wall_velocity on the top/bottom, stop at an axial strain / a time).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/dem/world.h"

namespace grains::dem {

struct StopCondition {
  std::int64_t steps = 0;  // stop after this many steps of the stage (0: no limit)
  double time = 0;         // stop after this much simulated time in the stage (0: no limit)
  // "until" conditions: when any is set, the stage also stops once ALL set ones hold,
  // checked every check_every steps and not before min_steps.
  std::optional<double> kinetic_energy_below;  // J, translational + rotational
  bool converged = false;                      // every effect reports converged()
  // A custom predicate (e.g. a triaxial stage's axial strain), same rules as the above.
  std::function<bool(const World&)> predicate;
  std::int64_t min_steps = 0;
  std::int64_t check_every = 100;
  bool has_until() const { return kinetic_energy_below.has_value() || converged || bool(predicate); }
};

struct Stage {
  std::string name;
  std::vector<std::unique_ptr<Effect>> effects;
  StopCondition stop;
  std::optional<double> dt;                  // replaces the world's dt from this stage on
  std::vector<Material> material_overrides;  // replace materials of the same name at the start
};

// Called by Simulation::run. All hooks optional.
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void stage_started(const World&, const Stage&, int /*index*/) {}
  // After every step; `stage_step` counts the stage's steps (1 after its first).
  virtual void stepped(const World&, const Stage&, int /*index*/, std::int64_t /*stage_step*/) {}
  virtual void stage_ended(const World&, const Stage&, int /*index*/, const std::string& /*why*/) {}
};

// A run that went unstable (Simulation::run throws it): the state is not finite, two
// bodies overlap by a large part of their size, or the kinetic energy keeps doubling.
// what(): the step, the stage, the grain, what was wrong, the time step and the critical one.
class UnstableRun : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The run-time stability guard: checked every `every` steps, at every multiple of `sync`
// (a run sets it to its checkpoint interval, so no checkpoint holds a state the guard has
// not passed) and before every stage end. It reads the state and changes nothing: a stable
// run goes exactly as without it.
struct StabilityGuard {
  bool enabled = true;
  // Every 100 steps keeps its cost a small fraction of even a sphere packing's step (measured
  // in bench/dem.md); an unstable step blows up overlaps within tens of steps.
  std::int64_t every = 100;
  std::int64_t sync = 0;
  // An overlap (particle-particle, plane or facet wall) beyond this fraction of the smaller
  // grain's equivalent radius: a working contact overlaps by a few percent of it.
  double overlap_fraction = 0.5;
  // This many checks in a row with the kinetic energy at least doubled since the one before
  // (exponential growth, 16x in 400 steps; a grain falling from rest doubles only at the
  // first two checks).
  int growth_checks = 4;
  // Kept between checks (not checkpointed: a resumed run starts the count afresh).
  double last_kinetic = -1;
  int growing = 0;
  bool due(std::int64_t step) const {
    return enabled && ((every > 0 && step % every == 0) || (sync > 0 && step % sync == 0));
  }
  // Empty when the state passes; else what is wrong (the step, the grain, the value).
  std::string check(const World& w);
};

class Simulation {
 public:
  World world;
  std::vector<std::unique_ptr<Effect>> global_effects;  // active in every stage
  std::vector<Stage> stages;

  // Progress (saved in checkpoints).
  int stage_index = 0;
  std::int64_t stage_step = 0;
  double stage_start_time = 0;
  bool forces_ready = false;  // the first force evaluation happened
  bool stop_requested = false;  // set from outside (signal handler) to stop after the step
  StabilityGuard guard;

  // Runs from the current position (stage_index, stage_step) to the end of the last stage.
  // `resumed`: the effects' states were just loaded from a checkpoint (do not re-initialise).
  void run(Observer* obs = nullptr);
  // Effects of stage k in phase-list order (globals first): what a checkpoint saves.
  std::vector<Effect*> effects_of(int k) const;
  // Prepares stage k (overrides, dt, attach, phase lists) without stepping: run() does it,
  // checkpoint loading needs it before the effects' own states are read back.
  void begin_stage(int k);
  bool stage_prepared() const { return prepared_ == stage_index; }
  // Why stage k should stop now (empty: keep going).
  std::string should_stop(int k) const;
  // Runs the guard now; throws UnstableRun (with the time step and the critical one) if the
  // state fails it.
  void check_stability(int k);

 private:
  PhaseLists lists_;
  int prepared_ = -1;
};

}  // namespace grains::dem
