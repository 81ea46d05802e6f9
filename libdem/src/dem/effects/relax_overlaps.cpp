// relax_overlaps: quasi-static removal of placement overlaps (grains/dem/relax.h).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>
#include <sstream>

#include "grains/dem/relax.h"

#include "grains/dem/world.h"

namespace grains::dem {

std::string OverlapReport::text() const {
  std::ostringstream o;
  o.precision(3);
  o << relative << " d_eq";
  if (a < 0) return o.str() + " (no contact)";
  o << " (depth " << depth << ", particle " << a;
  if (b >= 0) o << " and particle " << b;
  else o << " and wall " << wall;
  o << ")";
  return o.str();
}

OverlapReport largest_overlap(const World& w) {
  OverlapReport r;
  // This rank's grains' wall contacts (rows of n), every pair held here; then over the ranks.
  const std::size_t n = w.particles().size(), own = w.owned();
  auto diameter = [&](std::size_t k) { return 2 * w.shape_of(k).equivalent_radius(); };
  auto consider = [&](double depth, double d, std::int64_t a, std::int64_t b, const std::string* wall) {
    if (!(depth > 0) || !(d > 0) || depth / d <= r.relative) return;
    r.relative = depth / d;
    r.depth = depth;
    r.a = a;
    r.b = b;
    r.wall = wall ? *wall : std::string();
  };
  for (std::size_t k = 0; k < w.pairs().size(); ++k) {
    if (!w.pairs().touching[k]) continue;
    const std::uint32_t i = w.pairs().i[k], j = w.pairs().j[k];
    consider(w.pairs().depth[k], std::min(diameter(i), diameter(j)), w.particles().id[i], w.particles().id[j], nullptr);
  }
  for (std::size_t m = 0; m < w.walls().size(); ++m) {
    const Wall& W = w.wall(m);
    if (W.kind == Wall::Kind::Mesh) continue;
    for (std::size_t k = 0; k < own; ++k) {
      const std::size_t idx = m * n + k;
      if (idx >= w.plane_contacts().touching.size() || !w.plane_contacts().touching[idx]) continue;
      consider(w.plane_contact_depth(m, k), diameter(k), w.particles().id[k], -1, &W.name);
    }
  }
  // Mesh walls: their contact slots, in the order of the mesh walls among the walls.
  std::size_t mesh = 0;
  for (const Wall& W : w.walls()) {
    if (W.kind != Wall::Kind::Mesh) continue;
    if (mesh < w.mesh_contacts().size())
      for (std::size_t k = 0; k < own; ++k)
        for (int c = 0; c < w.mesh_contacts().count[mesh * n + k]; ++c)
          consider(w.mesh_contacts().cur[(mesh * n + k) * MeshContacts::kSlots + c].depth, diameter(k), w.particles().id[k], -1,
                   &W.name);
    ++mesh;
  }
  if (Comm* c = w.comm(); c && c->size() > 1) {
    // The deepest over the ranks (ties: the lowest rank's), the same report on every rank.
    std::vector<char> mine;
    auto put = [&](const void* v, std::size_t len) { mine.insert(mine.end(), static_cast<const char*>(v), static_cast<const char*>(v) + len); };
    put(&r.relative, 8), put(&r.depth, 8), put(&r.a, 8), put(&r.b, 8);
    mine.insert(mine.end(), r.wall.begin(), r.wall.end());
    std::vector<std::vector<char>> all;
    c->allgather(mine, all);
    for (const auto& e : all) {
      OverlapReport o;
      std::memcpy(&o.relative, e.data(), 8), std::memcpy(&o.depth, e.data() + 8, 8);
      std::memcpy(&o.a, e.data() + 16, 8), std::memcpy(&o.b, e.data() + 24, 8);
      o.wall.assign(e.begin() + 32, e.end());
      if (&e == &all.front() || o.relative > r.relative) r = o;
    }
  }
  return r;
}

OptionErrors RelaxOverlaps::check(const Options& o) {
  OptionErrors e;
  if (!(o.tolerance > 0 && o.tolerance < 1))
    e.push_back({"tolerance", "= " + option_value(o.tolerance) + " must lie in (0, 1) (a fraction of the grain's equivalent diameter)"});
  if (!(o.max_step > 0 && o.max_step <= 0.1))
    e.push_back({"max_step", "= " + option_value(o.max_step) + " must lie in (0, 0.1] (a fraction of the grain's equivalent radius per step)"});
  return e;
}

void RelaxOverlaps::before_step(World& w) {
  // The stage's first step sees the contacts of its start (a resumed run brought them with
  // its checkpoint: load()).
  if (!have_initial_) initial_ = largest_overlap(w);
  have_initial_ = true;
  // Every step from rest: the grains move by dt^2/2 F/m (no inertia carries them on).
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(w.particles().size());
#pragma omp parallel for schedule(static) if (n > w.par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    w.particles().v[k].setZero();
    w.particles().omega[k].setZero();
  }
}

void RelaxOverlaps::damping(World& w) {
  // From rest a grain moves by dt^2/2 F/m and turns by about dt^2/2 |T| / I_min: both capped
  // at max_step x its equivalent radius (the turn at the grain's bounding radius).
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(w.particles().size());
  const double h = 0.5 * w.opt.dt * w.opt.dt;
#pragma omp parallel for schedule(static) if (n > w.par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    if (w.particles().fixed[k]) continue;
    const double step = o_.max_step * w.shape_of(k).equivalent_radius();
    const double f = w.particles().f[k].norm(), fmax = step * w.particles().mass[k] / h;
    if (f > fmax) w.particles().f[k] *= fmax / f;
    const double t = w.particles().t[k].norm(), tmax = step * w.particles().inertia[k].minCoeff() / (h * std::max(w.particles().radius[k], 1e-300));
    if (t > tmax) w.particles().t[k] *= tmax / t;
  }
}

bool RelaxOverlaps::converged(const World& w) const { return largest_overlap(w).relative <= o_.tolerance; }

std::string RelaxOverlaps::status(const World& w) const {
  return "largest overlap " + largest_overlap(w).text() + ", at the stage start " + initial_.text();
}

void RelaxOverlaps::save(std::ostream& os) const {
  const double v[2] = {initial_.relative, initial_.depth};
  const std::int64_t ids[2] = {initial_.a, initial_.b};
  os.write(reinterpret_cast<const char*>(v), sizeof v);
  os.write(reinterpret_cast<const char*>(ids), sizeof ids);
  const std::uint32_t len = static_cast<std::uint32_t>(initial_.wall.size());
  os.write(reinterpret_cast<const char*>(&len), sizeof len);
  os.write(initial_.wall.data(), len);
}

void RelaxOverlaps::load(std::istream& is) {
  double v[2] = {0, 0};
  std::int64_t ids[2] = {-1, -1};
  std::uint32_t len = 0;
  is.read(reinterpret_cast<char*>(v), sizeof v);
  is.read(reinterpret_cast<char*>(ids), sizeof ids);
  is.read(reinterpret_cast<char*>(&len), sizeof len);
  if (!is || len > 4096) throw std::runtime_error("relax_overlaps: damaged effect state");
  initial_.relative = v[0];
  initial_.depth = v[1];
  initial_.a = ids[0];
  initial_.b = ids[1];
  initial_.wall.assign(len, '\0');
  is.read(initial_.wall.data(), len);
  have_initial_ = true;
}

namespace {
const RegisterEffect kRegister("relax_overlaps", [](OptionReader& r) {
  RelaxOverlaps::Options o;
  o.tolerance = r.number("tolerance", o.tolerance);
  o.max_step = r.number("max_step", o.max_step);
  return make_checked<RelaxOverlaps>(r, o);
});
}  // namespace

}  // namespace grains::dem
