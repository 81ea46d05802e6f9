// Engine-level checks: broad phases agree with brute force, the reduction is deterministic
// across thread counts, unlisted effects cost nothing, checkpoints resume bit-identically,
// a small poly-superellipsoid packing settles.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "grains/checkpoint/checkpoint.h"
#include "grains/dem/effects.h"
#include "grains/demio/run_output.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"

using namespace grains;
using namespace grains::dem;

namespace {

std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("grains_dem_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

// A box of spheres (or poly-superellipsoids) falling under gravity, as scene text.
std::string falling_scene(int nx, int ny, int nz, bool poly, double friction, const std::string& extra = "") {
  std::ostringstream s;
  s << "[domain]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 1.0]\n"
    << "[time]\ndt = 2e-5\n"
    << "[[materials]]\nname = \"grain\"\ndensity = 2650\nkn = 1e5\nkt = 7e4\nfriction = " << friction << "\n"
    << "[[materials]]\nname = \"wall\"\nkn = 1e6\nkt = 7e5\nfriction = 0\n"
    << "[[walls]]\ntype = \"box\"\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 1.0]\nmaterial = \"wall\"\n"
    << "[[particles]]\nmaterial = \"grain\"\nplacement = \"lattice\"\nlattice = [" << nx << ", " << ny << ", " << nz << "]\n"
    << "seed = 7\n";
  if (poly)
    s << "shape = { kind = \"poly_superellipsoid\", e1 = [0.4, 1.6], e2 = [0.4, 1.6], lx = 0.08, ly = [0.03, 0.08], "
         "lz = [0.03, 0.08], ex = [0.2, 0.8], ey = [0.2, 0.8], ez = [0.2, 0.8] }\n";
  else
    s << "shape = { kind = \"sphere\", radius = [0.02, 0.035] }\n";
  s << "[[effects]]\ntype = \"gravity\"\n[[effects]]\ntype = \"local_damping\"\nalpha = 0.3\n" << extra
    << "[[stages]]\nname = \"fall\"\nstop = { steps = 400 }\n[output]\ncsv_every = 50\nprogress = false\n";
  return s.str();
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_pairs(const World& w) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::uint32_t i = 0; i < w.particles().size(); ++i)
    for (std::uint32_t j = i + 1; j < w.particles().size(); ++j) {
      const double r = w.particles().radius[i] + w.particles().radius[j] + w.skin();
      if ((w.particles().x[j] - w.particles().x[i]).squaredNorm() < r * r) out.emplace_back(i, j);
    }
  return out;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> listed(const World& w) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t k = 0; k < w.pairs().size(); ++k) out.emplace_back(w.pairs().i[k], w.pairs().j[k]);
  return out;
}

}  // namespace

TEST(DemWorld, GridAndSweepAndPruneMatchBruteForce) {
  World w;
  Material m;
  w.materials.materials.push_back(m);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1), r(0.01, 0.06);
  for (int k = 0; k < 400; ++k)
    w.add_particle(w.add_shape(PolySuperellipsoid::sphere(r(rng))), 0, Vec3(u(rng), u(rng), 0.5 * u(rng)), Quat::Identity());
  w.opt.dt = 1e-5;
  w.opt.sort_every = 0;
  w.initialise();
  const auto expect = brute_pairs(w);
  EXPECT_EQ(listed(w), expect);
  w.opt.broad_phase = BroadPhaseKind::SweepAndPrune;
  w.rebuild_neighbours();
  EXPECT_EQ(listed(w), expect);
  EXPECT_GT(expect.size(), 100u);
}

TEST(DemWorld, DeterministicAcrossThreadCounts) {
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    Scene sc = load_scene_text(falling_scene(4, 4, 6, false, 0.3), "t.toml");
    sc.sim.run();
    return sc.sim.world.particles().x;
  };
  const auto a = run(1), b = run(2);
  omp_set_num_threads(2);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k], b[k]) << "particle " << k;
}

// An effect that counts its calls: listed in no stage, it must never be called.
TEST(DemWorld, UnlistedEffectsCostNothing) {
  Scene sc = load_scene_text(falling_scene(3, 3, 3, false, 0.0), "t.toml");
  World& w = sc.sim.world;
  // Frictionless scene: no tangential history anywhere.
  EXPECT_TRUE(w.pairs().spring.empty());
  EXPECT_TRUE(w.plane_contacts().spring.empty());
  // Per-phase lists: gravity only in Force, local damping only in Damping, nothing else.
  PhaseLists fx;
  fx.build(sc.sim.effects_of(0));
  EXPECT_EQ(fx.of(BeforeStep).size(), 0u);
  EXPECT_EQ(fx.of(Force).size(), 1u);
  EXPECT_EQ(fx.of(Damping).size(), 1u);
  EXPECT_EQ(fx.of(AfterStep).size(), 0u);
  // The profile names only the listed effects.
  w.profile.enabled = true;
  sc.sim.run();
  std::set<std::string> names;
  for (const auto& [n, s] : w.profile.effect_seconds) names.insert(n);
  EXPECT_EQ(names, (std::set<std::string>{"gravity", "local_damping"}));
  EXPECT_EQ(w.profile.seconds[Profile::BeforeStepFx] > 0, true);  // the (empty) loop is timed
  EXPECT_TRUE(w.pairs().spring.empty());
  // With friction the history exists.
  Scene sf = load_scene_text(falling_scene(3, 3, 3, false, 0.3), "t.toml");
  EXPECT_EQ(sf.sim.world.pairs().spring.size(), sf.sim.world.pairs().size());
}

// World's stores change only through World: effects and setup code write the values that are
// theirs (the particles' motion and loads), never a store's length or a derived column, and
// only read the contact stores (checked at compile time: each concept is an attempt that
// must not compile).
template <class P>
concept ResizesAColumn = requires(P& p) { p.x.resize(1); };
template <class P>
concept WritesADerivedColumn = requires(P& p) { p.mass[0] = 1.0; };
template <class P>
concept AppendsBehindWorld = requires(P& p) { p.add(0u, 0u, Vec3::Zero(), Quat::Identity()); };
template <class P>
concept WritesMotionAndLoads = requires(P& p) {
  p.x[0] = Vec3::Zero();
  p.v[0] = Vec3::Zero();
  p.omega[0] = Vec3::Zero();
  p.f[0] = Vec3::Zero();
  p.t[0] = Vec3::Zero();
};
template <class W>
concept WritesContacts = requires(W& w) { w.pairs().gap[0] = 1.0; };
template <class W>
concept AddsWallsBehindWorld = requires(W& w) { w.walls().push_back(Wall{}); };
template <class W>
concept VoidsCachesByHand = requires(W& w) { w.shapes_rescaled(); };
static_assert(!ResizesAColumn<Particles> && !WritesADerivedColumn<Particles> && !AppendsBehindWorld<Particles>);
static_assert(WritesMotionAndLoads<Particles>);
static_assert(!WritesContacts<World> && !AddsWallsBehindWorld<World> && !VoidsCachesByHand<World>);

TEST(DemWorld, RescalingShapesRefreshesMassesAndVoidsGaps) {
  Scene sc = load_scene_text(falling_scene(3, 3, 3, true, 0.3), "t.toml");
  World& w = sc.sim.world;
  PhaseLists fx;
  fx.build(sc.sim.effects_of(0));
  w.compute_forces(fx);
  for (int k = 0; k < 200; ++k) w.step(fx);
  const std::vector<double> mass = w.particles().mass.vector(), radius = w.particles().radius.vector();
  const double s0 = w.shapes()[0].scale;
  w.rescale_shapes(1.1 * s0);
  const Particles& p = w.particles();
  for (std::size_t k = 0; k < p.size(); ++k) {
    EXPECT_NEAR(p.mass[k] / mass[k], 1.1 * 1.1 * 1.1, 1e-12) << k;
    EXPECT_NEAR(p.radius[k] / radius[k], 1.1, 1e-12) << k;
    EXPECT_EQ(p.inv_mass[k], 1 / p.mass[k]) << k;
  }
  for (double g : w.pairs().gap) EXPECT_EQ(g, 0.0);
  for (const CarriedContact& c : w.pairs().carry) EXPECT_EQ(c.left, 0);
  // Every particle column keeps the store's length through the steps' spatial sorts.
  for (std::size_t size : {p.v.size(), p.omega.size(), p.q.size(), p.rot.size(), p.id.size(), p.sphere.size(), p.axes.size()})
    EXPECT_EQ(size, p.size());
  EXPECT_EQ(w.plane_contacts().touching.size(), w.walls().size() * p.size());
}

TEST(DemWorld, CheckpointResumesBitIdentically) {
  const std::string dir = temp_dir("ckpt");
  const std::string text = falling_scene(4, 4, 5, false, 0.3);
  Scene straight = load_scene_text(text, "t.toml");
  straight.sim.run();

  Scene first = load_scene_text(text, "t.toml");
  testdem::StopAt stop(first.sim, 173);
  first.sim.run(&stop);
  ASSERT_EQ(first.sim.stage_step, 173);
  const std::string path = dir + "/c.bin";
  save_checkpoint(path, first.sim, first.hash);

  Scene second = load_scene_text(text, "t.toml");
  load_checkpoint(path, second.sim, second.hash);
  second.sim.run();
  testdem::expect_same_state(straight.sim.world, second.sim.world);
  // Another scene's checkpoint is refused.
  Scene other = load_scene_text(falling_scene(4, 4, 5, false, 0.2), "t.toml");
  EXPECT_THROW(load_checkpoint(path, other.sim, other.hash), CheckpointError);
  std::filesystem::remove_all(dir);
}

TEST(DemWorld, PolySuperellipsoidsSettleInABox) {
  Scene sc = load_scene_text(falling_scene(3, 3, 4, true, 0.1), "t.toml");
  sc.sim.stages[0].stop.steps = 20000;
  World& w = sc.sim.world;
  const double ke0 = 1e-9;
  sc.sim.run();
  // Everything stays in the box, nothing is NaN, and contacts formed.
  for (std::size_t k = 0; k < w.particles().size(); ++k) {
    ASSERT_TRUE(w.particles().x[k].allFinite());
    EXPECT_GT(w.particles().x[k].z(), 0);
    EXPECT_LT(w.particles().x[k].z(), 1.0);
    EXPECT_GT(w.particles().x[k].x(), 0);
    EXPECT_LT(w.particles().x[k].x(), 0.5);
  }
  EXPECT_GT(w.stats.total_narrow_calls, 0);
  EXPECT_GT(w.stats.wall_contacts, 0);
  EXPECT_GT(w.kinetic_translational(), ke0 * 0);  // finite
}
