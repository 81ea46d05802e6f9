// Carried contacts (WorldOptions::carry_steps, [contact] carry_steps): between exact solves a
// touching non-spherical pair keeps its normal and takes its depth from its last surface
// points moved with the grains. On by default (carry_steps 8); off, nothing is kept; on, the carried
// points stay on the grains (their depth along the normal is never more than the support
// planes' overlap there), what the carry was off by is measured, and a resumed run stays
// bit-identical (the carried state is in the checkpoint) and keeps the carry it ran with,
// and a resize drops the carried points.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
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

// After every step, every touching pair's depth against the support planes' overlap along
// its normal (exact support points). A carried depth comes from two points of the grains'
// surfaces, so along any direction it is at most that overlap (up to rounding); how far
// below it lies is what the carry changed.
struct CarriedDepthCheck : Observer {
  long checked = 0, above = 0;
  double worst_above = 0;  // relative to the depth
  double worst_below = 0;  // relative to the pair's size (sum of largest radii)
  void stepped(const World& w, const Stage&, int, std::int64_t) override {
    for (std::size_t k = 0; k < w.pairs().size(); ++k) {
      if (!w.pairs().touching[k]) continue;
      const PosedShape a = w.posed(w.pairs().i[k]), b = w.posed(w.pairs().j[k]);
      const double h = contact::support_overlap(a, b, w.pairs().normal[k]);
      const double d = w.pairs().depth[k];
      const double size = a.shape->max_radius() + b.shape->max_radius();
      ++checked;
      // A contact solved this step (its stretch just began: left == stretch - 1) has the
      // detector's depth, which may pass the support overlap by the solver's rounding; one
      // taken from carried points may not pass it beyond the points' own rounding.
      const bool solved = w.pairs().carry.empty() || w.pairs().carry[k].left == w.pairs().carry[k].stretch - 1;
      const double slack = 1e-12 * size + (solved ? 1e-9 * h : 0.0);
      if (d > h + slack) ++above, worst_above = std::max(worst_above, (d - h) / h);
      worst_below = std::max(worst_below, (h - d) / size);
    }
  }
};

}  // namespace

TEST(DemCarry, OnByDefault) {
  Scene sc = load_scene_text(scene("[[stages]]\nstop = { steps = 8000 }\n"), "t.toml");
  EXPECT_EQ(sc.sim.world.opt.carry_steps, 8);
  EXPECT_EQ(sc.sim.world.opt.carry_tol, 1e-4);
  sc.sim.run();
  EXPECT_GT(sc.sim.world.carry.carried, 0);
}

TEST(DemCarry, OffKeepsNothing) {
  Scene sc = load_scene_text(scene("[[stages]]\nstop = { steps = 200 }\n"), "t.toml", ".", {"contact.carry_steps=1"});
  EXPECT_EQ(sc.sim.world.opt.carry_steps, 1);
  sc.sim.run();
  EXPECT_TRUE(sc.sim.world.pairs().carry.empty());
  EXPECT_EQ(sc.sim.world.carry.carried + sc.sim.world.carry.checks, 0);
}

namespace {
struct CarryRun {
  CarryStats stats;
  CarriedDepthCheck depth;
  std::int64_t touching = 0;
};
// The grains' fall, collisions and settling (0.75 s) with carried contacts.
CarryRun run_carried(const std::string& tol) {
  Scene sc = load_scene_text(scene("[[stages]]\nstop = { steps = 15000 }\n"), "t.toml", ".",
                             {"contact.carry_steps=8", "contact.carry_tol=" + tol});
  CarryRun r;
  sc.sim.run(&r.depth);
  r.stats = sc.sim.world.carry;
  r.touching = sc.sim.world.stats.total_touching;
  return r;
}
}  // namespace

TEST(DemCarry, CarriedPointsStayOnTheGrainsAndTheToleranceHolds) {
  const CarryRun r = run_carried("1e-4");
  const CarryStats& c = r.stats;
  // The carry was used (41 % of the touching contact-steps of falling and landing grains) ...
  EXPECT_GT(c.carried, r.touching / 4);
  EXPECT_GT(c.checks, 1000);
  EXPECT_GT(r.depth.checked, 4000);
  // ... its depths are those of points on the grains ...
  EXPECT_EQ(r.depth.above, 0) << "worst " << r.depth.worst_above;
  // ... and the stretches follow the tolerance: few carried stretches end beyond it (2.5 %:
  // the first after a sudden change, a collision; each cuts its pair's stretch), and the
  // worst of those stays near it (normals within 7e-4 rad).
  EXPECT_LT(c.over, c.checks / 20) << c.over << " of " << c.checks;
  EXPECT_LT(c.max_angle, 1e-2);
  // The worst depth error as a length, against the checked contacts' mean depth (what
  // `grains run` prints beside the relative one, which a barely touching pair inflates):
  // here 0.054 against 0.015 relative, the worst being a deep contact of a landing grain.
  ASSERT_GT(c.depth_sum, 0);
  const double of_mean = c.depth_error_of_mean_depth();
  std::printf("worst relative depth error %.3g, worst error / mean depth %.3g\n", c.max_depth_error, of_mean);
  EXPECT_GT(c.max_depth_abs_error, 0);
  EXPECT_LT(of_mean, 0.1);
}

TEST(DemCarry, ALooserToleranceCarriesMoreAndErrsMore) {
  // The control is what keeps the error down: with carry_tol 0.5 the stretches grow to 8
  // almost regardless (a fixed carry), and through the grains' landing (~2 m/s, dt 5e-5) the
  // carried normals and depths drift far more than with 1e-4 (normals 0.064 against 6.8e-4
  // rad, carried points 1.4e-2 against 1.1e-6 of the pair's size inside the overlap).
  const CarryRun tight = run_carried("1e-4"), loose = run_carried("0.5");
  EXPECT_GT(loose.stats.carried, tight.stats.carried);
  EXPECT_GT(loose.stats.max_angle, 10 * tight.stats.max_angle);
  EXPECT_GT(loose.depth.worst_below, 10 * tight.depth.worst_below);
}

TEST(DemCarry, ResumeIsBitIdentical) {
  const auto dir = scratch_dir("carry", "dem");
  const std::string text = scene("[[stages]]\nstop = { steps = 14000 }\n");
  const std::vector<std::string> set{"contact.carry_steps=8"};
  Scene straight = load_scene_text(text, "t.toml", ".", set);
  straight.sim.run();
  Scene first = load_scene_text(text, "t.toml", ".", set);
  testdem::StopAt stop(first.sim, 12003);
  first.sim.run(&stop);
  const PairStore& ps = first.sim.world.pairs();
  ASSERT_EQ(ps.carry.size(), ps.size());
  long live = 0;
  for (std::size_t k = 0; k < ps.size(); ++k) live += ps.touching[k] && ps.carry[k].left > 0;
  ASSERT_GT(live, 10);  // the checkpoint must hold carried stretches, or this proves nothing
  const std::string path = (dir / "c.bin").string();
  save_checkpoint(path, first.sim, first.hash);
  Scene second = load_scene_text(text, "t.toml", ".", set);
  load_checkpoint(path, second.sim, second.hash);
  second.sim.run();
  testdem::expect_same_state(straight.sim.world, second.sim.world);
}

TEST(DemCarry, AResumedRunKeepsTheCarryItRanWith) {
  // A build whose default changed since a run began (played here by setting the resuming
  // world's option by hand, as a new default would): the same scene text, so the checkpoint's
  // record (version 9) decides, and the run goes on as it ran -- bit-identically -- with a
  // note naming the option. Without a scene hash (a deliberate change) the scene's stands.
  const auto dir = scratch_dir("carry_default", "dem");
  const std::string text = scene("[[stages]]\nstop = { steps = 14000 }\n");
  for (const int ran : {1, 8}) {
    const int other = ran == 1 ? 8 : 1;
    const std::vector<std::string> set{"contact.carry_steps=" + std::to_string(ran)};
    Scene straight = load_scene_text(text, "t.toml", ".", set);
    straight.sim.run();
    Scene first = load_scene_text(text, "t.toml", ".", set);
    testdem::StopAt stop(first.sim, 12003);
    first.sim.run(&stop);
    const std::string path = (dir / (ran == 1 ? "c1.bin" : "c8.bin")).string();
    save_checkpoint(path, first.sim, first.hash);
    Scene second = load_scene_text(text, "t.toml", ".", set);
    second.sim.world.opt.carry_steps = other;
    std::vector<std::string> notes;
    load_checkpoint(path, second.sim, second.hash, nullptr, &notes);
    EXPECT_EQ(second.sim.world.opt.carry_steps, ran);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_NE(notes[0].find("carry_steps = " + std::to_string(ran)), std::string::npos) << notes[0];
    EXPECT_NE(notes[0].find(path), std::string::npos) << notes[0];
    EXPECT_EQ(second.sim.world.pairs().carry.empty(), ran == 1);
    second.sim.run();
    testdem::expect_same_state(straight.sim.world, second.sim.world);
    // Unchanged options give no note.
    Scene third = load_scene_text(text, "t.toml", ".", set);
    notes.clear();
    load_checkpoint(path, third.sim, third.hash, nullptr, &notes);
    EXPECT_TRUE(notes.empty());
    Scene fourth = load_scene_text(text, "t.toml", ".", set);
    fourth.sim.world.opt.carry_steps = other;
    load_checkpoint(path, fourth.sim, 0);
    EXPECT_EQ(fourth.sim.world.opt.carry_steps, other);
    // Asked for (grains run --numerics scene): the scene's value from here on, noted, and
    // the carried state follows it (none kept when it turns the carry off, fresh when on).
    Scene fifth = load_scene_text(text, "t.toml", ".", set);
    fifth.sim.world.opt.carry_steps = other;
    notes.clear();
    load_checkpoint(path, fifth.sim, fifth.hash, nullptr, &notes, ResumeNumerics::Scene);
    EXPECT_EQ(fifth.sim.world.opt.carry_steps, other);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_NE(notes[0].find("carry_steps = " + std::to_string(other) + " from the scene"), std::string::npos) << notes[0];
    EXPECT_EQ(fifth.sim.world.pairs().carry.empty(), other == 1);
    fifth.sim.run();
    EXPECT_EQ(fifth.sim.world.carry.carried > 0, other > 1);
  }
}

TEST(DemCarry, ShrinkingGrainsDropTheirCarriedPoints) {
  // The grains settle with carried contacts, then shrink by 5 % in 0.05 s: a carried point
  // of the larger shape lies outside the shrunken one, its depth above the support planes'
  // overlap. Every resize drops the carried points (World::shapes_rescaled).
  Scene sc = load_scene_text(scene(testdem::settle_then_rescale_stages(12000, 0.95)), "t.toml", ".",
                             {"contact.carry_steps=8"});
  CarriedDepthCheck ck;
  sc.sim.run(&ck);
  EXPECT_GT(sc.sim.world.carry.carried, 10000);
  EXPECT_GT(ck.checked, 10000);
  EXPECT_EQ(ck.above, 0) << "worst " << ck.worst_above;
}

namespace {
// The checkpoint at `path` with the first `from` in its bytes replaced by `to` (the same
// length, so every other field keeps its place), written to `out`.
void patch_checkpoint(const std::string& path, const std::string& from, const std::string& to, const std::string& out) {
  ASSERT_EQ(from.size(), to.size());
  std::string bytes = testdem::slurp(path);
  const auto at = bytes.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  bytes.replace(at, from.size(), to);
  std::ofstream(out + ".v10", std::ios::binary) << bytes;  // the checksum refuses this one
  // The same bytes as a version-9 file (the v10 layout less its trailing checksum), so the
  // record's own checks are reached.
  bytes.resize(bytes.size() - 8);
  const std::uint32_t nine = 9;
  std::memcpy(bytes.data() + 8, &nine, sizeof nine);
  std::ofstream(out, std::ios::binary) << bytes;
}

// The error load_checkpoint throws for the checkpoint at `path`, or "" when none.
std::string load_error(const std::string& text, const std::string& path) {
  Scene sc = load_scene_text(text, "t.toml");
  try {
    load_checkpoint(path, sc.sim, sc.hash);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(DemCarry, ACorruptOptionRecordIsRefusedByName) {
  // The v9 record of the run's numerical options, damaged in three ways: a value that is no
  // number, a name this build does not know, a value the options refuse. Each is a named
  // error (the file, the line or the option), never a run going on with a guessed option.
  const auto dir = scratch_dir("carry_record", "dem");
  const std::string text = scene("[[stages]]\nstop = { steps = 400 }\n");
  Scene first = load_scene_text(text, "t.toml");
  testdem::StopAt stop(first.sim, 200);
  first.sim.run(&stop);
  const std::string good = (dir / "good.bin").string();
  save_checkpoint(good, first.sim, first.hash);
  EXPECT_EQ(load_error(text, good), "");
  const std::string bad = (dir / "bad.bin").string();

  patch_checkpoint(good, "carry_steps=8\n", "carry_steps=x\n", bad);
  EXPECT_NE(load_error(text, bad + ".v10").find("checksum does not match"), std::string::npos);
  std::string e = load_error(text, bad);
  EXPECT_NE(e.find(bad), std::string::npos) << e;
  EXPECT_NE(e.find("'carry_steps=x'"), std::string::npos) << e;

  patch_checkpoint(good, "carry_tol=", "carry_toX=", bad);
  e = load_error(text, bad);
  EXPECT_NE(e.find(bad), std::string::npos) << e;
  EXPECT_NE(e.find("'carry_toX="), std::string::npos) << e;

  patch_checkpoint(good, "carry_steps=8\n", "carry_steps=0\n", bad);
  e = load_error(text, bad);
  EXPECT_NE(e.find(bad), std::string::npos) << e;
  EXPECT_NE(e.find("numerical options are invalid"), std::string::npos) << e;
  EXPECT_NE(e.find("carry_steps"), std::string::npos) << e;
}

TEST(DemCarry, ASphereOnlyRunTakesTheGeneralPathsOptionsUnnoted) {
  // Spheres never take the general contact path: the carry and the detector's options change
  // nothing there, so a changed default of theirs is taken from the run without a note (it
  // used to print one on every resume of a pre-v9 sphere checkpoint); the spatial sort's
  // period, which acts on spheres too, is still noted.
  const auto dir = scratch_dir("carry_spheres", "dem");
  const std::string text = testdem::dropped_grains_scene(3, 1.0, "{ kind = \"sphere\", radius = 0.01 }") +
                           "[[effects]]\ntype = \"gravity\"\n[[stages]]\nstop = { steps = 300 }\n";
  Scene first = load_scene_text(text, "t.toml");
  testdem::StopAt stop(first.sim, 100);
  first.sim.run(&stop);
  const std::string path = (dir / "s.bin").string();
  save_checkpoint(path, first.sim, first.hash);
  Scene second = load_scene_text(text, "t.toml");
  second.sim.world.opt.carry_steps = 1;
  second.sim.world.opt.detector.eps_l *= 2;
  second.sim.world.opt.sort_every += 1;
  std::vector<std::string> notes;
  load_checkpoint(path, second.sim, second.hash, nullptr, &notes);
  EXPECT_EQ(second.sim.world.opt.carry_steps, first.sim.world.opt.carry_steps);
  EXPECT_EQ(second.sim.world.opt.detector.eps_l, first.sim.world.opt.detector.eps_l);
  EXPECT_EQ(second.sim.world.opt.sort_every, first.sim.world.opt.sort_every);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("sort_every"), std::string::npos) << notes[0];
}
