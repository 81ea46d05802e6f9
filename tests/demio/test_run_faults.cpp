// `grains run` when things go wrong: a damaged checkpoint given to --resume is refused
// (exit 2, naming the file) before the run folder is touched; an older, checksum-less
// checkpoint with damaged counts is an error, never a crash or a huge allocation; a time
// step far above the critical one stops the run by the stability guard (exit 4, the step,
// the grain, dt and the critical step), keeping the last good checkpoint; a stable run is
// the same to the bit with the guard as without it.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "grains/checkpoint/checkpoint.h"
#include "grains/demio/run_output.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"

namespace fs = std::filesystem;
using namespace grains::dem;
using grains::Vec3;
using grains::testdem::slurp;

namespace {

// The resume tests' dropped spheres (600 rest steps, checkpoints every 5), `dt` as given.
std::string scene_text(const std::string& dt) { return grains::testdem::dropped_spheres_scene(dt, 600, 5); }

const std::string kGrains = (fs::path(GRAINS_BINARY_DIR) / "bin" / "grains").string();

struct Ran {
  int code;
  std::string err;
};
Ran grains_run(const fs::path& root, const std::string& args) {
  const fs::path err = root / "stderr.txt";
  const std::string cmd = "'" + kGrains + "' run " + args + " --no-progress >/dev/null 2>'" + err.string() + "'";
  const int st = std::system(cmd.c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(err)};
}

std::map<std::string, std::string> files(const fs::path& dir) { return grains::testdem::folder_files(dir); }

void write_bytes(const fs::path& p, const std::string& b) { std::ofstream(p, std::ios::binary | std::ios::trunc) << b; }

}  // namespace

// Flipped bits at seeded random offsets (1 to 3 of them), or a cut anywhere: refused with
// exit 2 naming the file, and every file of the run folder, the damaged checkpoint
// included, stays as it was.
TEST(RunFaults, DamagedCheckpointIsRefusedAndTheFolderUntouched) {
  const fs::path root = grains::testdem::scratch_dir("faults_checkpoint", "demio");
  const fs::path scene = root / "scene.toml", run = root / "run";
  std::ofstream(scene) << scene_text("2e-4");
  // Killed "at" step 150 by a step limit: a stage-1 checkpoint with contacts in it.
  const std::string args = "'" + scene.string() + "' -o '" + run.string() + "' --set stages[1].stop.steps=50";
  ASSERT_EQ(grains_run(root, args).code, 0);
  const fs::path ck = run / "checkpoint.bin";
  const std::string good = slurp(ck);
  ASSERT_GT(good.size(), 1000u);
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 8; ++trial) {
    std::string bad = good;
    std::string what;
    if (trial < 6) {
      const int flips = 1 + trial % 3;
      for (int f = 0; f < flips; ++f) {
        const std::size_t at = rng() % bad.size();
        const int bit = static_cast<int>(rng() % 8);
        bad[at] = static_cast<char>(bad[at] ^ (1 << bit));
        what += " bit " + std::to_string(bit) + " of byte " + std::to_string(at);
      }
    } else {
      bad.resize(rng() % bad.size());
      what = " cut to " + std::to_string(bad.size()) + " bytes";
    }
    SCOPED_TRACE(what);
    write_bytes(ck, bad);
    const auto before = files(run);
    const Ran r = grains_run(root, args + " --resume '" + ck.string() + "'");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(ck.string()), std::string::npos) << r.err;
    EXPECT_TRUE(files(run) == before) << "the run folder changed";
  }
  write_bytes(ck, good);
  const Ran ok = grains_run(root, args + " --resume '" + ck.string() + "'");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

// A version-9 file (the same layout without the checksum) with damaged bytes: every load
// either succeeds or throws CheckpointError; counts are bounded by the file's size before
// anything is allocated, indices by their tables.
TEST(RunFaults, DamagedChecksumlessCheckpointNeverCrashes) {
  const fs::path d = grains::testdem::scratch_dir("faults_v9", "demio");
  const std::string text = scene_text("2e-4");
  {
    Scene sc = load_scene_text(text, "faults.toml");
    grains::testdem::StopAt stop(sc.sim, 130);
    sc.sim.stages[0].stop.steps = 120;
    sc.sim.run(&stop);
    save_checkpoint((d / "v10.bin").string(), sc.sim, sc.hash);
  }
  std::string v9 = slurp(d / "v10.bin");
  v9.resize(v9.size() - 8);
  const std::uint32_t nine = 9;
  std::memcpy(v9.data() + 8, &nine, 4);
  write_bytes(d / "v9.bin", v9);
  {
    Scene sc = load_scene_text(text, "faults.toml");
    sc.sim.stages[0].stop.steps = 120;
    EXPECT_NO_THROW(load_checkpoint((d / "v9.bin").string(), sc.sim, sc.hash));
  }
  std::mt19937_64 rng(7);
  int refused = 0;
  for (int trial = 0; trial < 120; ++trial) {
    std::string bad = v9;
    // Damage within the first half (counts, shapes, particle columns, pairs) or anywhere.
    const std::size_t span = trial % 2 ? bad.size() : bad.size() / 2;
    const std::size_t at = 12 + rng() % (span - 12);
    bad[at] = static_cast<char>(bad[at] ^ (trial % 3 == 0 ? 0x80 : 0xff));
    if (trial % 10 == 0) bad[at + 1 < bad.size() ? at + 1 : at] = '\x7f';
    write_bytes(d / "bad.bin", bad);
    Scene sc = load_scene_text(text, "faults.toml");
    sc.sim.stages[0].stop.steps = 120;
    try {
      load_checkpoint((d / "bad.bin").string(), sc.sim, 0);
    } catch (const CheckpointError& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("bad.bin"), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(refused, 0);
}

// dt = 3 x the critical step: the guard stops the run within a few hundred steps with
// exit 4, naming the step, a grain, dt and the critical step; the checkpoint left is a
// state that passed it and loads.
TEST(RunFaults, UnstableTimeStepStopsWithExit4) {
  const fs::path root = grains::testdem::scratch_dir("faults_unstable", "demio");
  const fs::path scene = root / "scene.toml", run = root / "run";
  std::ofstream(scene) << scene_text("0.012");
  const Ran r = grains_run(root, "'" + scene.string() + "' -o '" + run.string() + "'");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("warning: the time step dt = 0.012"), std::string::npos) << r.err;
  const auto at = r.err.find("unstable run at step ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const long step = std::strtol(r.err.c_str() + at + std::strlen("unstable run at step "), nullptr, 10);
  EXPECT_GT(step, 0);
  EXPECT_LE(step, 300) << r.err;
  EXPECT_NE(r.err.find("grain"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("x the critical step"), std::string::npos) << r.err;
  EXPECT_NE(slurp(run / "log.txt").find("unstable run at step"), std::string::npos);
  ASSERT_TRUE(fs::exists(run / "checkpoint.bin"));
  Scene sc = load_scene_text(slurp(scene), "scene.toml");
  load_checkpoint((run / "checkpoint.bin").string(), sc.sim, 0);
  EXPECT_LT(sc.sim.world.step_count, step);
  EXPECT_TRUE(sc.sim.guard.check(sc.sim.world).empty());
}

// dt = "auto" with a safety factor of 5: warned about at start-up, stopped by the guard.
TEST(RunFaults, SafetyAboveOneWarnsAndStops) {
  const fs::path root = grains::testdem::scratch_dir("faults_safety", "demio");
  const fs::path scene = root / "scene.toml";
  std::ofstream(scene) << scene_text("\"auto\"\nsafety = 5");
  const Ran r = grains_run(root, "'" + scene.string() + "' -o '" + (root / "run").string() + "'");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("s is 5 x the critical step"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unstable run at step"), std::string::npos) << r.err;
}

// The guard reads and never writes: the same run with and without it ends in the same state.
TEST(RunFaults, GuardLeavesAStableRunBitIdentical) {
  Scene a = load_scene_text(scene_text("2e-4"), "guard.toml"), b = load_scene_text(scene_text("2e-4"), "guard.toml");
  a.sim.guard.every = 1;
  b.sim.guard.enabled = false;
  a.sim.run();
  b.sim.run();
  grains::testdem::expect_same_state(a.sim.world, b.sim.world);
}

// The guard's two other tests on a world set by hand: kinetic energy quadrupling per check
// stops it once a grain moves 5 % of its radius per step (not while the motion is tiny),
// and a NaN names its grain.
TEST(RunFaults, GuardCatchesRunawayEnergyAndNonFiniteState) {
  Scene sc = load_scene_text(scene_text("2e-4"), "guard.toml");
  World& w = sc.sim.world;
  StabilityGuard slow;
  for (int i = 0; i < 8; ++i) {
    for (auto& v : w.particles().v) v = Vec3(0, 0, 1e-6 * std::ldexp(1.0, i));
    EXPECT_EQ(slow.check(w), "") << i;  // KE x4 each time, but the grains barely move
  }
  StabilityGuard fast;
  for (int i = 0; i <= 4; ++i) {
    // 0.625 to 10 m/s: at dt 2e-4 and radii 0.03-0.045 m the last moves > 5 % of a radius per step.
    for (auto& v : w.particles().v) v = Vec3(0, 0, 10 * std::ldexp(1.0, i - 4));
    const std::string why = fast.check(w);
    if (i < 4) EXPECT_EQ(why, "") << i;
    else EXPECT_NE(why.find("kinetic energy doubled at each of the last 4 checks"), std::string::npos) << why;
  }
  for (auto& v : w.particles().v) v = Vec3::Zero();
  w.particles().v[5].x() = std::nan("");
  StabilityGuard nan;
  EXPECT_NE(nan.check(w).find("grain " + std::to_string(w.particles().id[5]) + " has a non-finite state"), std::string::npos);
}
