// Triaxial compression: the servo holds the confining stress, wall and contact stresses
// agree in quasi-static shearing, a reduced drained test peaks, the undrained option keeps
// the volume, and the scene keys are checked. One reduced specimen (generation,
// consolidation, shear) is built once and shared by the tests that read its history.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "grains/scene/scene.h"
#include "grains/dem/triaxial.h"
#include "grains/dem/world.h"

namespace grains::dem {
namespace {

// The shipped reduced spheres scene (data/scenes/triaxial_spheres_reduced.toml, written by
// bench/triaxial/make_scenes.sh: Ottawa 20-30 sieve sizes, the paper's stiffness and scaled
// density, frictionless consolidation to 100 kPa, shear friction 0.3 at the paper's
// 0.01/s with dt = 1e-4 s, 1/30 of the critical step), made smaller for the tests by
// scene overrides (load_scene's `overrides`, `grains run --set`) instead of a copy of its
// text: 300 grains, a shorter growth, sheared `mode` to `target` within `time`.
const std::string kScene = std::string(GRAINS_SOURCE_DIR) + "/data/scenes/triaxial_spheres_reduced.toml";

std::vector<std::string> overrides(const std::string& mode, double target, double time, double friction = 0.3) {
  return {"particles[0].count = 300",
          "particles[0].seed = 7",
          "stages[0].effects[0].duration = 0.3",
          "stages[2].stop.time = " + std::to_string(time),
          "stages[2].stop.check_every = 50",
          "stages[2].effects[0].mode = \"" + mode + "\"",
          "stages[2].effects[0].target_strain = " + std::to_string(target),
          "stages[2].effects[1].every = 100",
          "stages[2].effects[1].file = \"\"",
          "stages[2].materials[0].friction = " + std::to_string(friction),
          "output.progress = false"};
}

Scene reduced_scene(const std::string& mode, double target, double time, std::vector<std::string> more = {}) {
  auto o = overrides(mode, target, time);
  o.insert(o.end(), more.begin(), more.end());
  return load_scene(kScene, o);
}

template <class T>
T* find_effect(Simulation& sim, int stage) {
  for (auto& e : sim.stages[stage].effects)
    if (auto* t = dynamic_cast<T*>(e.get())) return t;
  return nullptr;
}

// Records the consolidated state (end of stage 1) before shearing starts.
struct ConsolidationProbe : Observer {
  std::array<double, 6> stress{};
  double void_ratio = 0, kinetic = 0;
  std::int64_t steps = 0;
  std::string why;
  void stage_ended(const World& w, const Stage&, int index, const std::string& reason) override {
    if (index != 1) return;
    const auto b = triaxial_box_walls(w);
    for (int k = 0; k < 6; ++k) stress[k] = triaxial_wall_stress(w, b[k]);
    void_ratio = w.void_ratio();
    kinetic = w.kinetic_translational() + w.kinetic_rotational();
    steps = w.step_count;
    why = reason;
  }
};

struct Drained {
  Scene scene;
  ConsolidationProbe probe;
  std::vector<TriaxialSample> samples;
  std::vector<std::array<double, 6>> walls;  // per-wall stresses at every sample
  double seconds = 0;
};

struct WallRecorder : Observer {
  ConsolidationProbe* probe;
  std::vector<std::array<double, 6>>* walls;
  void stage_ended(const World& w, const Stage& s, int i, const std::string& why) override {
    probe->stage_ended(w, s, i, why);
  }
  void stepped(const World& w, const Stage&, int index, std::int64_t stage_step) override {
    if (index != 2 || stage_step % 100 != 0) return;
    const auto b = triaxial_box_walls(w);
    std::array<double, 6> s{};
    for (int k = 0; k < 6; ++k) s[k] = triaxial_wall_stress(w, b[k]);
    walls->push_back(s);
  }
};

const Drained& drained() {
  static Drained* d = [] {
    auto* r = new Drained{reduced_scene("drained", 0.04, 5.0), {}, {}, {}, 0};
    WallRecorder rec;
    rec.probe = &r->probe;
    rec.walls = &r->walls;
    const auto t0 = std::chrono::steady_clock::now();
    r->scene.sim.run(&rec);
    r->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r->samples = find_effect<TriaxialMeasure>(r->scene.sim, 2)->samples();
    std::printf("[triaxial] 300 spheres: consolidated in %lld steps (%s), e = %.4f; shear %zu samples; %.1f s total\n",
                static_cast<long long>(r->probe.steps), r->probe.why.c_str(), r->probe.void_ratio, r->samples.size(),
                r->seconds);
    return r;
  }();
  return *d;
}

// One drained run for all its checks: ctest runs every TEST in a process of its own.
TEST(Triaxial, DrainedConsolidationServoStressesAndPeak) {
  const Drained& d = drained();
  EXPECT_EQ(d.probe.why, "until");  // converged, not the step limit
  for (double s : d.probe.stress) EXPECT_NEAR(s / 1e5, 1.0, 0.01);
  // Frictionless spheres consolidate dense: the paper's 5000-sphere specimen has e = 0.633.
  EXPECT_GT(d.probe.void_ratio, 0.5);
  EXPECT_LT(d.probe.void_ratio, 0.85);

  // --- ServoHoldsConfiningStressWithinOnePercent
  {
  ASSERT_GT(d.walls.size(), 20u);
  double worst = 0, sum = 0;
  int n = 0;
  for (const auto& s : d.walls)
    for (int k = 0; k < 4; ++k) {
      worst = std::max(worst, std::abs(s[k] / 1e5 - 1));
      sum += std::abs(s[k] / 1e5 - 1);
      ++n;
    }
  std::printf("[triaxial] lateral wall stress error: max %.3g %%, mean %.3g %%\n", 100 * worst, 100 * sum / n);
  EXPECT_LT(worst, 0.01);
  }
  // --- WallAndContactStressesAgree
  {
  // The walls see only normal stresses; the contact tensor also carries the shear stresses
  // of a 300-grain box (force couples on frictionless walls), which enter its full q. The
  // like-for-like comparison is q of the contact tensor's diagonal against the walls' q
  // (both sqrt(3/2 s:s)); the full q is bounded loosely.
  auto q_of_diagonal = [](const Mat3& c) {
    const double a = c(0, 0), b = c(1, 1), z = c(2, 2);
    return std::sqrt(0.5 * ((a - b) * (a - b) + (b - z) * (b - z) + (z - a) * (z - a)));
  };
  double worst_p = 0, worst_q = 0, worst_qd = 0, worst_ii = 0;
  for (const TriaxialSample& s : d.samples) {
    if (s.axial_strain < 0.002) continue;
    worst_p = std::max(worst_p, std::abs(s.p / s.p_wall - 1));
    worst_q = std::max(worst_q, std::abs(s.q - s.q_wall) / s.p_wall);
    worst_qd = std::max(worst_qd, std::abs(q_of_diagonal(s.contact_stress) - s.q_wall) / s.p_wall);
    for (int a = 0; a < 3; ++a)
      worst_ii = std::max(worst_ii, std::abs(s.contact_stress(a, a) - s.wall_stress[a]) / s.p_wall);
  }
  std::printf("[triaxial] contact vs wall stress: max |p/p_wall - 1| %.3g %%, max |q_diag - q_wall|/p_wall %.3g %%, "
              "max |q - q_wall|/p_wall %.3g %%, max |sigma_ii - sigma_ii_wall|/p_wall %.3g %%\n",
              100 * worst_p, 100 * worst_qd, 100 * worst_q, 100 * worst_ii);
  EXPECT_LT(worst_ii, 0.03);
  EXPECT_LT(worst_p, 0.03);
  EXPECT_LT(worst_qd, 0.03);
  EXPECT_LT(worst_q, 0.06);
  }
  // --- ReducedDrainedTestPeaksAndIsFinite
  {
  const auto& s = d.samples;
  ASSERT_GT(s.size(), 30u);
  for (const TriaxialSample& x : s) {
    for (double v : {x.time, x.axial_strain, x.volumetric_strain, x.void_ratio, x.p, x.q, x.p_wall, x.q_wall,
                     x.mean_normal_force, x.coordination_number, x.inertial_number, x.kinetic_energy})
      ASSERT_TRUE(std::isfinite(v)) << "step " << x.step;
  }
  // Isotropic start. The walls see the normal stresses only; the contact tensor also has
  // the shear stresses of a 300-grain box (force couples on the frictionless walls, up to
  // ~7 % of p with the sieve sizes), which enter its q: its axial-minus-lateral normal
  // stress difference, what shearing then raises, starts near zero like the walls'.
  EXPECT_LT(s.front().q_over_p_wall(), 0.02);
  {
    const Mat3& c = s.front().contact_stress;
    std::printf("[triaxial] shear start: contact q/p %.3f, (s_zz - (s_xx + s_yy)/2)/p %.4f, wall q/p %.4f\n",
                s.front().q_over_p(), (c(2, 2) - 0.5 * (c(0, 0) + c(1, 1))) / s.front().p, s.front().q_over_p_wall());
    EXPECT_LT(std::abs(c(2, 2) - 0.5 * (c(0, 0) + c(1, 1))) / s.front().p, 0.03);
  }
  EXPECT_LT(s.front().q_over_p(), 0.25);
  EXPECT_NEAR(s.back().axial_strain, 0.04, 0.002);
  std::size_t peak = 0;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k].q_over_p() > s[peak].q_over_p()) peak = k;
  std::printf("[triaxial] peak q/p %.3f at eps_a %.4f; final q/p %.3f; final eps_v %.4f; I at end %.2g\n",
              s[peak].q_over_p(), s[peak].axial_strain, s.back().q_over_p(), s.back().volumetric_strain,
              s.back().inertial_number);
  EXPECT_GT(s[peak].q_over_p(), 0.3);
  // It peaks: the peak lies inside the run and the end is below it.
  EXPECT_LT(s[peak].axial_strain, 0.035);
  EXPECT_LT(s.back().q_over_p(), s[peak].q_over_p() - 0.01);
  // Dense: contraction first, then dilation.
  double vmax = -1;
  for (const auto& x : s) vmax = std::max(vmax, x.volumetric_strain);
  EXPECT_GT(vmax, 0);
  EXPECT_LT(s.back().volumetric_strain, vmax);
  // The true strain rate is the one asked for, and the shear is quasi-static.
  EXPECT_NEAR(s.back().axial_strain / (s.back().time - s.front().time + 1e-4), 0.01, 2e-4);
  EXPECT_LT(s.back().inertial_number, 1e-2);
  EXPECT_GT(s.back().coordination_number, 3.0);
  EXPECT_GT(s.back().mean_normal_force, 0);
  }
}

TEST(Triaxial, UndrainedKeepsTheVolume) {
  Scene sc = reduced_scene("undrained", 0.005, 1.0);
  sc.sim.run();
  const auto& s = find_effect<TriaxialMeasure>(sc.sim, 2)->samples();
  ASSERT_GT(s.size(), 5u);
  EXPECT_NEAR(s.back().axial_strain, 0.005, 2e-4);
  for (const auto& x : s) EXPECT_NEAR(x.volumetric_strain, 0, 1e-9);
  // Constant volume: the lateral stress is no longer held; q grows from zero.
  EXPECT_GT(s.back().q, 0.05 * s.back().p);
}

TEST(Triaxial, SceneKeysAreChecked) {
  auto bad = [](const std::string& set) {
    try {
      reduced_scene("drained", 0.04, 5.0, {set});
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(bad("stages[2].effects[0].mode = \"sideways\"").find("mode"), std::string::npos);
  EXPECT_NE(bad("stages[2].effects[0].strain_rate = -1").find("strain_rate"), std::string::npos);
  EXPECT_NE(bad("stages[2].effects[0].strain_rat = 0.01").find("strain_rat: unknown key"), std::string::npos);
  EXPECT_NE(bad("stages[2].effects[1].every = 0").find("every"), std::string::npos);
  EXPECT_NE(bad("walls[0] = { type = \"plane\", point = [0, 0, 0], normal = [0, 0, 1], material = \"wall\" }").find("box"),
            std::string::npos);
  // Overrides name what they could not apply.
  EXPECT_NE(bad("stages[7] = { name = \"x\" }").find("no element [7]"), std::string::npos);
  EXPECT_NE(bad("particles[0].count").find("expected PATH=VALUE"), std::string::npos);
  EXPECT_NE(bad("stages[7].stop.time = 1").find("no 'stages[7].stop'"), std::string::npos);
  // A top-level table the file leaves out is made for the override, and checked as usual.
  EXPECT_NE(bad("contact.carry_step = 8").find("carry_step: unknown key"), std::string::npos);
  EXPECT_NE(bad("contct.carry_steps = 8").find("contct"), std::string::npos);
  EXPECT_NE(bad("contact.x.y = 8").find("no 'contact.x'"), std::string::npos);
  EXPECT_EQ(reduced_scene("drained", 0.04, 5.0, {"contact.carry_steps = 8"}).sim.world.opt.carry_steps, 8);
}

TEST(Triaxial, MeasureWritesItsCsvIntoTheRunFolder) {
  // Only the file is checked here: 60 grains are enough and keep the test short.
  Scene sc = reduced_scene("drained", 0.0005, 0.2,
                           {"stages[2].effects[1].file = \"triaxial.csv\"", "particles[0].count = 60"});
  const auto dir = std::filesystem::temp_directory_path() / ("grains_triax_" + std::to_string(::getpid()));
  for (Effect* e : sc.sim.effects_of(2)) e->set_output_dir(dir.string());
  sc.sim.run();
  std::ifstream in(dir / "triaxial.csv");
  ASSERT_TRUE(in.good());
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, TriaxialMeasure::csv_header());
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, static_cast<int>(find_effect<TriaxialMeasure>(sc.sim, 2)->samples().size()));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace grains::dem
