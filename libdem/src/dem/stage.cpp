#include "grains/dem/stage.h"

#include <cmath>
#include <sstream>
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
  if (materials.any_friction && pairs_.spring.size() != pairs_.size()) pairs_.spring.assign(pairs_.size(), Vec3::Zero());
  const std::size_t nplane = walls_.size() * p.size();
  if (wall_friction() && plane_contacts_.spring.size() != nplane) plane_contacts_.spring.assign(nplane, Vec3::Zero());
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
      // Before the observer: the outputs (a checkpoint above all) never take a state the
      // guard has failed.
      if (guard.due(world.step_count)) check_stability(k);
      if (obs) obs->stepped(world, stages[k], k, stage_step);
      if (stop_requested) {
        why = "interrupted";
        break;
      }
      why = should_stop(k);
    }
    if (guard.enabled) check_stability(k);
    if (obs) obs->stage_ended(world, stages[k], k, why);
    if (why == "interrupted") return;
    ++stage_index;
    stage_step = 0;
  }
}

std::string StabilityGuard::check(const World& w) {
  const Particles& p = w.particles();
  // This rank's grains (a decomposed run: each rank checks its own, and check_stability
  // hands every rank the first rank's finding). The kinetic energy is over every rank, so it
  // is taken first, by every rank alike, whatever this rank finds.
  const std::size_t n = w.owned(), rows = p.size();
  const double ke = w.kinetic_translational() + w.kinetic_rotational();
  std::ostringstream o;
  o.precision(6);
  // Non-finite state: one sum over every coordinate (a NaN or inf anywhere makes it so),
  // then a search only when it fails.
  double acc = 0;
  for (std::size_t k = 0; k < n; ++k) acc += p.x[k].sum() + p.v[k].sum() + p.omega[k].sum() + p.f[k].sum();
  if (!std::isfinite(acc)) {
    std::size_t bad = n;
    for (std::size_t k = 0; k < n && bad == n; ++k)
      if (!p.x[k].allFinite() || !p.v[k].allFinite() || !p.omega[k].allFinite() || !p.f[k].allFinite()) bad = k;
    if (bad < n)
      o << "grain " << p.id[bad] << " has a non-finite state (position " << p.x[bad].transpose() << ", velocity "
        << p.v[bad].transpose() << ", force " << p.f[bad].transpose() << ")";
    else
      o << "the grains' positions, velocities or forces overflow (their sum is " << acc << ")";
    return o.str();
  }
  auto size_of = [&](std::size_t k) { return w.shape_of(k).equivalent_radius(); };
  const PairStore& s = w.pairs();
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s.touching[k]) continue;
    const std::uint32_t i = s.i[k], j = s.j[k];
    const double lim = overlap_fraction * std::min(size_of(i), size_of(j));
    if (s.depth[k] > lim) {
      o << "grains " << p.id[i] << " and " << p.id[j] << " overlap by " << s.depth[k] << " m, "
        << s.depth[k] / std::min(size_of(i), size_of(j)) << " of the smaller one's equivalent radius (the guard allows "
        << overlap_fraction << ")";
      return o.str();
    }
  }
  for (std::size_t wall = 0; wall < w.walls().size(); ++wall) {
    if (w.wall(wall).kind != Wall::Kind::Plane) continue;
    for (std::size_t k = 0; k < n; ++k) {
      if (!w.plane_contacts().touching[wall * rows + k]) continue;
      const double d = w.plane_contact_depth(wall, k);
      if (d > overlap_fraction * size_of(k)) {
        o << "grain " << p.id[k] << " overlaps wall '" << w.wall(wall).name << "' by " << d << " m, " << d / size_of(k)
          << " of its equivalent radius (the guard allows " << overlap_fraction << ")";
        return o.str();
      }
    }
  }
  const MeshContacts& mc = w.mesh_contacts();
  for (std::size_t m = 0; m < mc.size(); ++m)
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t e = m * rows + k;
      for (int c = 0; c < mc.count[e]; ++c) {
        const double d = mc.cur[e * MeshContacts::kSlots + c].depth;
        if (d > overlap_fraction * size_of(k)) {
          o << "grain " << p.id[k] << " overlaps mesh wall '" << w.wall(mc.wall[m]).name << "' by " << d << " m, "
            << d / size_of(k) << " of its equivalent radius (the guard allows " << overlap_fraction << ")";
          return o.str();
        }
      }
    }
  growing = last_kinetic > 0 && ke >= 2 * last_kinetic ? growing + 1 : 0;
  if (growing >= growth_checks) {
    // Growth from next to nothing is physical (grains expanding into contact, a bed set in
    // motion): it counts only once some grain moves by 5 % of its radius in one step, which
    // an unstable step reaches within a few checks and a resolved motion does not.
    std::size_t fast = 0;
    double most = -1;
    for (std::size_t k = 0; k < n; ++k)
      if (const double m = p.v[k].norm() * w.opt.dt / p.radius[k]; m > most) most = m, fast = k;
    if (most > 0.05) {
      o << "the kinetic energy doubled at each of the last " << growing << " checks (every " << every
        << " steps), to " << ke << " J; the fastest grain, " << p.id[fast] << ", moves " << most
        << " of its radius per step (" << p.v[fast].norm() << " m/s)";
      growing = 0;
      last_kinetic = ke;
      return o.str();
    }
  }
  last_kinetic = ke;
  return {};
}

void Simulation::check_stability(int k) {
  std::string bad = guard.check(world);
  if (Comm* c = world.comm(); c && c->size() > 1) {
    // Every rank stops alike, with the first rank's finding.
    std::vector<std::vector<char>> all;
    c->allgather(std::vector<char>(bad.begin(), bad.end()), all);
    bad.clear();
    for (const auto& a : all)
      if (!a.empty()) {
        bad.assign(a.begin(), a.end());
        break;
      }
  }
  if (bad.empty()) return;
  const double tc = world.critical_dt();
  std::ostringstream o;
  o.precision(6);
  o << "unstable run at step " << world.step_count << " (stage " << k << " '" << stages[k].name << "', t = " << world.time
    << " s): " << bad << "; the time step dt = " << world.opt.dt << " s is " << world.opt.dt / tc
    << " x the critical step " << tc << " s (sqrt(m_min/k_max)): lower [time] dt or safety";
  throw UnstableRun(o.str());
}

}  // namespace grains::dem
