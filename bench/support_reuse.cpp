// What the support reuse (contact::Options::reuse_tol, scene `[contact] reuse_tol`) costs
// in accuracy and saves in time, on a settled packing from a scene and its checkpoint.
//   build/bin/bench_support_reuse SCENE.toml CHECKPOINT [steps] [tol ...]
// (defaults: 3000 steps; tol 0 1e-6 1e-5 1e-4 1e-3 1e-2). Environment: REPEAT (timing
// passes), CSV (rows), SET (further scene overrides, ';'-separated, e.g.
// "contact.eps_m=1e-5"), ACCURACY=0 (no accuracy pass: its columns print as zero), THREADS
// (default 1; with more the CPU time sums the threads': for instruction counts per thread
// under callgrind, not for timing).
// For each tolerance, from the same checkpoint:
//   timing    the steps run on one thread, best of $REPEAT passes (default 3: the fastest
//             pass is the one least disturbed on a shared machine): process CPU time per
//             particle-step, the share of shape support points reused, the share of
//             narrow-phase calls solved a second time exactly (bound too large for the
//             depth found, or separated);
//   accuracy  the same steps again; after every step each touching non-spherical pair's depth
//             d is compared (1) with the exact depth along the same normal (exact support
//             points: what the reuse changed, "reuse err": median, p99, max of |d - h| / d, and
//             the pairs beyond reuse_tol x d; the plane walls' contacts likewise, on the
//             line under the row), and (2) with an exact re-solve from that
//             normal (reuse off, same poses: "re-solve err", which also holds the detector's
//             own spread: a re-solve may stop at another normal within eps_m / eps_t).
// Under each row: support calls per contact ("calls/c" in the row) come with the detector's
// rare-event counters since the start (second starts, GJK fallbacks, ...).
// Prints one row per tolerance and writes the rows as CSV to the path in $CSV (if set).
// Commands and figures: bench/contact.md ("Support reuse").
#include <omp.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include "grains/contact/contact.h"
#include "grains/checkpoint/checkpoint.h"
#include "grains/scene/scene.h"

using namespace grains;
using namespace grains::dem;

namespace {

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Loads the scene with the tolerance and the checkpoint (any scene hash: the override
// changes it), and makes the current stage stop `steps` steps from here.
Scene prepare(const std::string& scene, const std::string& ckpt, double tol, std::int64_t steps) {
  char o[64];
  std::snprintf(o, sizeof o, "contact.reuse_tol=%.17g", tol);
  std::vector<std::string> sets{o};
  // $SET: further overrides, ';'-separated (e.g. "contact.eps_m=1e-4"), for the sweeps of
  // the other detector tolerances on the same packing.
  if (const char* extra = std::getenv("SET")) {
    std::string e = extra;
    for (std::size_t a = 0; a <= e.size();) {
      const std::size_t b = std::min(e.find(';', a), e.size());
      if (b > a) sets.push_back(e.substr(a, b - a));
      a = b + 1;
    }
  }
  Scene sc = load_scene(scene, sets);
  load_checkpoint(ckpt, sc.sim, 0);
  Stage& st = sc.sim.stages[sc.sim.stage_index];
  st.stop = StopCondition{};
  st.stop.steps = sc.sim.stage_step + steps;
  sc.sim.stages.resize(sc.sim.stage_index + 1);  // nothing after these steps
  return sc;
}

struct Errors : Observer {
  double tol = 0;
  contact::Options exact;
  std::vector<double> rel;    // re-solve: relative depth errors
  std::vector<double> reuse;  // same normal: relative depth errors
  double max_angle = 0;
  long over = 0, checked = 0, phantom = 0;
  // Plane walls: the depth used (twice the stored contact point's depth below the plane)
  // against the exact support's.
  double wall_max = 0;
  long wall_checked = 0, wall_over = 0;
  void stepped(const World& w, const Stage&, int, std::int64_t) override {
    const std::size_t n = w.particles().size();
    for (std::size_t wi = 0; wi < w.walls().size(); ++wi) {
      const Wall& W = w.wall(wi);
      if (W.kind != Wall::Kind::Plane) continue;
      for (std::size_t k = 0; k < n; ++k) {
        if (!w.plane_contacts().touching[wi * n + k] || w.shape_of(k).sphere) continue;
        const PosedShape a = w.posed(k);
        const double h = contact::collide_plane(a, W.point, W.normal).depth;
        const double e = std::abs(w.plane_contact_depth(wi, k) - h);
        ++wall_checked;
        wall_max = std::max(wall_max, e / h);
        if (e > tol * h + 1e-12 * a.shape->max_radius()) ++wall_over;
      }
    }
    const PairStore& ps = w.pairs();
    for (std::size_t k = 0; k < ps.size(); ++k) {
      const std::uint32_t i = ps.i[k], j = ps.j[k];
      if (w.shape_of(i).sphere && w.shape_of(j).sphere) continue;
      if (!ps.touching[k]) continue;
      const PosedShape a = w.posed(i), b = w.posed(j);
      const Vec3& c = ps.normal[k];
      const double h = contact::support_overlap(a, b, c);
      const double size = a.shape->max_radius() + b.shape->max_radius();
      const double eu = std::abs(ps.depth[k] - h);
      reuse.push_back(eu / ps.depth[k]);
      if (eu > tol * ps.depth[k] + 1e-12 * size) ++over;
      Vec3 warm = ps.normal[k];
      const contact::Result r = contact::collide_unfiltered(a, b, exact, &warm);
      ++checked;
      if (!r.touching || !(r.depth > 0)) {
        ++phantom;  // touching with reuse, apart exactly
        continue;
      }
      const double e = std::abs(ps.depth[k] - r.depth) / r.depth;
      rel.push_back(e);
      const double cosine = std::clamp(r.normal.dot(c), -1.0, 1.0);
      max_angle = std::max(max_angle, std::acos(cosine));
    }
  }
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size())))];
}

int run(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SCENE.toml CHECKPOINT [steps] [tol ...]\n", argv[0]);
    return 2;
  }
  const std::string scene = argv[1], ckpt = argv[2];
  const std::int64_t steps = argc > 3 ? std::atoll(argv[3]) : 3000;
  if (steps < 1) {
    std::fprintf(stderr, "bench_support_reuse: steps '%s' must be a positive integer\n", argv[3]);
    return 2;
  }
  std::vector<double> tols;
  for (int k = 4; k < argc; ++k) {
    char* end = nullptr;
    const double t = std::strtod(argv[k], &end);
    if (end == argv[k] || *end || !(t >= 0 && t < 1)) {
      std::fprintf(stderr, "bench_support_reuse: tolerance '%s' must be a number in [0, 1)\n", argv[k]);
      return 2;
    }
    tols.push_back(t);
  }
  if (tols.empty()) tols = {0, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2};
  omp_set_num_threads(std::getenv("THREADS") ? std::max(1, std::atoi(std::getenv("THREADS"))) : 1);
  const int repeats = std::getenv("REPEAT") ? std::max(1, std::atoi(std::getenv("REPEAT"))) : 3;
  // The CSV is written to a temporary beside $CSV and renamed at the end: an interrupted
  // bench leaves the previous file.
  const char* csv_path = std::getenv("CSV");
  const std::string csv_tmp = csv_path ? std::string(csv_path) + ".tmp" : std::string();
  std::FILE* csv = nullptr;
  if (csv_path) {
    csv = std::fopen(csv_tmp.c_str(), "w");
    if (!csv) {
      std::fprintf(stderr, "bench_support_reuse: cannot write %s: %s\n", csv_tmp.c_str(), std::strerror(errno));
      return 1;
    }
    std::fprintf(csv, "reuse_tol,steps,particles,cpu_us_per_particle_step,reused_fraction,resolved_fraction,support_calls_per_contact,"
                      "reuse_err_median,reuse_err_p99,reuse_err_max,resolve_err_median,resolve_err_p99,"
                      "resolve_err_max,normal_err_max_rad,checked,over_tol,phantom\n");
  }
  std::printf("%9s %9s %9s %7s %7s %7s | %9s %9s %9s %5s | %9s %9s %9s %9s | %9s %7s\n", "reuse_tol", "p-steps/s",
              "us/p-step", "reused", "again", "calls/c", "reuse med", "reuse p99", "reuse max", "over", "resol med", "resol p99", "resol max", "n_err max",
              "checked", "phantom");
  for (const double tol : tols) {
    double us = INFINITY, reused = 0, resolved = 0, per_contact = 0;
    std::size_t np = 0;
    for (int pass = 0; pass < repeats; ++pass) {
      Scene sc = prepare(scene, ckpt, tol, steps);
      World& w = sc.sim.world;
      np = w.particles().size();
      const StepStats s0 = w.stats;
      const std::int64_t k0 = w.step_count;
      const long r0 = contact::counters().reuse_resolves.load();
      const double c0 = cpu_seconds();
      sc.sim.run();
      const double secs = cpu_seconds() - c0;
      us = std::min(us, 1e6 * secs / (double(w.step_count - k0) * double(np)));
      const double calls = double(w.stats.total_support_calls - s0.total_support_calls);
      reused = calls > 0 ? double(w.stats.total_reused - s0.total_reused) / (2 * calls) : 0;
      const double narrow = double(w.stats.total_narrow_calls - s0.total_narrow_calls);
      const double touching = double(w.stats.total_touching - s0.total_touching);
      per_contact = touching > 0 ? calls / touching : 0;
      resolved = narrow > 0 ? double(contact::counters().reuse_resolves.load() - r0) / narrow : 0;
    }
    Errors err;
    err.tol = tol;
    // ACCURACY=0: timing only (e.g. for callgrind instruction counts of the step alone).
    const char* acc = std::getenv("ACCURACY");
    if (!acc || std::strcmp(acc, "0") != 0) {
      Scene sc = prepare(scene, ckpt, tol, steps);
      err.exact = sc.sim.world.opt.detector;
      err.exact.reuse_tol = 0;
      sc.sim.run(&err);
    }
    auto top = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
    const double umed = quantile(err.reuse, 0.5), up99 = quantile(err.reuse, 0.99), umax = top(err.reuse);
    const double med = quantile(err.rel, 0.5), p99 = quantile(err.rel, 0.99), mx = top(err.rel);
    std::printf("%9.0e %9.3e %9.4f %6.1f%% %6.2f%% %7.3f | %9.2e %9.2e %9.2e %5ld | %9.2e %9.2e %9.2e %9.2e | %9ld %7ld\n",
                tol, 1.0 / us * 1e6, us, 100 * reused, 100 * resolved, per_contact, umed, up99, umax, err.over, med, p99, mx, err.max_angle, err.checked,
                err.phantom);
    {
      const contact::Counters& k = contact::counters();
      std::printf("          wall contacts checked %ld, reuse err max %.2e, over %ld\n", err.wall_checked, err.wall_max, err.wall_over);
      std::printf("          counters since start: second starts %ld, LM restarts %ld, GJK fallbacks %ld, solved again %ld, not converged %ld\n",
                  k.second_starts.load(), k.lm_restarts.load(), k.gjk_fallbacks.load(), k.reuse_resolves.load(), k.not_converged.load());
    }
    std::fflush(stdout);
    if (csv)
      std::fprintf(csv, "%.3g,%lld,%zu,%.6g,%.6g,%.6g,%.4g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%ld,%ld,%ld\n", tol,
                   static_cast<long long>(steps), np, us, reused, resolved, per_contact, umed, up99, umax, med, p99, mx, err.max_angle,
                   err.checked, err.over, err.phantom);
  }
  if (csv) {
    const bool ok = std::fclose(csv) == 0;
    if (!ok || std::rename(csv_tmp.c_str(), csv_path) != 0) {
      std::fprintf(stderr, "bench_support_reuse: cannot write %s: %s\n", csv_path, std::strerror(errno));
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    // Scene and checkpoint errors name their file (and line or key).
    std::fprintf(stderr, "bench_support_reuse: %s\n", e.what());
    return 2;
  }
}
