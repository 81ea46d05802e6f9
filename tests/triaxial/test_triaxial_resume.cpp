// `grains run --resume` of a triaxial run: triaxial.csv (written by the triaxial_measure
// effect, not by RunOutput) must end up byte for byte the file of an uninterrupted run, like
// series.csv: the rows an interrupted run wrote after its last checkpoint are cut on resume.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/checkpoint/checkpoint.h"
#include "grains/demio/run_output.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"

namespace grains::dem {
namespace {

namespace fs = std::filesystem;

// The shipped reduced spheres scene, made tiny: 60 grains, a short growth and a loose
// consolidation criterion, sheared for 0.05 s (500 steps at dt = 1e-4 s) with a row of
// triaxial.csv every 30 steps and a checkpoint every 100 (rows fall between checkpoints).
std::vector<std::string> overrides() {
  return {"particles[0].count = 60",
          "particles[0].seed = 7",
          "stages[0].effects[0].duration = 0.2",
          "stages[1].stop.kinetic_energy_below = 1e-5",
          "stages[2].stop.time = 0.05",
          "stages[2].effects[1].every = 30",
          "output.csv_every = 50",
          "output.checkpoint_every = 100",
          "output.progress = false"};
}

using grains::testdem::Killed;
using grains::testdem::slurp;
fs::path fresh_dir(const std::string& name) { return grains::testdem::scratch_dir(name, "triaxial"); }

// Forwards to RunOutput; "kills" the run (no stage end, no final checkpoint) at the first
// shear step whose stage step is >= kill_after and 70 past a checkpoint (step % 100 == 70),
// so that rows written after the last checkpoint are in the file when it dies.
struct Driver : Observer {
  RunOutput& out;
  std::int64_t kill_after = -1;
  std::int64_t shear_start = -1, killed_at = -1;
  explicit Driver(RunOutput& o) : out(o) {}
  void stage_started(const World& w, const Stage& s, int i) override {
    out.stage_started(w, s, i);
    if (i == 2) shear_start = w.step_count;
  }
  void stepped(const World& w, const Stage& s, int i, std::int64_t k) override {
    out.stepped(w, s, i, k);
    if (kill_after >= 0 && i == 2 && k >= kill_after && w.step_count % 100 == 70) {
      killed_at = w.step_count;
      throw Killed();
    }
  }
  void stage_ended(const World& w, const Stage& s, int i, const std::string& why) override {
    out.stage_ended(w, s, i, why);
  }
};

// Runs (or resumes) the scene into `dir`; returns the step it was killed at (-1: ran through).
std::int64_t run(const fs::path& dir, std::int64_t kill_after, bool resume) {
  Scene sc = load_scene(std::string(GRAINS_SOURCE_DIR) + "/data/scenes/triaxial_spheres_reduced.toml", overrides());
  std::string record;
  if (resume) load_checkpoint((dir / "checkpoint.bin").string(), sc.sim, sc.hash, &record);
  RunOutput out(sc, dir.string(), resume, false, record);
  Driver d(out);
  d.kill_after = kill_after;
  try {
    sc.sim.run(&d);
  } catch (const Killed&) {
  }
  return d.killed_at;
}

std::int64_t data_rows(const std::string& csv) {
  std::int64_t n = 0;
  for (char c : csv) n += c == '\n';
  return n - 1;
}

TEST(TriaxialResume, KilledMidShearResumedCsvIsTheUninterruptedOne) {
  const fs::path ref = fresh_dir("resume_straight"), d = fresh_dir("resume_killed");
  ASSERT_EQ(run(ref, -1, false), -1);
  const std::string want = slurp(ref / "triaxial.csv");
  ASSERT_GT(data_rows(want), 10);

  const std::int64_t killed = run(d, 200, false);
  ASSERT_GT(killed, 0);
  const std::string partial = slurp(d / "triaxial.csv");
  // The killed run wrote rows after its last checkpoint (step killed - 70): the resumed run
  // writes them again, so they must go.
  ASSERT_LT(data_rows(partial), data_rows(want));
  ASSERT_EQ(want.compare(0, partial.size(), partial), 0) << "the killed run's rows differ from the reference";
  run(d, -1, true);
  EXPECT_EQ(slurp(d / "triaxial.csv"), want);
  EXPECT_EQ(slurp(d / "series.csv"), slurp(ref / "series.csv"));
  // Written atomically: no temporary left next to it.
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find("triaxial.csv."), std::string::npos) << e.path();
}

// A checkpoint from a build before triaxial_measure saved its row count (its state blob
// ends 8 bytes earlier): the resumed run cuts triaxial.csv after the checkpoint's step
// instead, with the same result.
TEST(TriaxialResume, CheckpointWithoutRowCountCutsByStep) {
  const fs::path ref = fresh_dir("resume_rowless_straight"), d = fresh_dir("resume_rowless_killed");
  ASSERT_EQ(run(ref, -1, false), -1);
  const std::string want = slurp(ref / "triaxial.csv");
  ASSERT_GT(run(d, 200, false), 0);
  ASSERT_LT(data_rows(slurp(d / "triaxial.csv")), data_rows(want));
  // The effect's record in the checkpoint: [u64 16]["triaxial_measure"][u64 72][72 bytes],
  // 7 doubles, the start step and the row count; drop the row count.
  std::string bytes = slurp(d / "checkpoint.bin");
  const std::string name = "triaxial_measure";
  std::string key(8, '\0');
  const std::uint64_t len = name.size();
  std::memcpy(key.data(), &len, 8);
  key += name;
  const std::size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(bytes.find(key, at + 1), std::string::npos);
  const std::size_t blob = at + key.size();
  std::uint64_t blob_len = 0;
  std::memcpy(&blob_len, bytes.data() + blob, 8);
  ASSERT_EQ(blob_len, 7 * 8 + 8 + 8u);
  const std::uint64_t shorter = blob_len - 8;
  std::memcpy(bytes.data() + blob, &shorter, 8);
  bytes.erase(blob + 8 + shorter, 8);
  // Such a build wrote no checksum either (version 10 added it): a version-9 file.
  bytes.resize(bytes.size() - 8);
  const std::uint32_t nine = 9;
  std::memcpy(bytes.data() + 8, &nine, sizeof nine);
  {
    std::ofstream f(d / "checkpoint.bin", std::ios::binary | std::ios::trunc);
    f << bytes;
  }
  run(d, -1, true);
  EXPECT_EQ(slurp(d / "triaxial.csv"), want);
}

}  // namespace
}  // namespace grains::dem
