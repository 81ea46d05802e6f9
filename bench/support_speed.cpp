// Support evaluations per second, single thread, for the four shape kinds the support
// function distinguishes (sphere and ellipsoid fast paths, the general path for
// superellipsoids and poly-superellipsoids). Directions are random unit vectors drawn
// beforehand; every result is summed into a checksum that is printed, so the compiler
// cannot drop the calls.
//
//   build/bin/bench_support_speed [calls_per_shape] [csv_out]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"

using namespace grains;

int main(int argc, char** argv) {
  const long calls = argc > 1 ? std::atol(argv[1]) : 20000000L;
  const std::string csv = argc > 2 ? argv[2] : "";
  constexpr int ndir = 4096;  // fits in L1/L2 so memory traffic does not dominate
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g;
  std::vector<Vec3> dirs(ndir);
  for (auto& d : dirs) d = Vec3(g(rng), g(rng), g(rng)).normalized();

  struct Case {
    const char* name;
    PolySuperellipsoid shape;
  };
  const Case cases[] = {
      {"sphere", PolySuperellipsoid::sphere(1.0)},
      {"ellipsoid", PolySuperellipsoid::ellipsoid(1.0, 0.7, 0.4)},
      {"superellipsoid", PolySuperellipsoid::superellipsoid(1.0, 0.7, 0.4, 0.6, 1.4)},
      {"poly-superellipsoid", PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4)},
  };
  std::printf("%-22s %14s %12s  %s\n", "shape", "calls/s", "ns/call", "checksum");
  std::ofstream out;
  if (!csv.empty()) {
    out.open(csv);
    out << "shape,calls,seconds,calls_per_second,ns_per_call\n";
  }
  for (const auto& c : cases) {
    Vec3 acc = Vec3::Zero();
    // Warm-up, then the timed loop.
    for (int i = 0; i < ndir; ++i) acc += c.shape.support(dirs[i]);
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < calls; ++i) acc += c.shape.support(dirs[i & (ndir - 1)]);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-22s %14.4g %12.2f  %.6g\n", c.name, calls / s, 1e9 * s / calls, acc.sum());
    if (out) out << c.name << ',' << calls << ',' << s << ',' << calls / s << ',' << 1e9 * s / calls << '\n';
  }
  return 0;
}
