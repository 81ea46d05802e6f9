// Scene files: errors name the file, line and key before anything runs; the shipped scenes
// parse; `stop` conditions and stage material overrides work. The effect registry: every
// built-in effect registers its scene key from its own file (and survives linking), the
// reader builds each by its key, and an effect's option errors come from its one check(),
// reported at the key's line.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>

#include <filesystem>
#include <fstream>

#include "grains/dem/effects.h"
#include "grains/dem/triaxial.h"
#include "grains/scene/scene.h"

using namespace grains::dem;

namespace {
const char* kBase = R"([domain]
min = [0, 0, 0]
max = [1, 1, 1]
[time]
dt = 1e-5
[[materials]]
name = "g"
kn = 1e5
[[particles]]
count = 10
shape = { kind = "sphere", radius = 0.05 }
[[stages]]
stop = { steps = 10 }
)";

std::string error_of(const std::string& text) {
  try {
    load_scene_text(text, "scene.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(DemScene, MinimalSceneLoadsAndRuns) {
  Scene s = load_scene_text(kBase, "scene.toml");
  EXPECT_EQ(s.sim.world.particles().size(), 10u);
  s.sim.run();
  EXPECT_EQ(s.sim.world.step_count, 10);
}

TEST(DemScene, UnknownKeyNamesFileLineAndKey) {
  const std::string e = error_of(std::string(kBase) + "[output]\ncsv_evry = 3\n");
  EXPECT_NE(e.find("scene.toml:15"), std::string::npos) << e;
  EXPECT_NE(e.find("output.csv_evry"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(DemScene, WrongTypeNamesTheKey) {
  std::string t = kBase;
  t.replace(t.find("kn = 1e5"), 8, "kn = \"stiff\"");
  const std::string e = error_of(t);
  EXPECT_NE(e.find("scene.toml:8"), std::string::npos) << e;
  EXPECT_NE(e.find("materials[0].kn"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
}

TEST(DemScene, ImpossibleValuesAreRefused) {
  std::string t = kBase;
  t.replace(t.find("kn = 1e5"), 8, "kn = -4");
  EXPECT_NE(error_of(t).find("must be > 0"), std::string::npos);
  t = kBase;
  t.replace(t.find("radius = 0.05"), 13, "radius = [0.1, 0.05]");
  EXPECT_NE(error_of(t).find("min > max"), std::string::npos) << error_of(t);
  // Too many particles for the region without overlap.
  t = kBase;
  t.replace(t.find("count = 10"), 10, "count = 100000");
  EXPECT_NE(error_of(t).find("could not place"), std::string::npos);
  // A contact tolerance out of range names its key (and line), before anything runs.
  const std::string e = error_of(std::string(kBase) + "[contact]\neps_t = 2\n");
  EXPECT_NE(e.find("contact.eps_t"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 1)"), std::string::npos) << e;
  const std::string base(kBase);
  const std::string line = ":" + std::to_string(std::count(base.begin(), base.end(), '\n') + 2) + ":";
  for (const char* v : {"1", "-1e-4"}) {
    const std::string r = error_of(base + "[contact]\nreuse_tol = " + v + "\n");
    EXPECT_NE(r.find("contact.reuse_tol"), std::string::npos) << r;
    EXPECT_NE(r.find(line), std::string::npos) << "names line " << line << ": " << r;
  }
  for (const char* v : {"carry_steps = 0", "carry_steps = 1001", "carry_steps = 2.5", "carry_tol = 0", "carry_tol = 1"}) {
    const std::string r = error_of(base + "[contact]\n" + v + "\n");
    const std::string key = std::string("contact.") + std::string(v).substr(0, std::string(v).find(' '));
    EXPECT_NE(r.find(key), std::string::npos) << r;
    EXPECT_NE(r.find(line), std::string::npos) << "names line " << line << ": " << r;
  }
}

// Issue 23's classes in the scene reader: absurd counts are refused before anything is
// allocated, naming the key the scene set; generated shapes outside the supported range and
// regions outside the domain are refused instead of running into garbage.
TEST(DemScene, CountsShapesAndRegionsAreCheckedBeforeBuilding) {
  const auto replaced = [](const std::string& from, const std::string& to) {
    std::string t = kBase;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  const auto t0 = std::chrono::steady_clock::now();
  std::string e = error_of(replaced("count = 10", "count = 100000000"));
  EXPECT_NE(e.find("particles[0].count"), std::string::npos) << e;
  EXPECT_NE(e.find("1e+08"), std::string::npos) << e;
  // A volume fraction of a huge region: estimated from the first shapes, named as set.
  const std::string huge = "region = { min = [0, 0, 0], max = [1, 1, 1] }\nshape = { kind = \"sphere\", radius = 0.0005 }";
  e = error_of(replaced("count = 10\nshape = { kind = \"sphere\", radius = 0.05 }", "volume_fraction = 0.5\n" + huge));
  EXPECT_NE(e.find("particles[0].volume_fraction"), std::string::npos) << e;
  e = error_of(replaced("count = 10\nshape = { kind = \"sphere\", radius = 0.05 }", "void_ratio = 1.0\n" + huge));
  EXPECT_NE(e.find("particles[0].void_ratio"), std::string::npos) << e;
  EXPECT_EQ(e.find("volume_fraction"), std::string::npos) << e;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  // Shapes outside the supported range (docs/shape.md).
  for (const char* r : {"radius = 1e300", "radius = 1e-300"}) {
    e = error_of(replaced("radius = 0.05", r));
    EXPECT_NE(e.find("particles[0].shape"), std::string::npos) << r << ": " << e;
    EXPECT_NE(e.find("supported range"), std::string::npos) << r << ": " << e;
  }
  // A density whose masses would overflow.
  e = error_of(replaced("kn = 1e5", "kn = 1e5\ndensity = 1e300"));
  EXPECT_NE(e.find("materials[0].density"), std::string::npos) << e;
  EXPECT_NE(e.find("supported range"), std::string::npos) << e;
  // A region outside the domain.
  e = error_of(replaced("count = 10", "count = 10\nregion = { min = [0.5, 0.5, 0.5], max = [1.5, 1.5, 1.5] }"));
  EXPECT_NE(e.find("particles[0].region"), std::string::npos) << e;
  EXPECT_NE(e.find("not inside the domain"), std::string::npos) << e;
}

TEST(DemScene, MissingFilesAndSectionsAreNamed) {
  std::string t = kBase;
  const std::string shape = "shape = { kind = \"sphere\", radius = 0.05 }";
  t.replace(t.find(shape), shape.size(), "library = \"no/such.json\"");
  const std::string e = error_of(t);
  EXPECT_NE(e.find("particles[0].library"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
  EXPECT_NE(error_of("[time]\ndt = 1\n").find("domain"), std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "[[effects]]\ntype = \"gravty\"\n").find("\"gravty\" is not one of"), std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "[[effects]]\ntype = \"servo_walls\"\nwalls = \"box\"\nstress = 1e4\n").find("no wall named"),
            std::string::npos);
  EXPECT_NE(error_of("[domain\n").find("scene.toml:1"), std::string::npos) << error_of("[domain\n");
}

TEST(DemScene, TooLargeTimeStepWarns) {
  std::string t = kBase;
  t.replace(t.find("dt = 1e-5"), 9, "dt = 1e-2");
  Scene s = load_scene_text(t, "scene.toml");
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("critical"), std::string::npos);
  t.replace(t.find("dt = 1e-2"), 9, "dt = \"auto\"");
  Scene a = load_scene_text(t, "scene.toml");
  EXPECT_TRUE(a.warnings.empty());
  EXPECT_NEAR(a.sim.world.opt.dt, 0.2 * a.critical_dt, 1e-15);
}

TEST(DemScene, ShippedScenesParse) {
  const std::filesystem::path dir = std::filesystem::path(GRAINS_SOURCE_DIR) / "data" / "scenes";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    // Only parse (the full scenes are bench runs): load builds the world, no steps. The
    // 1e5-grain scene's setup alone takes most of a minute (bench/scale.md): it is read with
    // its golden grain count (tests/golden/expected), every other key as shipped.
    std::vector<std::string> sets;
    if (e.path().stem() == "triaxial_poly_1e5") sets.push_back("particles[0].count=300");
    EXPECT_NO_THROW({
      Scene s = load_scene(e.path().string(), sets);
      EXPECT_GT(s.sim.world.particles().size(), 0u) << e.path();
    }) << e.path();
    ++n;
  }
  EXPECT_GE(n, 3);
}

namespace {
// kBase inside a box of walls.
const std::string kBox = std::string(kBase) + "[[walls]]\ntype = \"box\"\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n";
}  // namespace

TEST(EffectRegistry, EveryBuiltInKeyRegisters) {
  const std::vector<std::string> want = {"gravity",        "local_damping", "radius_expansion",
                                         "servo_walls",    "triaxial",      "triaxial_measure",
                                         "velocity_reset", "viscous_damping", "wall_velocity"};
  // At least these (a new effect adds its own key and test, not a line here), sorted.
  const std::vector<std::string> keys = effect_keys();
  EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
  for (const std::string& k : want) {
    EXPECT_TRUE(std::find(keys.begin(), keys.end(), k) != keys.end()) << k;
    EXPECT_NE(find_effect(k), nullptr) << k;
  }
  EXPECT_EQ(find_effect("gravty"), nullptr);
}

TEST(EffectRegistry, SceneBuildsEachKeyAsItsEffect) {
  const std::string text = kBox + R"([[stages]]
stop = { steps = 5 }
[[stages.effects]]
type = "gravity"
[[stages.effects]]
type = "local_damping"
[[stages.effects]]
type = "viscous_damping"
coefficient = 0.1
[[stages.effects]]
type = "servo_walls"
walls = ["x-", "x+"]
stress = 1e3
[[stages.effects]]
type = "radius_expansion"
target_scale = 1.01
rate = 1
[[stages.effects]]
type = "velocity_reset"
[[stages.effects]]
type = "wall_velocity"
walls = "z+"
velocity = [0, 0, -0.01]
[[stages.effects]]
type = "triaxial"
mode = "isotropic"
confining = 1e3
[[stages.effects]]
type = "triaxial_measure"
file = ""
)";
  Scene s = load_scene_text(text, "scene.toml");
  const std::vector<std::string> order = {"gravity",     "local_damping",  "viscous_damping",
                                          "servo_walls", "radius_expansion", "velocity_reset",
                                          "wall_velocity", "triaxial",     "triaxial_measure"};
  ASSERT_EQ(s.sim.stages[1].effects.size(), order.size());
  for (std::size_t k = 0; k < order.size(); ++k) EXPECT_EQ(s.sim.stages[1].effects[k]->name(), order[k]);
  s.sim.run();
  EXPECT_EQ(s.sim.world.step_count, 15);
}

TEST(EffectRegistry, OptionErrorsNameTheKeyAndItsLine) {
  const std::string base = kBox + "[[effects]]\n";
  std::string e = error_of(base + "type = \"local_damping\"\nalpha = 1.5\n");
  EXPECT_NE(e.find("scene.toml:20"), std::string::npos) << e;
  EXPECT_NE(e.find("effects[0].alpha"), std::string::npos) << e;
  EXPECT_NE(e.find("must be in [0, 1)"), std::string::npos) << e;
  e = error_of(base + "type = \"radius_expansion\"\ntarget_scale = 2\n");
  EXPECT_NE(e.find("give rate or duration"), std::string::npos) << e;
  e = error_of(base + "type = \"servo_walls\"\nwalls = \"box\"\nstress = [1, 2]\n");
  EXPECT_NE(e.find("effects[0].stress"), std::string::npos) << e;
  EXPECT_NE(e.find("one per wall (6)"), std::string::npos) << e;
  e = error_of(base + "type = \"gravity\"\nG = [0, 0, -1]\n");
  EXPECT_NE(e.find("effects[0].G: unknown key"), std::string::npos) << e;
  e = error_of(base + "type = \"wall_velocity\"\nwalls = \"top\"\nvelocity = [0, 0, 1]\n");
  EXPECT_NE(e.find("wall_velocity: no wall named 'top'"), std::string::npos) << e;
  e = error_of(base + "type = \"triaxial\"\nconfining = -1\n");
  EXPECT_NE(e.find("effects[0].confining"), std::string::npos) << e;
}

TEST(EffectRegistry, CheckReturnsEveryErrorWithItsKey) {
  ServoWalls::Options o;
  o.walls = {"x-"};
  o.stress = {-1};
  o.gain = 2;
  const OptionErrors e = ServoWalls::check(o);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].key, "stress");
  EXPECT_EQ(e[1].key, "gain");
  EXPECT_EQ(to_string(e), "stress = -1 must be > 0; gain = 2 must be in (0, 1]");
  EXPECT_TRUE(TriaxialMeasure::check(TriaxialMeasure::Options{}).empty());
}
