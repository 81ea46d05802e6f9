// `grains run --resume`: a run killed (or interrupted) after a checkpoint and resumed from
// it leaves exactly the outputs of an uninterrupted run: series.csv and coordination.csv
// byte for byte, and VTK collections with the same frame times (none repeated).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "grains/checkpoint/checkpoint.h"
#include "grains/demio/run_output.h"
#include "grains/scene/scene.h"
#include "grains/demio/vtk_output.h"
#include "support/dem_scratch.h"

namespace fs = std::filesystem;
using namespace grains::dem;

namespace {

// Two stages (so a stage-end checkpoint and a stage start lie inside the run), CSV rows every
// 10 steps, frames every 20, checkpoints every 40.
const std::string kScene = grains::testdem::dropped_spheres_scene("2e-4", 60, 40);

using grains::testdem::Killed;
using grains::testdem::slurp;
fs::path fresh_dir(const std::string& name) { return grains::testdem::scratch_dir(name, "demio"); }

// Forwards to RunOutput; "kills" the run (no stage end, no final checkpoint) once the world
// reaches step `kill_at`, or requests a stop (Ctrl-C) at step `stop_at`.
struct Driver : Observer {
  RunOutput& out;
  Simulation& sim;
  std::int64_t kill_at = -1, stop_at = -1;
  Driver(RunOutput& o, Simulation& s) : out(o), sim(s) {}
  void stage_started(const World& w, const Stage& s, int i) override {
    out.stage_started(w, s, i);
    if (w.step_count == kill_at) throw Killed();
  }
  void stepped(const World& w, const Stage& s, int i, std::int64_t k) override {
    out.stepped(w, s, i, k);
    if (w.step_count == kill_at) throw Killed();
    if (w.step_count == stop_at) sim.stop_requested = true;
  }
  void stage_ended(const World& w, const Stage& s, int i, const std::string& why) override {
    out.stage_ended(w, s, i, why);
  }
};

void run(const fs::path& dir, std::int64_t kill_at, std::int64_t stop_at, bool resume) {
  Scene sc = load_scene_text(kScene, "resume.toml");
  std::string record;
  if (resume) load_checkpoint((dir / "checkpoint.bin").string(), sc.sim, sc.hash, &record);
  RunOutput out(sc, dir.string(), resume, false, record);
  Driver d(out, sc.sim);
  d.kill_at = kill_at;
  d.stop_at = stop_at;
  try {
    sc.sim.run(&d);
  } catch (const Killed&) {
  }
}

std::vector<double> times(const fs::path& pvd) {
  std::vector<double> t;
  for (const PvdEntry& e : read_pvd(pvd)) {
    t.push_back(e.time);
    EXPECT_TRUE(fs::exists(pvd.parent_path() / e.file)) << e.file;
  }
  return t;
}

void expect_same_outputs(const fs::path& a, const fs::path& b) {
  const std::string sa = slurp(a / "series.csv"), sb = slurp(b / "series.csv");
  EXPECT_EQ(sa, sb);
  EXPECT_EQ(slurp(a / "coordination.csv"), slurp(b / "coordination.csv"));
  for (const char* kind : {"particles", "contacts", "walls"})
    EXPECT_EQ(times(a / "vtk" / (std::string(kind) + ".pvd")), times(b / "vtk" / (std::string(kind) + ".pvd")))
        << kind;
  // No step repeated within a stage (stage ends and starts share their step).
  std::istringstream is(sb);
  std::string line, last;
  std::getline(is, line);
  while (std::getline(is, line)) {
    const std::string key = line.substr(line.find(',') + 1);
    EXPECT_NE(key.substr(0, key.find(',', key.find(',') + 1)), last) << line;
    last = key.substr(0, key.find(',', key.find(',') + 1));
  }
}

// Each test runs its own uninterrupted reference (ctest runs tests as parallel processes).
fs::path straight(const std::string& name) {
  const fs::path d = fresh_dir(name + "_straight");
  run(d, -1, -1, false);
  return d;
}

}  // namespace

TEST(DemResume, KilledMidStageAfterACheckpoint) {
  const fs::path ref = straight("resume_mid"), d = fresh_dir("resume_mid");
  run(d, 70, -1, false);  // checkpoint at step 40; rows 50..70 and the frame at 60 are extra
  ASSERT_NE(slurp(d / "series.csv"), slurp(ref / "series.csv"));
  run(d, -1, -1, true);
  expect_same_outputs(ref, d);
}

TEST(DemResume, KilledAfterTheStageEndCheckpoint) {
  const fs::path ref = straight("resume_stage_end"), d = fresh_dir("resume_stage_end");
  // Stage 0 ends at step 100 (row, frame, histogram, checkpoint); stage 1 starts and runs on.
  run(d, 110, -1, false);
  run(d, -1, -1, true);
  expect_same_outputs(ref, d);
}

TEST(DemResume, InterruptedThenResumedTwice) {
  const fs::path ref = straight("resume_interrupted"), d = fresh_dir("resume_interrupted");
  run(d, -1, 73, false);  // Ctrl-C: checkpoint at 73, then a final row the resume cuts again
  run(d, 130, -1, true);  // killed again after the checkpoint at 120
  run(d, -1, -1, true);
  expect_same_outputs(ref, d);
}

// The shipped STL silo scene: its facets are in the walls' VTK files (read back through
// VTK's reader), its load on the silo in series.csv.
TEST(DemMeshWallOutput, SiloFacetsInTheVtkWallsAndSeries) {
  Scene sc = load_scene(std::string(GRAINS_SOURCE_DIR) + "/data/scenes/silo_stl.toml");
  sc.sim.stages[0].stop.time = 0;
  sc.sim.stages[0].stop.steps = 30;
  sc.output.vtk_every = 10;
  const fs::path d = fresh_dir("silo_output");
  {
    RunOutput out(sc, d.string(), false, false);
    sc.sim.run(&out);
  }
  const auto frames = read_pvd(d / "vtk" / "walls.pvd");
  ASSERT_EQ(frames.size(), 4u);
  const VtkDataset ds = read_vtk_xml(d / "vtk" / frames.back().file);
  std::size_t triangles = 0;
  for (std::size_t c = 0; c < ds.cells.size(); ++c) triangles += ds.cells[c].size() == 3;
  EXPECT_EQ(triangles, 96u);  // the silo's facets (the floor is a quad)
  const VtkArray* kind = ds.cell_array("wall_kind");
  ASSERT_NE(kind, nullptr);
  EXPECT_EQ(kind->values.back(), 1.0);
  const std::string csv = slurp(d / "series.csv");
  EXPECT_NE(csv.find("wall_silo_force_z"), std::string::npos);
}
