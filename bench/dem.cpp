// DEM engine throughput on settled packings: particle-steps per second for spheres and
// poly-superellipsoids, one and two threads, grid vs sweep-and-prune, with the profile of
// the step (broad phase, contacts, integration) and support calls per contact per step.
//   build/bin/bench_dem [N] [steps]    (defaults 1000 particles, 2000 timed steps)
// Writes bench/results/dem/throughput.csv. Commands and figures: bench/dem.md.
#include <omp.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "grains/scene/scene.h"

using namespace grains::dem;

namespace {

std::string scene_text(int n, bool poly, bool hertz, const char* broad) {
  // A cube sized for a loose random placement; gravity and local damping settle it.
  std::ostringstream s;
  const double side = poly ? 0.62 * std::cbrt(n / 1000.0) : 0.55 * std::cbrt(n / 1000.0);
  const double tall = poly ? 4.5 : 3.0, fill = poly ? 3.5 : 2.2;
  s << "[domain]\nmin = [0, 0, 0]\nmax = [" << side << ", " << side << ", " << tall * side << "]\n"
    << "[time]\ndt = " << (hertz ? "\"auto\"" : "2e-5") << "\n"
    << "[contact]\nmodel = \"" << (hertz ? "hertz" : "linear") << "\"\nbroad_phase = \"" << broad << "\"\n"
    << "[[materials]]\nname = \"g\"\ndensity = 2650\nkn = 1e5\nkt = 7e4\nfriction = 0.3\nyoungs = 5e7\npoisson = 0.3\n"
    << "restitution = 0.5\n"
    << "[[walls]]\ntype = \"box\"\nmin = [0, 0, 0]\nmax = [" << side << ", " << side << ", " << tall * side << "]\n"
    << "[[particles]]\ncount = " << n << "\nplacement = \"random\"\nseed = 5\n"
    << "region = { min = [0, 0, 0], max = [" << side << ", " << side << ", " << fill * side << "] }\n";
  if (poly)
    // LIGGGHTS' superquadric bench: blockiness 4 (e = 0.5), axes 1 : 1.5 : 2; here with
    // eccentricities too (poly-superellipsoids), the same size as the spheres.
    s << "shape = { kind = \"poly_superellipsoid\", e1 = [0.5, 0.5], e2 = [0.5, 0.5], lx = 0.04, ly_ratio = 1.5, "
         "lz_ratio = 2.0, ex = [0.3, 0.7], ey = [0.3, 0.7], ez = [0.3, 0.7], diameter = 0.05 }\n";
  else
    s << "shape = { kind = \"sphere\", radius = 0.025 }\n";
  s << "[[effects]]\ntype = \"gravity\"\n[[effects]]\ntype = \"local_damping\"\nalpha = 0.3\n"
    << "[[stages]]\nname = \"settle\"\nstop = { steps = 1 }\n[output]\nprogress = false\n";
  return s.str();
}

struct Result {
  double rate, seconds, support_per_contact, contacts_per_particle;
  Profile prof;
};

// Settles the packing (once per configuration), then times `steps` more steps.
Result measure(Scene& sc, int threads, std::int64_t steps) {
  omp_set_num_threads(threads);
  Simulation& sim = sc.sim;
  sim.stages[0].stop.steps = steps;
  sim.stage_index = 0;
  sim.stage_step = 0;
  World& w = sim.world;
  w.profile = Profile{};
  w.profile.enabled = true;
  const StepStats s0 = w.stats;
  // Process CPU time, not wall time: this machine is shared (load ~15 on 2 cores), and the
  // CPU time of a one-thread run is what one core costs. Two-thread runs report wall time.
  auto cpu = [] {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  };
  const double c0 = cpu();
  const auto t0 = std::chrono::steady_clock::now();
  sim.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double secs = threads == 1 ? cpu() - c0 : wall;
  Result r;
  r.seconds = secs;
  r.rate = double(steps) * double(w.particles().size()) / secs;
  const double touch = double(w.stats.total_touching - s0.total_touching);
  r.support_per_contact = touch > 0 ? double(w.stats.total_support_calls - s0.total_support_calls) / touch : 0;
  r.contacts_per_particle = touch / double(steps) / double(w.particles().size());
  r.prof = w.profile;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 1000;
  const std::int64_t steps = argc > 2 ? std::atoll(argv[2]) : 2000;
  const std::int64_t settle = argc > 3 ? std::atoll(argv[3]) : 30000;
  std::filesystem::create_directories(std::string(GRAINS_SOURCE_DIR) + "/bench/results/dem");
  std::ofstream csv(std::string(GRAINS_SOURCE_DIR) + "/bench/results/dem/throughput.csv");
  csv << "shape,law,broad_phase,threads,particles,steps,particle_steps_per_s,contacts_per_particle,"
         "support_calls_per_contact_step,broad_s,contacts_s,integration_s,other_s\n";
  std::printf("%-7s %-6s %-5s %3s %10s %9s %9s %8s %8s %8s\n", "shape", "law", "broad", "thr", "p-steps/s", "Z/2",
              "supp/c", "broad%", "cont%", "integ%");
  for (const bool poly : {false, true})
    for (const bool hertz : {false, true})
      for (const char* broad : {"grid", "sap"}) {
        if (hertz && std::string(broad) == "sap") continue;
        if (poly && (hertz || std::string(broad) == "sap")) continue;  // the sphere runs answer those
        Scene sc = load_scene_text(scene_text(n, poly, hertz, broad), "bench.toml");
        // Settle: gravity + damping until the packing is at rest.
        omp_set_num_threads(1);
        sc.sim.stages[0].stop.steps = settle;
        sc.sim.run();
        for (const int threads : {1, 2}) {
          if (std::string(broad) == "sap" && threads == 2) continue;
          const Result r = measure(sc, threads, steps);
          const auto& s = r.prof.seconds;
          const double total = [&] {
            double t = 0;
            for (double x : s) t += x;
            return t;
          }();
          const double broad_s = s[Profile::Broad];
          const double cont = s[Profile::Contacts] + s[Profile::Reduce];
          const double integ = s[Profile::KickDrift] + s[Profile::Kick2];
          std::printf("%-7s %-6s %-5s %3d %10.3e %9.2f %9.2f %8.1f %8.1f %8.1f\n", poly ? "poly" : "sphere",
                      hertz ? "hertz" : "linear", broad, threads, r.rate, r.contacts_per_particle, r.support_per_contact,
                      100 * broad_s / total, 100 * cont / total, 100 * integ / total);
          csv << (poly ? "poly" : "sphere") << "," << (hertz ? "hertz" : "linear") << "," << broad << "," << threads << ","
              << n << "," << steps << "," << r.rate << "," << r.contacts_per_particle << "," << r.support_per_contact << ","
              << broad_s << "," << cont << "," << integ << "," << total - broad_s - cont - integ << "\n";
          std::fflush(stdout);
        }
      }
  return 0;
}
