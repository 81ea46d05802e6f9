// target_void_ratio: reduced specimens of the four shape groups (the shipped reduced triaxial
// scenes, made small by overrides: 50 grains, 100 spheres, seeded) consolidated at 100 kPa
// reach requested void ratios within 0.005 by lowering the friction from 0.5; targets
// outside what the friction can give stop the run with the loosest and densest states.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "grains/checkpoint/checkpoint.h"
#include "grains/dem/triaxial.h"
#include "grains/dem/world.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"

namespace grains::dem {
namespace {

std::string scene_of(const std::string& group) {
  return std::string(GRAINS_SOURCE_DIR) + "/data/scenes/triaxial_" + group + "_reduced.toml";
}

// The consolidation stage with the effect's `keys` ("void_ratio = 0.8, ..."); the shear
// stage cut to one step.
std::vector<std::string> overrides(int count, const std::string& keys) {
  return {"particles[0].count = " + std::to_string(count),
          "particles[0].seed = 7",
          "stages[0].effects[0].duration = 0.3",
          "stages[1].effects = [{type = \"triaxial\", mode = \"isotropic\", confining = 1e5}, "
          "{type = \"target_void_ratio\", friction = 0.5, " + keys + "}]",
          "stages[1].stop = {steps = 400000, converged = true, min_steps = 2000, check_every = 500}",
          "stages[2].stop = {steps = 1}",
          "output.progress = false"};
}

struct End : Observer {
  double void_ratio = 0, friction = -1;
  std::array<double, 6> stress{};
  std::string why;
  void stage_ended(const World& w, const Stage&, int index, const std::string& reason) override {
    if (index != 1) return;
    void_ratio = w.void_ratio();
    friction = w.materials.materials[w.materials.find("grain")].friction;
    const auto b = triaxial_box_walls(w);
    for (int k = 0; k < 6; ++k) stress[k] = triaxial_wall_stress(w, b[k]);
    why = reason;
  }
};

struct Case {
  std::string group;
  int count;
  double target;
  std::string keys;  // empty: void_ratio = target
};

class Reaches : public ::testing::TestWithParam<Case> {};

TEST_P(Reaches, TheRequestedVoidRatioAtTheConfiningStress) {
  const Case& c = GetParam();
  const std::string keys = c.keys.empty() ? "void_ratio = " + std::to_string(c.target) : c.keys;
  Scene s = load_scene(scene_of(c.group), overrides(c.count, keys));
  End end;
  s.sim.run(&end);
  EXPECT_EQ(end.why, "until");
  EXPECT_NEAR(end.void_ratio, c.target, 0.005);
  // The friction was lowered from the starting 0.5, and the servo holds 100 kPa.
  EXPECT_LT(end.friction, 0.5);
  for (double sig : end.stress) EXPECT_NEAR(sig / 1e5, 1, 0.01);
}

// Two targets per group inside the range the friction spans for the specimen (0.5 down to
// 0: spheres 1.0 / 0.86 with a collapse from 0.99 to 0.91 in between, ellipsoids
// 0.95 / 0.72, superellipsoids 0.94 / 0.61, poly 0.96 / 0.63). The 100 spheres are
// metastable: with the default steps a friction step may set off a collapse through the
// band (whether it does moves with the last bits of the sums), so their cases take smaller
// steps, as the failure message advises.
INSTANTIATE_TEST_SUITE_P(
    TargetVoidRatio, Reaches,
    ::testing::Values(Case{"spheres", 100, 0.90, "void_ratio = 0.90, factor = 0.9, relax = 0.3"},
                      Case{"ellipsoids", 50, 0.80, ""},
                      Case{"ellipsoids", 50, 0.88, "relative_density = 0.333333333333, e_min = 0.72, e_max = 0.96"},
                      Case{"superellipsoids", 50, 0.70, ""}, Case{"superellipsoids", 50, 0.85, ""},
                      Case{"poly", 50, 0.72, ""}, Case{"poly", 50, 0.85, ""}),
    [](const ::testing::TestParamInfo<Case>& i) {
      return i.param.group + "_" + std::to_string(static_cast<int>(std::lround(i.param.target * 100)));
    });

// Stops the run (as a signal would) at consolidation step `at`, noting the friction then.
struct StopAt : End {
  Simulation* sim = nullptr;
  std::int64_t at = 0;
  double friction_then = -1;
  void stepped(const World& w, const Stage&, int index, std::int64_t stage_step) override {
    if (index != 1 || stage_step != at) return;
    friction_then = w.materials.materials[w.materials.find("grain")].friction;
    sim->stop_requested = true;
  }
};

// A run stopped mid-way through the friction steps and resumed from its checkpoint ends
// where the uninterrupted one does (the lowered friction and the effect's state come back).
TEST(TargetVoidRatio, ResumedFromACheckpointEndsAsTheUninterruptedRun) {
  const std::string scene = scene_of("spheres");
  const auto o = overrides(100, "void_ratio = 0.88, factor = 0.85, relax = 0.4");
  Scene a = load_scene(scene, o);
  End whole;
  a.sim.run(&whole);
  EXPECT_NEAR(whole.void_ratio, 0.88, 0.005);

  Scene b = load_scene(scene, o);
  StopAt stop;
  stop.sim = &b.sim;
  stop.at = 20000;
  b.sim.run(&stop);
  ASSERT_TRUE(b.sim.stop_requested);
  EXPECT_LT(stop.friction_then, 0.5);  // stopped after a friction step
  const std::string path = (testdem::scratch_dir("target_void_ratio", "triaxial") / "checkpoint.bin").string();
  save_checkpoint(path, b.sim, b.hash);
  Scene c = load_scene(scene, o);
  load_checkpoint(path, c.sim, c.hash);
  End resumed;
  c.sim.run(&resumed);
  EXPECT_EQ(resumed.void_ratio, whole.void_ratio);
  EXPECT_EQ(resumed.friction, whole.friction);
  EXPECT_EQ(c.sim.world.step_count, a.sim.world.step_count);
}

std::string failure(const std::string& keys) {
  Scene s = load_scene(scene_of("spheres"), overrides(100, keys));
  try {
    s.sim.run();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TargetVoidRatio, TooLooseStopsAtTheFirstEquilibriumWithItsState) {
  const std::string m = failure("void_ratio = 1.3");
  EXPECT_NE(m.find("void ratio 1.3 +- 0.005 not reached"), std::string::npos) << m;
  EXPECT_NE(m.find("looser than the consolidation at the starting friction 0.5"), std::string::npos) << m;
  EXPECT_NE(m.find("loosest state found e = "), std::string::npos) << m;
  EXPECT_NE(m.find("densest e = "), std::string::npos) << m;
}

TEST(TargetVoidRatio, TooDenseStopsAtTheFrictionlessStateWithTheRangeFound) {
  const std::string m = failure("void_ratio = 0.5");
  EXPECT_NE(m.find("denser than the frictionless consolidation"), std::string::npos) << m;
  EXPECT_NE(m.find("loosest state found e = "), std::string::npos) << m;
  EXPECT_NE(m.find("densest e = "), std::string::npos) << m;
  EXPECT_NE(m.find("at friction 0.5"), std::string::npos) << m;  // the loosest, at the start
}

TEST(TargetVoidRatio, SceneKeysAreChecked) {
  auto bad = [](const std::string& keys) {
    try {
      (void)load_scene(scene_of("spheres"), overrides(20, keys));
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(bad("tolerance = 0.01").find("give void_ratio, or relative_density"), std::string::npos);
  EXPECT_NE(bad("void_ratio = 0.7, relative_density = 0.5").find("one of the two"), std::string::npos);
  EXPECT_NE(bad("relative_density = 0.5, e_min = 0.6").find("e_max"), std::string::npos);
  EXPECT_NE(bad("relative_density = 0.5, e_min = 0.9, e_max = 0.6").find("below e_max"), std::string::npos);
  EXPECT_NE(bad("void_ratio = 0.7, e_min = 0.6").find("only read with relative_density"), std::string::npos);
  EXPECT_NE(bad("void_ratio = 0.7, factor = 1").find("factor"), std::string::npos);
  EXPECT_NE(bad("void_ratio = 0.7, friction = -0.1").find("friction"), std::string::npos);
  EXPECT_NE(bad("void_ratio = 0.7, materials = \"sand\"").find("no material named 'sand'"), std::string::npos);
  EXPECT_NE(bad("void_ratio = 0.7, colour = 1").find("colour"), std::string::npos);
}

}  // namespace
}  // namespace grains::dem
