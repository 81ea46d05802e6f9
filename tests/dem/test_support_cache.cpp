// The pairs' and plane walls' support caches in the DEM (PairStore::cache,
// PlaneContacts::cache; contact reuse_tol): saved in
// checkpoints (a resumed run stays bit-identical), carried through neighbour rebuilds and
// spatial sorts, and voided when the shapes change size (radius expansion), where a cached
// point of the smaller shape would give the wrong depth.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "grains/contact/contact.h"
#include "grains/checkpoint/checkpoint.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"

using namespace grains;
using namespace grains::dem;
using testdem::scratch_dir;

namespace {

// The dropped grains falling, colliding and settling (testdem::settling_grains_scene).
std::string scene(const std::string& stage) { return testdem::settling_grains_scene(stage); }

// After every step, every touching pair's depth against the exact depth along the same
// normal (the support planes' overlap along it, from exact support points): what the reuse
// changed, apart from the detector's own spread (a re-solve may stop at another normal). A
// reused point may move it by reuse_tol x depth; a stale cache (a shape that grew since) by
// the growth itself, many times the depth. Without reuse it is rounding.
struct DepthCheck : Observer {
  double tol = 0;
  long checked = 0, bad = 0, wall_checked = 0, wall_bad = 0;
  double worst = 0, wall_worst = 0;  // largest |d - d_exact| / d
  void stepped(const World& w, const Stage&, int, std::int64_t) override {
    // Plane walls (PlaneContacts::cache): the depth used against the exact support's.
    const std::size_t n = w.particles().size();
    for (std::size_t wi = 0; wi < w.walls().size(); ++wi) {
      const Wall& W = w.wall(wi);
      if (W.kind != Wall::Kind::Plane) continue;
      for (std::size_t k = 0; k < n; ++k) {
        if (!w.plane_contacts().touching[wi * n + k]) continue;
        const PosedShape a = w.posed(k);
        const double h = contact::collide_plane(a, W.point, W.normal).depth;
        const double e = std::abs(w.plane_contact_depth(wi, k) - h);
        ++wall_checked;
        wall_worst = std::max(wall_worst, e / h);
        if (!(e <= tol * h + 1e-12 * a.shape->max_radius())) ++wall_bad;
      }
    }
    for (std::size_t k = 0; k < w.pairs().size(); ++k) {
      if (!w.pairs().touching[k]) continue;
      const PosedShape a = w.posed(w.pairs().i[k]), b = w.posed(w.pairs().j[k]);
      const Vec3& c = w.pairs().normal[k];
      const double h = contact::support_overlap(a, b, c);
      const double d = w.pairs().depth[k];
      const double size = a.shape->max_radius() + b.shape->max_radius();
      ++checked;
      const double e = std::abs(d - h);
      worst = std::max(worst, e / d);
      if (!(e <= tol * d + 1e-12 * size)) ++bad;
    }
  }
};

// Runs the scene with a DepthCheck after every step: the caches were used, many touching
// depths were checked, none moved by more than reuse_tol x depth.
void expect_depths_within_tolerance(Scene& sc) {
  DepthCheck ck;
  ck.tol = sc.sim.world.opt.detector.reuse_tol;
  sc.sim.run(&ck);
  EXPECT_GT(sc.sim.world.stats.total_reused, 1000);
  EXPECT_GT(ck.checked, 1000);
  EXPECT_EQ(ck.bad, 0) << "worst relative depth error " << ck.worst;
  EXPECT_GT(ck.wall_checked, 1000);
  EXPECT_EQ(ck.wall_bad, 0) << "worst relative wall depth error " << ck.wall_worst;
}

}  // namespace

TEST(DemSupportCache, ResumeIsBitIdenticalWithReusedSupports) {
  const auto dir = scratch_dir("support_cache", "dem");
  const std::string text = scene("[[stages]]\nstop = { steps = 7000 }\n");
  Scene straight = load_scene_text(text, "t.toml");
  straight.sim.run();
  Scene first = load_scene_text(text, "t.toml");
  testdem::StopAt stop(first.sim, 5000);
  first.sim.run(&stop);
  // The checkpoint must hold live caches, or this proves nothing.
  ASSERT_EQ(first.sim.world.pairs().cache.size(), first.sim.world.pairs().size());
  ASSERT_GT(first.sim.world.stats.total_reused, 1000);
  ASSERT_FALSE(first.sim.world.plane_contacts().cache.empty());
  const std::string path = (dir / "c.bin").string();
  save_checkpoint(path, first.sim, first.hash);
  Scene second = load_scene_text(text, "t.toml");
  load_checkpoint(path, second.sim, second.hash);
  second.sim.run();
  testdem::expect_same_state(straight.sim.world, second.sim.world);
  EXPECT_EQ(straight.sim.world.stats.total_reused, second.sim.world.stats.total_reused);
}

TEST(DemSupportCache, ReuseOffKeepsNoCaches) {
  Scene sc = load_scene_text(scene("[[stages]]\nstop = { steps = 10 }\n"), "t.toml", ".", {"contact.reuse_tol=0"});
  sc.sim.run();
  EXPECT_TRUE(sc.sim.world.pairs().cache.empty());
  EXPECT_TRUE(sc.sim.world.plane_contacts().cache.empty());
  EXPECT_EQ(sc.sim.world.stats.total_reused, 0);
}

TEST(DemSupportCache, DepthsStayExactWhileGrainsSettle) {
  Scene sc = load_scene_text(scene("[[stages]]\nstop = { steps = 5000 }\n"), "t.toml");
  expect_depths_within_tolerance(sc);
}

TEST(DemSupportCache, RadiusGrowthVoidsTheCaches) {
  // The grains settle (caches fill and are reused), then grow by 10 % in 0.05 s: a cached
  // support point of the smaller shape would be off by the growth since, far more than
  // the depth. The check runs through both stages.
  Scene sc = load_scene_text(scene(testdem::settle_then_rescale_stages(4000, 1.1)), "t.toml");
  expect_depths_within_tolerance(sc);
}
