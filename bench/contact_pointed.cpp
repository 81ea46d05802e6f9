// Shallow overlaps of pointed grains against a bound that needs no oracle (bench/contact.md,
// "Cold starts on pointed shapes"): B's support point along -n is put delta inside A's
// support point along n, so translating B by delta n separates the pair (depth <= delta),
// and h_C(n) = delta (depth = delta when n is a common normal). Counts answers deeper than
// delta, for a cold start with and without Options::cold_multistart and for a DEM-like warm
// approach (40 steps from a gap of delta to the overlap, warm-started, single start).
//   bench_contact_pointed [PAIRS] [SEED]
// prints one row per (exponent range, delta, mode).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "grains/contact/contact.h"
#include "grains/shape/posed_shape.h"

using namespace grains;

namespace {

struct Row {
  int pairs = 0, touching = 0, above_1e4 = 0, above_1pc = 0;
  long long calls = 0;
  double worst = 0, seconds = 0;
};

enum class Mode { Cold, ColdSingle, WarmApproach };

Row run(double e_lo, double e_hi, double rel, Mode mode, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const Vec3 zero = Vec3::Zero();
  Row row;
  contact::Options opt;
  opt.cold_multistart = mode == Mode::Cold;
  for (int t = 0; t < n; ++t) {
    auto shape = [&] {
      std::array<double, 6> r;
      for (double& v : r) v = 0.3 + 0.7 * U(rng);
      return PolySuperellipsoid(r, e_lo + (e_hi - e_lo) * U(rng), e_lo + (e_hi - e_lo) * U(rng));
    };
    const PolySuperellipsoid sa = shape(), sb = shape();
    auto rot = [&] { return Quat(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized(); };
    const Quat qa = rot(), qb = rot();
    Vec3 nrm(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
    nrm.normalize();
    // Geometric centres at the positions (mass centre argument zero): the bound is geometric.
    const PosedShape a(sa, zero, zero, qa), b0(sb, zero, zero, qb);
    const double delta = rel * (sa.max_radius() + sb.max_radius());
    const Vec3 touch = a.support(nrm) - b0.support(-nrm);  // B's position at zero gap along nrm
    const auto t0 = std::chrono::steady_clock::now();
    contact::Result r;
    if (mode == Mode::WarmApproach) {
      const int steps = 40;
      Vec3 warm = Vec3::Zero();
      for (int k = 0; k <= steps; ++k) {
        const PosedShape bk(sb, zero, touch + delta * (1.0 - 2.0 * k / steps) * nrm, qb);
        r = contact::collide_unfiltered(a, bk, opt, &warm);
        row.calls += r.support_calls;
      }
    } else {
      r = contact::collide_unfiltered(a, PosedShape(sb, zero, touch - delta * nrm, qb), opt);
      row.calls += r.support_calls;
    }
    row.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++row.pairs;
    if (!r.touching) continue;
    ++row.touching;
    const double excess = r.depth / delta - 1;
    row.worst = std::max(row.worst, excess);
    row.above_1e4 += excess > 1e-4;
    row.above_1pc += excess > 1e-2;
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 3;
  std::printf("| e range | delta / size | start | pairs | touching | > delta (1 + 1e-4) | > 1.01 delta | worst | calls per pair | us per pair |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  const std::array<std::array<double, 2>, 3> ranges{{{1.2, 1.4}, {1.4, 1.95}, {0.1, 1.95}}};
  for (const auto& e : ranges)
    for (const double rel : {1e-6, 1e-3, 1e-2})
      for (const Mode m : {Mode::ColdSingle, Mode::Cold, Mode::WarmApproach}) {
        // The warm approach is 41 solves per pair: a tenth of the pairs.
        const Row r = run(e[0], e[1], rel, m, m == Mode::WarmApproach ? std::max(1, n / 10) : n, seed);
        const char* name = m == Mode::Cold ? "cold (default)" : m == Mode::ColdSingle ? "cold, single start" : "warm approach, single start";
        std::printf("| [%.1f, %.2f] | %.0e | %s | %d | %d | %d | %d | %+.2e | %.1f | %.1f |\n", e[0], e[1], rel, name, r.pairs,
                    r.touching, r.above_1e4, r.above_1pc, r.worst, double(r.calls) / r.pairs, 1e6 * r.seconds / r.pairs);
        std::fflush(stdout);
      }
}
