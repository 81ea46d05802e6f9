// grains run SCENE.toml [--profile] [--threads N] [-o RUN_DIR] [--resume CHECKPOINT [--numerics run|scene]]:
// simulate a scene (docs/scene.md), writing series.csv, coordination.csv, checkpoints,
// VTK frames and a log into the run folder.
#include <omp.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <vector>

#include "commands.h"
#include "grains/dem/comm.h"
#include "grains/checkpoint/checkpoint.h"
#include "grains/dem/bed.h"
#include "grains/demio/run_output.h"
#include "grains/scene/scene.h"

namespace grains::cli {
namespace {

std::atomic<bool>* g_stop = nullptr;
extern "C" void on_signal(int) {
  if (g_stop) g_stop->store(true);
}

struct RunArgs {
  std::string scene, out, resume, numerics = "run";
  std::vector<std::string> set;
  bool profile = false, no_progress = false, no_guard = false;
  int threads = 0;
};

void run(const RunArgs& a) {
  if (a.threads < 0) throw Exit(BadInput, "--threads " + std::to_string(a.threads) + ": must be >= 1");
  if (a.threads > 0) omp_set_num_threads(a.threads);
  // Under mpirun every rank reads the same scene (and checkpoint), then keeps its part;
  // rank 0 prints and writes.
  dem::Comm& comm = dem::process_comm();
  const bool root = comm.rank() == 0;
  dem::Scene scene;
  try {
    scene = dem::load_scene(a.scene, a.set);
  } catch (const dem::SceneError& e) {
    throw Exit(BadInput, e.what(), true);  // every rank reads the same scene
  }
  if (root)
    for (const auto& w : scene.warnings) std::cerr << w << "\n";
  // Beyond the critical step itself (a `safety` above 1, or a dt past it) the run is all but
  // certain to blow up: the stability guard will stop it, but say why up front.
  if (root && scene.sim.world.opt.dt > scene.critical_dt)
    std::cerr << a.scene << ": warning: the time step dt = " << scene.sim.world.opt.dt << " s is "
              << scene.sim.world.opt.dt / scene.critical_dt << " x the critical step " << scene.critical_dt
              << " s (a [time] safety above 1, or a dt beyond it): the run will most likely go unstable\n";
  std::string dir = a.out.empty() ? scene.output.dir : a.out;
  if (dir.empty()) dir = (std::filesystem::path("runs") / std::filesystem::path(a.scene).stem()).string();
  else if (a.out.empty() && std::filesystem::path(dir).is_relative())
    dir = (std::filesystem::path(a.scene).parent_path() / dir).string();
  dem::Simulation& sim = scene.sim;
  std::string outputs_record;
  if (!a.resume.empty()) {
    try {
      std::vector<std::string> notes;
      dem::load_checkpoint(a.resume, sim, scene.hash, &outputs_record, &notes,
                           a.numerics == "scene" ? dem::ResumeNumerics::Scene : dem::ResumeNumerics::Run);
      if (root)
        for (const auto& n : notes) std::cerr << n << "\n";
    } catch (const dem::CheckpointError& e) {
      throw Exit(BadInput, e.what(), true);
    }
  }
  // Under mpirun: every rank read the same scene (and checkpoint); now each keeps its part.
  if (comm.size() > 1) sim.world.distribute(comm);
  sim.world.profile.enabled = a.profile;
  sim.guard.sync = scene.output.checkpoint_every;
  sim.guard.enabled = !a.no_guard;
  dem::RunOutput out(scene, dir, !a.resume.empty(), scene.output.progress && !a.no_progress, outputs_record);
  std::atomic<bool> stop{false};
  g_stop = &stop;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  struct Stopper : dem::Observer {
    dem::RunOutput& o;
    std::atomic<bool>& stop;
    dem::Simulation& sim;
    Stopper(dem::RunOutput& r, std::atomic<bool>& s, dem::Simulation& m) : o(r), stop(s), sim(m) {}
    void stage_started(const dem::World& w, const dem::Stage& s, int i) override { o.stage_started(w, s, i); }
    void stepped(const dem::World& w, const dem::Stage& s, int i, std::int64_t k) override {
      o.stepped(w, s, i, k);
      double asked = stop.load() ? 1 : 0;
      w.max_over_ranks(&asked, 1);  // every rank stops at the same step
      if (asked > 0) sim.stop_requested = true;
    }
    void stage_ended(const dem::World& w, const dem::Stage& s, int i, const std::string& why) override {
      o.stage_ended(w, s, i, why);
    }
  } obs(out, stop, sim);
  const std::int64_t step0 = sim.world.step_count;
  // The totals ride in checkpoints (a resumed run continues them); the lines below report
  // this process's share, not the history of the run it resumed.
  const dem::StepStats stats0 = sim.world.stats;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    sim.run(&obs);
  } catch (const dem::UnstableRun& e) {
    out.note(e.what());
    const std::string good = out.checkpoints_written() > 0 ? out.checkpoint_path() : a.resume;
    throw Exit(Unstable, std::string(e.what()) + (good.empty() ? "; this run wrote no checkpoint"
                                                               : "; the last checkpoint, " + good +
                                                                     ", holds the last state that passed the guard"),
               true);  // the guard's finding is every rank's (Simulation::check_stability)
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  g_stop = nullptr;
  const dem::World& w = sim.world;
  const std::int64_t steps = w.step_count - step0;
  // The ranks' shares (a decomposed run): grains, ghosts and time, gathered for rank 0's lines.
  const std::int64_t grains_total = w.total(static_cast<std::int64_t>(w.owned()));
  std::vector<std::vector<char>> shares;
  {
    const dem::World::DomainShare s = w.domain_share();
    const double mine[8] = {double(s.grains), double(s.ghosts), double(s.migrated), s.exchange_seconds, secs,
                            double(comm.stats().bytes), double(comm.stats().messages), double(s.balances)};
    std::vector<char> b(sizeof mine);
    std::memcpy(b.data(), mine, sizeof mine);
    comm.allgather(b, shares);
  }
  // Everything below is collective (measurements) or rank 0's printing.
  std::ostringstream cout;
  cout << "grains run: " << steps << " steps of " << grains_total << " particles in " << std::fixed
            << std::setprecision(2) << secs << " s (" << std::scientific << std::setprecision(3)
            << (secs > 0 ? double(steps) * double(grains_total) / secs : 0.0) << " particle-steps/s, "
            << omp_get_max_threads() << " thread(s)" << (comm.size() > 1 ? " x " + std::to_string(comm.size()) + " MPI ranks" : "")
            << "), dt " << w.opt.dt << "\n";
  if (comm.size() > 1)
    for (int r = 0; r < comm.size(); ++r) {
      cout << std::fixed;
      double v[8];
      std::memcpy(v, shares[static_cast<std::size_t>(r)].data(), sizeof v);
      cout << "  rank " << r << ": " << static_cast<long long>(v[0]) << " grains (" << std::setprecision(1)
           << 100.0 * v[0] / std::max<double>(1.0, double(grains_total)) << " %), " << static_cast<long long>(v[1])
           << " ghosts, " << static_cast<long long>(v[2]) << " migrations, " << std::setprecision(2) << v[3] << " s of "
           << v[4] << " s in exchanges, " << std::scientific << std::setprecision(3) << v[5] << " bytes in "
           << static_cast<long long>(v[6]) << " messages sent, " << static_cast<long long>(v[7]) << " rebalances"
           << std::fixed << "\n";
    }
  const dem::BedMeasure bed = dem::bed_measure(w);
  cout << std::defaultfloat << "  final: t = " << w.time << ", coordination " << w.mean_coordination()
            << ", void ratio " << w.void_ratio() << " (the container's), ";
  if (bed.void_ratio > 0)
    cout << "bed void ratio " << bed.void_ratio << " (below its free surface at z = " << bed.surface << ")\n";
  else
    cout << "no bed (most of the floor's columns hold no grain)\n";
  // Each rank counts its own grains' and pairs' work: the lines below are over every rank.
  const double narrow = double(w.total(w.stats.total_narrow_calls - stats0.total_narrow_calls));
  const double support = double(w.total(w.stats.total_support_calls - stats0.total_support_calls));
  const double touching = double(w.total(w.stats.total_touching - stats0.total_touching));
  const double reused = double(w.total(w.stats.total_reused - stats0.total_reused));
  dem::CarryStats carry = w.carry;
  carry.carried = w.total(carry.carried), carry.checks = w.total(carry.checks);
  carry.over = w.total(carry.over), carry.apart = w.total(carry.apart);
  {
    double m[3] = {carry.max_angle, carry.max_depth_error, carry.max_depth_abs_error};
    w.max_over_ranks(m, 3);
    carry.max_angle = m[0], carry.max_depth_error = m[1], carry.max_depth_abs_error = m[2];
    dem::ExactSum d;
    d.add(carry.depth_sum);
    carry.depth_sum = w.total(d);
  }
  if (touching > 0 && narrow > 0)
    cout << "  support calls per narrow-phase call " << support / narrow << ", per touching contact per step "
              << support / touching << "\n";
  cout << "  neighbour-list rebuilds " << w.stats.rebuilds - stats0.rebuilds << ", spatial sorts "
            << w.stats.sorts - stats0.sorts << "\n";
  if (reused > 0)
    cout << "  shape support points reused from the pairs' caches (contact reuse_tol "
              << w.opt.detector.reuse_tol << "): " << 100.0 * reused / (2.0 * support)
              << " %; pairs solved again exactly: " << contact::counters().reuse_resolves.load() << "\n";
  if (carry.carried + carry.checks > 0)
    cout << "  touching contacts carried between exact solves (contact carry_steps " << w.opt.carry_steps
              << ", carry_tol " << w.opt.carry_tol << "): " << 100.0 * double(carry.carried) / std::max(1.0, touching)
              << " % of contact-steps; at the " << carry.checks << " exact solves that ended carried stretches the normal was within "
              << carry.max_angle << " rad and the depth within " << carry.max_depth_error << " of the exact ones ("
              << carry.depth_error_of_mean_depth() << " of their mean depth), "
              << carry.over << " beyond carry_tol, " << carry.apart << " carried overlaps that were none\n";
  if (a.profile) {
    double total = 0;
    for (double s : w.profile.seconds) total += s;
    cout << "profile (" << total << " s in the step):\n";
    for (int k = 0; k < dem::Profile::kSlots; ++k)
      cout << "  " << std::left << std::setw(26) << dem::Profile::slot_name(k) << std::right << std::fixed
                << std::setprecision(4) << std::setw(10) << w.profile.seconds[k] << " s  " << std::setprecision(1)
                << std::setw(5) << (total > 0 ? 100 * w.profile.seconds[k] / total : 0) << " %\n";
    for (const auto& [name, s] : w.profile.effect_seconds)
      cout << "  effect " << std::left << std::setw(19) << name << std::right << std::fixed << std::setprecision(4)
                << std::setw(10) << s << " s\n";
    cout << std::defaultfloat;
  }
  cout << "outputs in " << std::filesystem::absolute(dir).lexically_normal().string()
            << " (series.csv, coordination.csv, log.txt, checkpoint.bin" << (scene.output.vtk_every > 0 ? ", vtk/" : "")
            << ")\n";
  if (root) std::cout << cout.str() << std::flush;
  if (sim.stop_requested) throw Exit(PartialFailure, "interrupted; resume with --resume " + out.checkpoint_path(), true);
}

void setup(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  app.add_option("scene", a->scene, "scene file (TOML, see docs/scene.md)")->required();
  app.add_flag("--profile", a->profile, "print the time per phase and per effect");
  app.add_option("--threads", a->threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)");
  app.add_option("-o,--out", a->out, "run folder (default: the scene's output.dir, else runs/SCENE)");
  CLI::Option* resume = app.add_option("--resume", a->resume, "continue from a checkpoint written by an earlier run of this scene");
  app.add_option("--numerics", a->numerics,
                 "with --resume: whose numerical options ([contact] carry, detector, broad phase) the run goes on with: "
                 "'run' (the checkpoint's, default: a newer build continues the run as it ran) or 'scene' (the scene's "
                 "as this build reads it: a deliberate change from here on)")
      ->check(CLI::IsMember({"run", "scene"}))
      ->needs(resume);
  app.add_flag("--no-progress", a->no_progress, "no progress bar");
  app.add_flag("--no-guard", a->no_guard,
               "run without the stability guard (docs/scene.md): an unstable run then goes on to garbage; for "
               "measuring the guard's cost");
  app.add_option("--set", a->set,
                 "PATH=VALUE: override one value of the scene before it is read, e.g. --set particles[0].count=300 "
                 "--set 'stages[2].effects[0].mode=\"undrained\"' (repeatable; docs/scene.md)");
  app.callback([a] { run(*a); });
}

const Registrar reg("run", "simulate a DEM scene (TOML): stages of effects, CSV/VTK/checkpoint outputs", &setup);

}  // namespace
}  // namespace grains::cli
