// The proven-gap skip of the contact phase (PairStore::gap): a pair is left out of the
// narrow phase while a lower bound of its distance, less both grains' motion since, stays
// positive. It must never skip a pair that touches: checked at every step of a dynamic
// scene (falling, colliding, rotating blocky and elongated grains) and through radius
// growth, where shapes grow without moving (World::forget_gaps).
#include <gtest/gtest.h>

#include <string>

#include "grains/contact/contact.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"

using namespace grains;
using namespace grains::dem;

namespace {

std::string scene(const std::string& extra_stage_effects, double initial_scale = 0.8, bool gravity = true) {
  std::string t = testdem::dropped_grains_scene(5, initial_scale);
  t += gravity ? "[[effects]]\ntype = \"gravity\"\n" : "[[effects]]\ntype = \"local_damping\"\n";
  t += "[[stages]]\nstop = { steps = 12000 }\n" + extra_stage_effects;
  return t;
}

// After every step: each pair the contact phase skipped (gap > 0 left) is shown apart by
// a fresh detection, and the world stays finite.
struct GapCheck : Observer {
  long skipped = 0, pairs_seen = 0, violations = 0, steps = 0, touching = 0;
  void stepped(const World& w, const Stage&, int, std::int64_t) override {
    ++steps;
    for (std::size_t k = 0; k < w.pairs().size(); ++k) {
      ++pairs_seen;
      touching += w.pairs().touching[k];
      if (!(w.pairs().gap[k] > 0)) continue;
      ++skipped;
      // A touching result is only an upper bound of the depth (LM may stop at a local
      // minimum of h that is not the shallowest), while any h < 0 proves separation; so
      // a violation is a pair no detector here can show apart: cold, from the pair's
      // cached normal, and GJK alone.
      const std::uint32_t i = w.pairs().i[k], j = w.pairs().j[k];
      const contact::Bound *bi = &w.shapes()[w.particles().shape[i]].bound, *bj = &w.shapes()[w.particles().shape[j]].bound;
      Vec3 warm = w.pairs().normal[k];
      contact::Options gjk;
      gjk.algorithm = contact::Options::Algorithm::GJK;
      if (contact::collide(w.posed(i), w.posed(j), {}, nullptr, bi, bj).touching &&
          contact::collide(w.posed(i), w.posed(j), {}, &warm, bi, bj).touching &&
          contact::collide(w.posed(i), w.posed(j), gjk, nullptr, bi, bj).touching)
        ++violations;
    }
    for (std::size_t k = 0; k < w.particles().size(); ++k)
      if (!w.particles().x[k].allFinite()) ++violations;
  }
};

}  // namespace

TEST(DemGaps, SkippedPairsNeverTouchWhileGrainsFallAndCollide) {
  Scene sc = load_scene_text(scene(""), "gaps.toml", ".");
  GapCheck ck;
  sc.sim.run(&ck);
  EXPECT_EQ(ck.violations, 0);
  EXPECT_EQ(ck.steps, 12000);
  // The skip must actually happen (else this test checks nothing).
  EXPECT_GT(ck.skipped, ck.pairs_seen / 10) << ck.skipped << " of " << ck.pairs_seen;
  EXPECT_GT(ck.touching, 5000) << "pair-steps in contact";
}

TEST(DemGaps, RadiusGrowthVoidsTheGaps) {
  // Grains grow from 0.5 to 1.0 of their size in 0.1 s without gravity, so they move only
  // where they are pushed: gaps proven before the growth would skip pairs that now overlap.
  Scene sc = load_scene_text(scene(R"([[stages.effects]]
type = "radius_expansion"
target_scale = 1.0
duration = 0.1
)", 0.5, false), "gaps.toml", ".");
  GapCheck ck;
  sc.sim.run(&ck);
  EXPECT_EQ(ck.violations, 0);
  EXPECT_GT(ck.skipped, 0);
}
