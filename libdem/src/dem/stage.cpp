#include "grains/dem/stage.h"

#include <cmath>
#include <stdexcept>

namespace grains::dem {

std::vector<Effect*> Simulation::effects_of(int k) const {
  std::vector<Effect*> out;
  for (const auto& e : global_effects) out.push_back(e.get());
  if (k >= 0 && k < static_cast<int>(stages.size()))
    for (const auto& e : stages[k].effects) out.push_back(e.get());
  return out;
}

void World::materials_changed() {
  materials.build();
  if (materials.any_friction && pairs.spring.size() != pairs.size()) pairs.spring.assign(pairs.size(), Vec3::Zero());
  bool wall_friction = false;
  for (const Wall& w : walls)
    for (std::size_t m = 0; m < materials.materials.size(); ++m) {
      const PairParams& pp = materials.pair(w.material, m);
      wall_friction |= pp.friction > 0 && (pp.kt > 0 || pp.g_star > 0);
    }
  const std::size_t nplane = walls.size() * p.size();
  if (wall_friction && plane_contacts.spring.size() != nplane) plane_contacts.spring.assign(nplane, Vec3::Zero());
  refresh_mass();
}

void Simulation::begin_stage(int k) {
  Stage& s = stages[k];
  if (!s.material_overrides.empty()) {
    for (const Material& m : s.material_overrides) {
      const int id = world.materials.find(m.name);
      if (id < 0) throw std::invalid_argument("stage '" + s.name + "': no material named '" + m.name + "'");
      world.materials.materials[id] = m;
    }
    world.materials_changed();
  }
  if (s.dt) world.opt.dt = *s.dt;
  std::vector<Effect*> fx = effects_of(k);
  for (Effect* e : fx) e->attach(world);
  world.active_effects = fx;
  lists_.build(fx);
  prepared_ = k;
}

std::string Simulation::should_stop(int k) const {
  const StopCondition& c = stages[k].stop;
  if (c.steps > 0 && stage_step >= c.steps) return "steps";
  // Relative tolerance: accumulated dt never lands exactly on the duration.
  if (c.time > 0 && world.time - stage_start_time >= c.time * (1 - 1e-12)) return "time";
  if (c.has_until() && stage_step >= c.min_steps && stage_step > 0 && stage_step % c.check_every == 0) {
    bool all = true;
    if (c.kinetic_energy_below)
      all &= world.kinetic_translational() + world.kinetic_rotational() < *c.kinetic_energy_below;
    if (all && c.converged)
      for (Effect* e : effects_of(k)) all &= e->converged(world);
    if (all && c.predicate) all &= c.predicate(world);
    if (all) return "until";
  }
  return {};
}

void Simulation::run(Observer* obs) {
  while (stage_index < static_cast<int>(stages.size())) {
    const int k = stage_index;
    const bool fresh = stage_step == 0 && !stage_prepared();
    if (!stage_prepared()) begin_stage(k);
    if (fresh) stage_start_time = world.time;
    if (!forces_ready) {
      world.compute_forces(lists_);
      forces_ready = true;
    }
    if (obs) obs->stage_started(world, stages[k], k);
    std::string why = should_stop(k);
    while (why.empty()) {
      world.step(lists_);
      ++stage_step;
      if (obs) obs->stepped(world, stages[k], k, stage_step);
      if (stop_requested) {
        why = "interrupted";
        break;
      }
      why = should_stop(k);
    }
    if (obs) obs->stage_ended(world, stages[k], k, why);
    if (why == "interrupted") return;
    ++stage_index;
    stage_step = 0;
  }
}

}  // namespace grains::dem
