// Small pieces the DEM tests share: a fresh, empty scratch folder under the build tree
// (build/test_output/AREA/NAME, so tests do not collide and a failing test's files stay
// for inspection), a whole file as bytes (byte-identity checks of resumed outputs), and
// the exception the resume tests throw from an observer to "kill" a run mid-stage, an
// observer that stops a run after a given stage step (to checkpoint it there), and the
// small box of dropped blocky-to-sharp grains the gap and support-cache tests share, and
// the resume tests' check that two runs ended in the same state to the bit.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "grains/dem/stage.h"

namespace grains::testdem {

inline std::filesystem::path scratch_dir(const std::string& name, const std::string& area = "dem") {
  std::filesystem::path d = std::filesystem::path(GRAINS_BINARY_DIR) / "test_output" / area / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Killed : std::runtime_error {
  Killed() : std::runtime_error("killed") {}
};

// Requests a stop after stage step `at` (the run returns there, ready to checkpoint).
struct StopAt : dem::Observer {
  dem::Simulation& sim;
  std::int64_t at;
  StopAt(dem::Simulation& s, std::int64_t k) : sim(s), at(k) {}
  void stepped(const dem::World&, const dem::Stage&, int, std::int64_t k) override {
    if (k == at) sim.stop_requested = true;
  }
};

// 60 random blocky-to-sharp (e 0.3-1.7), elongated, eccentric poly-superellipsoids in a
// 0.12 x 0.12 x 0.3 m box, randomly placed and oriented (the `seed`), at `initial_scale`:
// the scene up to and including [[particles]]; the caller adds effects and stages. `shape`:
// another [[particles]] shape in their place (spheres, say).
inline constexpr const char* kDroppedGrainsShape =
    "{ kind = \"poly_superellipsoid\", e1 = [0.3, 1.7], e2 = [0.3, 1.7], lx = 0.02, ly = [0.008, 0.02], "
    "lz = [0.008, 0.02], ex = [0.2, 0.8], ey = [0.2, 0.8], ez = [0.2, 0.8] }";
inline std::string dropped_grains_scene(int seed, double initial_scale, const std::string& shape = kDroppedGrainsShape) {
  return R"([domain]
min = [0, 0, 0]
max = [0.12, 0.12, 0.3]
[time]
dt = 5e-5
[[materials]]
name = "g"
density = 2650
kn = 1e5
kt = 7e4
friction = 0.3
restitution = 0.5
[[walls]]
type = "box"
min = [0, 0, 0]
max = [0.12, 0.12, 0.3]
[[particles]]
count = 60
placement = "random"
seed = )" + std::to_string(seed) + R"(
orientation = "random"
region = { min = [0.01, 0.01, 0.01], max = [0.11, 0.11, 0.29] }
shape = )" + shape + "\ninitial_scale = " + std::to_string(initial_scale) + "\n";
}

// The dropped grains of seed 9 under gravity and local damping, with a spatial sort at every
// second neighbour rebuild (the pairs' state is carried through many re-orderings), followed
// by `stage`: the scene of the support-cache and carried-contact tests.
inline std::string settling_grains_scene(const std::string& stage) {
  return dropped_grains_scene(9, 1.0) + "[contact]\nsort_every = 2\n[[effects]]\ntype = \"gravity\"\n" +
         "[[effects]]\ntype = \"local_damping\"\n" + stage;
}

// Two stages: `settle_steps` steps as they are, then 1500 steps in which every shape is
// scaled to `target_scale` within 0.05 s (a radius expansion, or a shrink below 1): what a
// state kept per contact must survive.
inline std::string settle_then_rescale_stages(int settle_steps, double target_scale) {
  return "[[stages]]\nstop = { steps = " + std::to_string(settle_steps) +
         " }\n[[stages]]\nstop = { steps = 1500 }\n[[stages.effects]]\ntype = \"radius_expansion\"\n"
         "target_scale = " + std::to_string(target_scale) + "\nduration = 0.05\n";
}

// 27 spheres dropped in a 0.4 x 0.4 x 0.6 m box under gravity ("fall", 100 steps), then
// `rest_steps` with local damping ("rest"); rows every 10 steps, frames every 20, checkpoints
// every `checkpoint_every`; `dt` as written into [time]: the resume and run-fault tests' run.
inline std::string dropped_spheres_scene(const std::string& dt, int rest_steps, int checkpoint_every) {
  return R"([domain]
min = [0, 0, 0]
max = [0.4, 0.4, 0.6]
[time]
dt = )" + dt + R"(
[[materials]]
name = "g"
kn = 2e4
kt = 1e4
friction = 0.3
restitution = 0.5
[[walls]]
type = "box"
min = [0, 0, 0]
max = [0.4, 0.4, 0.6]
[[particles]]
placement = "lattice"
lattice = [3, 3, 3]
region = { min = [0.02, 0.02, 0.05], max = [0.38, 0.38, 0.45] }
shape = { kind = "sphere", radius = [0.03, 0.045] }
seed = 3
[[effects]]
type = "gravity"
[[stages]]
name = "fall"
stop = { steps = 100 }
[[stages]]
name = "rest"
stop = { steps = )" + std::to_string(rest_steps) + R"( }
[[stages.effects]]
type = "local_damping"
[output]
csv_every = 10
vtk_every = 20
checkpoint_every = )" + std::to_string(checkpoint_every) + R"(
progress = false
)";
}

// Every file under `dir` (but those named `except`) by path relative to it, with its bytes.
inline std::map<std::string, std::string> folder_files(const std::filesystem::path& dir, const std::string& except = {}) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != except)
      out[std::filesystem::relative(e.path(), dir).string()] = slurp(e.path());
  return out;
}

// Two runs ended at the same step with every particle's position, velocity, orientation and
// angular velocity equal to the bit (what "a resumed run is bit-identical" asks), grain by
// grain (by id: a resumed run holds its grains in id order, as its checkpoint does).
inline void expect_same_state(const dem::World& wa, const dem::World& wb) {
  const dem::World a = wa.gathered(), b = wb.gathered();
  ASSERT_EQ(a.step_count, b.step_count);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t k = 0; k < a.particles().size(); ++k) {
    EXPECT_EQ(a.particles().x[k], b.particles().x[k]) << k;
    EXPECT_EQ(a.particles().v[k], b.particles().v[k]) << k;
    EXPECT_EQ(a.particles().q[k].coeffs(), b.particles().q[k].coeffs()) << k;
    EXPECT_EQ(a.particles().omega[k], b.particles().omega[k]) << k;
  }
}

}  // namespace grains::testdem
