// A run killed at any step and resumed from its checkpoint ends with every output file
// byte-identical to an uninterrupted run's: series.csv, coordination.csv, checkpoint.bin,
// every VTK frame and the .pvd collections (numbering included), apart from log.txt, which
// records the resume. Poly-superellipsoids with the support caches and carried contacts on
// (the per-contact state a checkpoint must hold), kill points drawn from a seeded generator,
// in-process (an observer that throws) and once by a real SIGKILL of `grains run`.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "grains/checkpoint/checkpoint.h"
#include "grains/demio/run_output.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"

namespace fs = std::filesystem;
using namespace grains::dem;
using grains::testdem::Killed;
using grains::testdem::slurp;

namespace {

// Settling grains (gravity, damping, a sort every second rebuild), then a second stage, so
// kills land before and after a stage end. `every`: checkpoint interval.
std::string scene_text(int every, int vtk_every) {
  return grains::testdem::settling_grains_scene("[[stages]]\nname = \"fall\"\nstop = { steps = 60 }\n"
                                                "[[stages]]\nname = \"rest\"\nstop = { steps = 40 }\n") +
         "[output]\ncsv_every = 5\nvtk_every = " + std::to_string(vtk_every) +
         "\ncheckpoint_every = " + std::to_string(every) + "\nprogress = false\n";
}

// Forwards to RunOutput; throws once the world reaches step `kill_at`, either after the
// step's outputs (checkpoint included) or, with `before_outputs`, before them (a process
// killed mid-step: the last checkpoint is an earlier step's).
struct Killer : Observer {
  RunOutput& out;
  std::int64_t kill_at;
  bool before_outputs;
  Killer(RunOutput& o, std::int64_t k, bool b) : out(o), kill_at(k), before_outputs(b) {}
  void stage_started(const World& w, const Stage& s, int i) override { out.stage_started(w, s, i); }
  void stepped(const World& w, const Stage& s, int i, std::int64_t k) override {
    if (before_outputs && w.step_count == kill_at) throw Killed();
    out.stepped(w, s, i, k);
    if (w.step_count == kill_at) throw Killed();
  }
  void stage_ended(const World& w, const Stage& s, int i, const std::string& why) override {
    out.stage_ended(w, s, i, why);
  }
};

void run(const std::string& text, const fs::path& dir, std::int64_t kill_at, bool before_outputs, bool resume) {
  Scene sc = load_scene_text(text, "any_kill.toml");
  std::string record;
  if (resume) load_checkpoint((dir / "checkpoint.bin").string(), sc.sim, sc.hash, &record);
  RunOutput out(sc, dir.string(), resume, false, record);
  Killer k(out, kill_at, before_outputs);
  try {
    sc.sim.run(&k);
  } catch (const Killed&) {
  }
}

// Every file under `dir` but log.txt, which records the resume.
std::map<std::string, std::string> files(const fs::path& dir) { return grains::testdem::folder_files(dir, "log.txt"); }

void expect_same_files(const fs::path& ref, const fs::path& got) {
  const auto a = files(ref), b = files(got);
  for (const auto& [name, bytes] : a) {
    const auto it = b.find(name);
    if (it == b.end()) {
      ADD_FAILURE() << got / name << " missing";
      continue;
    }
    EXPECT_TRUE(it->second == bytes) << got / name << " differs from " << ref / name << " (" << it->second.size()
                                     << " vs " << bytes.size() << " bytes)";
  }
  for (const auto& [name, bytes] : b)
    if (!a.count(name)) ADD_FAILURE() << got / name << " is extra (an orphan of the interrupted run)";
}

// Each case: the uninterrupted run, then runs killed at seeded random steps (1 to 99) and
// resumed, each compared file by file.
void kill_and_resume(const std::string& name, int every, int vtk_every, unsigned seed, int kills) {
  const std::string text = scene_text(every, vtk_every);
  const fs::path ref = grains::testdem::scratch_dir(name + "_straight", "demio");
  run(text, ref, -1, false, false);
  std::mt19937 rng(seed);
  for (int c = 0; c < kills; ++c) {
    const std::int64_t at = std::uniform_int_distribution<std::int64_t>(every, 99)(rng);
    const bool before = rng() % 2;
    SCOPED_TRACE("killed at step " + std::to_string(at) + (before ? " before its outputs" : " after its outputs"));
    const fs::path d = grains::testdem::scratch_dir(name + "_" + std::to_string(c), "demio");
    run(text, d, at, before, false);
    run(text, d, -1, false, true);
    expect_same_files(ref, d);
  }
}

}  // namespace

TEST(DemResumeAnyKill, CheckpointEveryStep) { kill_and_resume("any_kill_every1", 1, 10, 11, 3); }

// Checkpoints every 7 steps and frames every 3: an interrupted run leaves frames (and rows)
// after its last checkpoint, which the resumed run writes again under the same numbers.
TEST(DemResumeAnyKill, FramesAfterTheLastCheckpoint) { kill_and_resume("any_kill_every7", 7, 3, 23, 3); }

// A real `grains run` killed by SIGKILL at a random moment, then `grains run --resume`.
TEST(DemResumeAnyKill, SigkillOfGrainsRun) {
  const fs::path root = grains::testdem::scratch_dir("any_kill_sigkill", "demio");
  const fs::path scene = root / "scene.toml", ref = root / "straight", d = root / "killed";
  std::ofstream(scene) << scene_text(1, 4);
  const std::string grains = (fs::path(GRAINS_BINARY_DIR) / "bin" / "grains").string();
  auto spawn = [&](const fs::path& out, const std::string& resume) {
    const pid_t pid = fork();
    if (pid == 0) {
      const std::string log = (root / (out.filename().string() + ".out")).string();
      if (!freopen(log.c_str(), "a", stdout) || !freopen(log.c_str(), "a", stderr)) _exit(99);
      if (resume.empty())
        execl(grains.c_str(), grains.c_str(), "run", scene.c_str(), "-o", out.c_str(), "--no-progress", (char*)nullptr);
      else
        execl(grains.c_str(), grains.c_str(), "run", scene.c_str(), "-o", out.c_str(), "--no-progress", "--resume",
              resume.c_str(), (char*)nullptr);
      _exit(98);
    }
    return pid;
  };
  auto wait_ok = [](pid_t pid) {
    int st = 0;
    waitpid(pid, &st, 0);
    return st;
  };
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(wait_ok(spawn(ref, "")), 0);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937 rng(5);
  // Once the first checkpoint is there, at a random fraction of the uninterrupted run's time.
  const pid_t pid = spawn(d, "");
  while (!fs::exists(d / "checkpoint.bin") && waitpid(pid, nullptr, WNOHANG) == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  std::this_thread::sleep_for(std::chrono::duration<double>(std::uniform_real_distribution<double>(0.1, 0.6)(rng) * secs));
  kill(pid, SIGKILL);
  wait_ok(pid);
  ASSERT_TRUE(fs::exists(d / "checkpoint.bin"));
  ASSERT_EQ(wait_ok(spawn(d, (d / "checkpoint.bin").string())), 0);
  expect_same_files(ref, d);
}
