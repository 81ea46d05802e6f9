// A turning drum's run outputs: series.csv carries the drum's torque column, and a run
// killed after a checkpoint and resumed writes the same series as an uninterrupted one.
#include <cstdint>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "grains/checkpoint/checkpoint.h"
#include "grains/dem/mesh_wall.h"
#include "grains/demio/run_output.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"
#include "support/drum.h"

namespace fs = std::filesystem;
using namespace grains::dem;
using grains::testdem::closed_drum;
using grains::testdem::drum_scene;
using grains::testdem::scratch_dir;
using grains::testdem::slurp;

namespace {
struct Killed {};
// A drum run with its outputs (series every 50 steps with the torque column, checkpoints
// every 800), "killed" at step `kill_at` (no stage end, no final checkpoint), or resumed.
void drum_run(const fs::path& dir, std::int64_t kill_at, bool resume) {
  std::string text = drum_scene(5.0, 2000) + "[output]\ncsv_every = 50\ncheckpoint_every = 800\nprogress = false\n";
  Scene sc = load_scene_text(text, "drum.toml", dir.string());
  std::string record;
  if (resume) load_checkpoint((dir / "checkpoint.bin").string(), sc.sim, sc.hash, &record);
  RunOutput out(sc, dir.string(), resume, false, record);
  struct Driver : Observer {
    RunOutput& out;
    std::int64_t kill_at;
    Driver(RunOutput& o, std::int64_t k) : out(o), kill_at(k) {}
    void stage_started(const World& w, const Stage& s, int i) override { out.stage_started(w, s, i); }
    void stepped(const World& w, const Stage& s, int i, std::int64_t k) override {
      out.stepped(w, s, i, k);
      if (w.step_count == kill_at) throw Killed{};
    }
    void stage_ended(const World& w, const Stage& s, int i, const std::string& why) override { out.stage_ended(w, s, i, why); }
  } drv(out, kill_at);
  try {
    sc.sim.run(&drv);
  } catch (const Killed&) {
  }
}
}  // namespace

TEST(DemMeshMotion, TurningDrumResumedRunWritesTheSameSeries) {
  const fs::path a = scratch_dir("mesh_motion_resume_a", "demio"), b = scratch_dir("mesh_motion_resume_b", "demio");
  for (const fs::path& d : {a, b}) write_stl((d / "drum.stl").string(), closed_drum(0.1, 0.1, 24));
  drum_run(a, -1, false);
  drum_run(b, 1900, false);  // killed after the checkpoint at 1600; rows 1650..1900 are extra
  ASSERT_NE(slurp(a / "series.csv"), slurp(b / "series.csv"));
  drum_run(b, -1, true);
  const std::string sa = slurp(a / "series.csv");
  EXPECT_NE(sa.find(",wall_drum_torque\n"), std::string::npos);
  EXPECT_EQ(sa, slurp(b / "series.csv"));
  // The last row's torque is that of grains on the wall (not zero).
  const std::string last = sa.substr(sa.rfind('\n', sa.size() - 2) + 1);
  EXPECT_LT(std::stod(last.substr(last.rfind(',') + 1)), -1e-3) << last;
}

TEST(DemMeshMotion, SeriesHasTheTurningDrumsTorqueColumn) {
  const fs::path d = scratch_dir("mesh_motion_torque_column", "demio");
  write_stl((d / "drum.stl").string(), closed_drum(0.1, 0.1, 24));
  Scene sc = load_scene_text(drum_scene(4.0, 10), "drum.toml", d.string());
  EXPECT_NE(RunOutput::csv_header(sc.sim.world).find(",wall_drum_torque"), std::string::npos);
}
