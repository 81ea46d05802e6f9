// A run's results do not depend on where its grains sit in memory: each pair is computed in
// the roles of its grains' ids, each grain sums its contacts by the other grain's id, and
// the walls' loads and every measurement are exact sums. The spatial sort re-orders the
// grains at every neighbour rebuild here, and never in the other run: the same trajectory,
// loads and energies bit for bit. This is what lets a decomposed run (MPI ranks, each with
// its own share of the grains in its own order) give the single process's results.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "grains/dem/mesh_wall.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"

namespace fs = std::filesystem;
using namespace grains;
using namespace grains::dem;

namespace {

// Every 50 steps: each grain's state by id, the walls' loads, the energies.
struct Record : Observer {
  struct Row {
    std::map<std::int64_t, std::array<Vec3, 3>> grains;  // x, v, omega
    std::vector<Vec3> wall_force;
    std::vector<double> wall_stiffness;
    double kinetic = 0, elastic = 0, coordination = 0;
    Mat3 stress;
  };
  std::vector<Row> rows;
  std::int64_t sorts = 0;
  void stepped(const World& w, const Stage&, int, std::int64_t k) override {
    if (k % 50) return;
    Row r;
    for (std::size_t g = 0; g < w.particles().size(); ++g)
      r.grains[w.particles().id[g]] = {w.particles().x[g], w.particles().v[g], w.particles().omega[g]};
    for (const Wall& W : w.walls()) {
      r.wall_force.push_back(W.force);
      r.wall_stiffness.push_back(W.stiffness_sum);
    }
    r.kinetic = w.kinetic_translational() + w.kinetic_rotational();
    r.elastic = w.elastic_energy();
    r.coordination = w.mean_coordination();
    r.stress = w.contact_stress(1.0);
    rows.push_back(std::move(r));
    sorts = w.stats.sorts;
  }
};

Record run(const fs::path& dir, int sort_every) {
  // The poly-superellipsoids of the carried-contact tests fall onto a facet ramp inside the
  // box, with friction: pairs, plane walls and a mesh wall all carry state.
  write_stl((dir / "ramp.stl").string(), {{Vec3(0, 0, 0.02), Vec3(0.12, 0, 0.05), Vec3(0.12, 0.12, 0.05)},
                                          {Vec3(0, 0, 0.02), Vec3(0.12, 0.12, 0.05), Vec3(0, 0.12, 0.02)}});
  const std::string text = testdem::dropped_grains_scene(9, 1.0) +
                           "[[walls]]\ntype = \"mesh\"\nname = \"ramp\"\nfile = \"ramp.stl\"\n"
                           "[[effects]]\ntype = \"gravity\"\n[[effects]]\ntype = \"local_damping\"\n"
                           "[[stages]]\nstop = { steps = 8000 }\n";
  Scene sc = load_scene_text(text, "order.toml", dir.string(), {"contact.sort_every=" + std::to_string(sort_every)});
  Record r;
  sc.sim.run(&r);
  return r;
}

}  // namespace

TEST(OrderIndependence, SortedAndUnsortedRunsAreBitIdentical) {
  const fs::path d = testdem::scratch_dir("order_independence");
  const Record a = run(d, 0), b = run(d, 1);
  EXPECT_EQ(a.sorts, 0);
  EXPECT_GT(b.sorts, 10);  // the grains changed places many times
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_FALSE(a.rows.empty());
  double ramp_load = 0;
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    const auto &x = a.rows[r], &y = b.rows[r];
    ASSERT_EQ(x.grains, y.grains) << "row " << r;
    ASSERT_EQ(x.wall_force, y.wall_force) << "row " << r;
    ASSERT_EQ(x.wall_stiffness, y.wall_stiffness) << "row " << r;
    ASSERT_EQ(x.kinetic, y.kinetic) << "row " << r;
    ASSERT_EQ(x.elastic, y.elastic) << "row " << r;
    ASSERT_EQ(x.coordination, y.coordination) << "row " << r;
    ASSERT_EQ(x.stress, y.stress) << "row " << r;
    ramp_load = std::max(ramp_load, x.wall_force.back().norm());
  }
  EXPECT_GT(ramp_load, 0);  // the grains reached the ramp
  EXPECT_GT(a.rows.back().coordination, 1.0);
}
