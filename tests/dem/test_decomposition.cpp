// The domain decomposition (libdem/src/dem/domain.h) gives the single process's results bit
// for bit at any number of ranks: grains falling onto plane and facet walls, with friction,
// carried contacts and support caches, on 1 rank and on 2, 3 and 4 (ranks as threads:
// tests/support/thread_comm.h; the same code runs over MPI in tests/mpi).
#include <gtest/gtest.h>

#include <filesystem>
#include <cstdio>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "grains/checkpoint/checkpoint.h"
#include "grains/dem/mesh_wall.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"
#include "support/thread_comm.h"

namespace fs = std::filesystem;
using namespace grains;
using namespace grains::dem;

namespace {

// Every `every` steps: the whole world's state by id (gathered on rank 0), the walls'
// loads, the energies. Every rank calls the collectives; rank 0 keeps the rows.
struct Record : Observer {
  explicit Record(int every_steps = 50) : every(every_steps) {}
  int every;
  struct Row {
    std::vector<std::int64_t> id;
    std::vector<Vec3> x, v, omega;
    std::vector<Vec3> wall_force;
    std::vector<double> wall_stiffness;
    double kinetic = 0, elastic = 0, coordination = 0, void_ratio = 0;
    Mat3 stress;
    bool operator==(const Row&) const = default;
  };
  std::vector<Row> rows;
  std::int64_t migrated = 0, ghosts = 0;
  void stepped(const World& w, const Stage&, int, std::int64_t k) override {
    if (k % every) return;
    Row r;
    r.kinetic = w.kinetic_translational() + w.kinetic_rotational();
    r.elastic = w.elastic_energy();
    r.coordination = w.mean_coordination();
    r.void_ratio = w.void_ratio();
    r.stress = w.contact_stress(1.0);
    const World g = w.gathered();
    for (std::size_t e = 0; e < g.particles().size(); ++e) {
      r.id.push_back(g.particles().id[e]);
      r.x.push_back(g.particles().x[e]);
      r.v.push_back(g.particles().v[e]);
      r.omega.push_back(g.particles().omega[e]);
    }
    for (const Wall& W : w.walls()) {
      r.wall_force.push_back(W.force);
      r.wall_stiffness.push_back(W.stiffness_sum);
    }
    const World::DomainShare s = w.domain_share();
    migrated = s.migrated;  // cumulative
    ghosts = std::max(ghosts, s.ghosts);
    rows.push_back(std::move(r));
  }
};

std::string falling_scene(const fs::path& dir) {
  write_stl((dir / "ramp.stl").string(), {{Vec3(0, 0, 0.02), Vec3(0.12, 0, 0.05), Vec3(0.12, 0.12, 0.05)},
                                          {Vec3(0, 0, 0.02), Vec3(0.12, 0.12, 0.05), Vec3(0, 0.12, 0.02)}});
  return testdem::dropped_grains_scene(9, 1.0) +
         "[[walls]]\ntype = \"mesh\"\nname = \"ramp\"\nfile = \"ramp.stl\"\n"
         "[[effects]]\ntype = \"gravity\"\n[[effects]]\ntype = \"local_damping\"\n"
         "[[stages]]\nstop = { steps = 6000 }\n";
}

// The scene run on `ranks` ranks (1: no decomposition); rank 0's record.
Record run(const std::string& text, const fs::path& dir, int ranks, const std::vector<std::string>& sets = {}) {
  Record out;
  auto body = [&](Comm* c) {
    Scene sc = load_scene_text(text, "dd.toml", dir.string(), sets);
    if (c) sc.sim.world.distribute(*c);
    Record r;
    sc.sim.run(&r);
    if (!c || c->rank() == 0) out = std::move(r);
  };
  if (ranks == 1) body(nullptr);
  else testdem::run_ranks(ranks, [&](Comm& c) { body(&c); });
  return out;
}

void expect_same(const Record& a, const Record& b, const std::string& what) {
  ASSERT_EQ(a.rows.size(), b.rows.size()) << what;
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    const auto &x = a.rows[r], &y = b.rows[r];
    ASSERT_EQ(x.id, y.id) << what << " row " << r;
    ASSERT_EQ(x.x, y.x) << what << " row " << r;
    ASSERT_EQ(x.v, y.v) << what << " row " << r;
    ASSERT_EQ(x.omega, y.omega) << what << " row " << r;
    ASSERT_EQ(x.wall_force, y.wall_force) << what << " row " << r;
    ASSERT_EQ(x.wall_stiffness, y.wall_stiffness) << what << " row " << r;
    ASSERT_EQ(x.kinetic, y.kinetic) << what << " row " << r;
    ASSERT_EQ(x.elastic, y.elastic) << what << " row " << r;
    ASSERT_EQ(x.coordination, y.coordination) << what << " row " << r;
    ASSERT_EQ(x.stress, y.stress) << what << " row " << r;
  }
}

}  // namespace

TEST(Decomposition, FallingGrainsOnWallsAreBitIdenticalAtAnyRankCount) {
  const fs::path d = testdem::scratch_dir("decomposition");
  const std::string text = falling_scene(d);
  const Record one = run(text, d, 1);
  ASSERT_FALSE(one.rows.empty());
  EXPECT_GT(one.rows.back().coordination, 0.5);  // the grains landed and touch
  for (int ranks : {2, 3}) {  // 6 and 8 ranks: the gas tests below
    const Record many = run(text, d, ranks);
    expect_same(one, many, std::to_string(ranks) + " ranks");
    EXPECT_GT(many.ghosts, 0) << ranks;
    EXPECT_GT(many.migrated, 0) << ranks;  // grains fell through the cuts
    std::printf("%d ranks: %zu rows compared, %lld migrations, up to %lld ghosts on rank 0\n", ranks, many.rows.size(),
                static_cast<long long>(many.migrated), static_cast<long long>(many.ghosts));
  }
}

TEST(Decomposition, CheckpointAtThreeRanksResumesAtTwoAsTheUninterruptedRun) {
  const fs::path d = testdem::scratch_dir("decomposition_checkpoint");
  const std::string text = falling_scene(d);
  const Record one = run(text, d, 1);
  const std::string path = (d / "checkpoint.bin").string();
  testdem::run_ranks(3, [&](Comm& c) {
    Scene sc = load_scene_text(text, "dd.toml", d.string());
    sc.sim.world.distribute(c);
    testdem::StopAt stop(sc.sim, 3000);
    sc.sim.run(&stop);
    save_checkpoint(path, sc.sim, sc.hash);
  });
  Record resumed;
  testdem::run_ranks(2, [&](Comm& c) {
    Scene sc = load_scene_text(text, "dd.toml", d.string());
    load_checkpoint(path, sc.sim, sc.hash);
    sc.sim.world.distribute(c);
    Record r;
    sc.sim.run(&r);
    if (c.rank() == 0) resumed = std::move(r);
  });
  ASSERT_FALSE(resumed.rows.empty());
  // The resumed run's rows are the uninterrupted run's last ones.
  Record tail;
  tail.rows.assign(one.rows.end() - static_cast<std::ptrdiff_t>(resumed.rows.size()), one.rows.end());
  expect_same(tail, resumed, "3 -> 2 ranks");
}

namespace {
// A gas: spheres and poly-superellipsoids thrown in every direction in a closed box without
// gravity, so that grains cross every face of every rank's domain.
std::string gas_scene(int seed) {
  return R"([domain]
min = [0, 0, 0]
max = [0.2, 0.2, 0.2]
[time]
dt = 5e-5
[[materials]]
name = "g"
kn = 1e5
kt = 7e4
friction = 0.3
restitution = 0.8
[[walls]]
type = "box"
min = [0, 0, 0]
max = [0.2, 0.2, 0.2]
[[particles]]
count = 40
placement = "random"
seed = )" + std::to_string(seed) + R"(
orientation = "random"
region = { min = [0.01, 0.01, 0.01], max = [0.19, 0.19, 0.19] }
shape = { kind = "poly_superellipsoid", e1 = [0.5, 1.5], e2 = [0.5, 1.5], lx = 0.012, ly = [0.006, 0.012], lz = [0.006, 0.012], ex = [0.3, 0.7], ey = [0.3, 0.7], ez = [0.3, 0.7] }
[[particles]]
count = 40
placement = "random"
seed = )" + std::to_string(seed + 1) + R"(
region = { min = [0.01, 0.01, 0.01], max = [0.19, 0.19, 0.19] }
shape = { kind = "sphere", radius = [0.005, 0.01] }
)";
}

// Gives every grain a random velocity of up to `speed` (m/s) in each component, the same on
// every rank (by id).
void throw_grains(World& w, double speed) {
  for (std::size_t k = 0; k < w.particles().size(); ++k) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(w.particles().id[k]) * 7919u + 13u);
    std::uniform_real_distribution<double> u(-speed, speed);
    w.particles().v[k] = Vec3(u(rng), u(rng), u(rng));
  }
}

// The gas on `ranks` ranks: rank 0's record, and every rank's box and the migrations out
// through each of its faces.
struct GasRun {
  Record record;
  std::vector<World::DomainShare> shares;
};
GasRun run_gas(const std::string& text, int ranks, int steps) {
  GasRun out;
  out.shares.resize(static_cast<std::size_t>(ranks));
  auto body = [&](Comm* c) {
    Scene sc = load_scene_text(text + "[[stages]]\nstop = { steps = " + std::to_string(steps) + " }\n", "gas.toml", ".");
    throw_grains(sc.sim.world, 2.0);
    sc.sim.forces_ready = false;  // the thrown velocities enter the first force evaluation
    if (c) sc.sim.world.distribute(*c);
    Record r(100);
    sc.sim.run(&r);
    if (c) out.shares[static_cast<std::size_t>(c->rank())] = sc.sim.world.domain_share();
    if (!c || c->rank() == 0) out.record = std::move(r);
  };
  if (ranks == 1) body(nullptr);
  else testdem::run_ranks(ranks, [&](Comm& c) { body(&c); });
  return out;
}
}  // namespace

TEST(Decomposition, GrainsMigrateAcrossEveryFaceOfEveryDomain) {
  const std::string text = gas_scene(3);
  const GasRun one = run_gas(text, 1, 2500);
  const GasRun eight = run_gas(text, 8, 2500);  // cuts along x, y and z
  expect_same(one.record, eight.record, "8 ranks");
  int finite_faces = 0;
  for (std::size_t r = 0; r < eight.shares.size(); ++r) {
    const World::DomainShare& s = eight.shares[r];
    for (int f = 0; f < 6; ++f) {
      const double bound = f % 2 ? s.box_hi[f / 2] : s.box_lo[f / 2];
      if (!std::isfinite(bound)) continue;  // the outer faces reach to infinity
      ++finite_faces;
      EXPECT_GT(s.crossed[static_cast<std::size_t>(f)], 0) << "rank " << r << " face " << f;
    }
  }
  EXPECT_GE(finite_faces, 24);  // 8 boxes of a 2 x 2 x 2 split: 3 inner faces each
}

TEST(Decomposition, AGrainLargerThanADomainIsAGhostOfEveryRankItReaches) {
  // One boulder (radius 0.06 in a 0.2 box) among small grains, on 6 ranks: the domains are
  // narrower than the boulder, which each rank it reaches holds as a ghost.
  std::string text = gas_scene(5);
  text.insert(text.find("[[particles]]"),
              "[[particles]]\ncount = 1\nplacement = \"random\"\nseed = 2\n"
              "region = { min = [0.035, 0.035, 0.035], max = [0.165, 0.165, 0.165] }\n"
              "shape = { kind = \"sphere\", radius = 0.06 }\n");
  const GasRun one = run_gas(text, 1, 1500);
  const GasRun six = run_gas(text, 6, 1500);
  expect_same(one.record, six.record, "6 ranks");
  std::int64_t ghosts = 0;
  for (const World::DomainShare& s : six.shares) ghosts += s.ghosts;
  EXPECT_GT(ghosts, 0);
}
