// Effects: everything the step does beyond integration and contacts (gravity, damping,
// servo walls, radius expansion, velocity resets, ...). Each effect declares the phases it
// takes part in (LAMMPS' setmask); a stage builds one list per phase once, so an effect a
// stage does not list is never called and allocates nothing.
//
// Adding an effect: a class deriving from Effect with a plain options struct, one file in
// libdem/src/dem/effects/, and one line in the scene reader (scene.cpp, effect_from_toml).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace grains::dem {

class World;

// Where in World::step an effect is called (see world.h for the step, in order).
enum Phase : unsigned {
  BeforeStep = 1u << 0,  // before the first half kick: set wall velocities, grow shapes, reset velocities
  Force = 1u << 1,       // after contact forces: add body forces (gravity, drag)
  Damping = 1u << 2,     // after all forces: modify them (Cundall local damping)
  AfterStep = 1u << 3,   // after the second half kick: measure (velocities and positions agree)
};
inline constexpr unsigned kPhaseCount = 4;
const char* phase_name(unsigned phase_index);

class Effect {
 public:
  virtual ~Effect() = default;
  // The scene keyword (`type = "..."`), also the name in --profile output.
  virtual const char* name() const = 0;
  virtual unsigned phases() const = 0;
  // Once when a stage that lists the effect starts, after the world is initialised; create
  // the columns only this effect needs here.
  virtual void attach(World&) {}
  virtual void before_step(World&) {}
  virtual void force(World&) {}
  virtual void damping(World&) {}
  virtual void after_step(World&) {}
  // Potential energy this effect's field stores (gravity), for the energy series.
  virtual double potential_energy(const World&) const { return 0; }
  // For the stop condition `converged = true`: has the effect reached its target (a servo
  // its stress)? Effects with no target are always converged.
  virtual bool converged(const World&) const { return true; }
  // A one-line status for logs (e.g. the servo's stresses).
  virtual std::string status(const World&) const { return {}; }
  // Checkpoints: the effect's own evolving state (not its options, which come from the scene).
  virtual void save(std::ostream&) const {}
  virtual void load(std::istream&) {}
  // Particles were re-ordered (spatial sort): new index k holds old particle perm[k].
  virtual void permute(const std::vector<std::uint32_t>&) {}
  // The run folder, for effects that write their own files (triaxial_measure); called by
  // RunOutput before the run starts.
  virtual void set_output_dir(const std::string&) {}
};

}  // namespace grains::dem
