// The constants of support reuse's face test (libshape/src/contact/detail.h, ReuseWindow):
// how far the Taylor expansion of a shape's support map at a cached direction u0 is off,
// for directions near a face (components of u0 down to 1e-14) whose small components change
// by a large relative amount, against the bounds the reuse tests use.
//   build/bin/bench_reuse_faces [samples per group]     (default 1e6)
// Per exponent group: random shapes (radii 0.5-2, eccentricities 0.25-0.75), unit u0 with
// 0-2 components set to +-10^U(-14, -1), each component changed by a relative
// 10^U(-6, -0.6) (small ones) or 10^U(-6, -2) (the others), samples with a relative change
// above rho_cap = 0.1 / (1 + k) dropped (the face test's cap; k = e / (2 - e), e = the larger
// exponent). Printed: the largest and the 99.999th-percentile ratio of the depth error
// |u . x_T - h(u)| to the share-weighted bound coef x sum s_i rho_i^2 (s_i = u0_i x0_i / h0)
// and to the plain bound coef x rho^2; the largest ratio of the point's error |x_T - x(u)|
// (largest component) to max rho_i |x0_i| (for shapes with one exponent on each side of 1:
// to the wider bound max(max rho_i |x0_i|, rho x the largest off-axis |x0_i|)). A floor of 1e-13 x the largest radius is added to
// each bound (the exact evaluation's own rounding: below it ratios mean nothing).
// Commands and figures: bench/contact.md ("Support reuse near faces").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "grains/contact/support_map.h"
#include "grains/contact/validation.h"

using namespace grains;
using namespace grains::contact;

int main(int argc, char** argv) {
  const long samples = argc > 1 ? std::atol(argv[1]) : 1000000;
  if (samples < 1000) {
    std::fprintf(stderr, "bench_reuse_faces: samples '%s' must be an integer >= 1000\n", argv[1]);
    return 2;
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  struct Group {
    const char* name;
    double lo, hi;
  };
  const Group groups[] = {{"blocky", 0.1, 0.2},       {"box-like", 0.4, 0.6},     {"round", 0.9, 1.0},
                          {"mixed e <= 1", 0.1, 1.0}, {"pointed", 1.3, 1.5},      {"mixed e >= 1", 1.0, 1.95},
                          {"across 1", 0.5, 1.5},     {"mixed all", 0.1, 1.9}};
  std::printf("%-13s %-11s %9s | %10s %10s | %10s | %10s %10s   (the face test's factors: 4; 5 and 10)\n", "group", "e1, e2",
              "samples", "depth/share", "p99.999", "depth/plain", "point/face", "across 1");
  for (const Group& g : groups) {
    validation::ShapeRanges r;
    r.e_lo = g.lo, r.e_hi = g.hi;
    r.l_lo = 0.5, r.l_hi = 2.0;
    r.ecc_lo = 0.25, r.ecc_hi = 0.75;
    std::vector<double> share_ratio;
    share_ratio.reserve(samples);
    double plain_max = 0, point_max = 0, across_max = 0;
    const int per_shape = 500;
    while (static_cast<long>(share_ratio.size()) < samples) {
      const PolySuperellipsoid A = validation::random_shape(r, rng);
      const double e = std::max(A.e1(), A.e2()), k = e / (2 - e);
      const double coef = 0.5 * (1 + k) * (1 + k) * A.max_radius();  // support_reuse_coefficient
      const double cap = 0.1 / (1 + k), floor = 1e-13 * A.max_radius();
      for (int t = 0; t < per_shape; ++t) {
        Vec3 u0 = validation::random_unit(rng);
        const int tiny = static_cast<int>(U(rng) * 3);
        for (int q = 0; q < tiny; ++q) {
          const int i = static_cast<int>(U(rng) * 3) % 3;
          u0[i] = (u0[i] >= 0 ? 1 : -1) * std::pow(10.0, -14 + 13 * U(rng));
        }
        u0.normalize();
        Vec3 du;
        for (int i = 0; i < 3; ++i) {
          const bool small = std::abs(u0[i]) < 0.1;
          const double rho = std::pow(10.0, small ? -6 + 5.4 * U(rng) : -6 + 4 * U(rng));
          du[i] = (U(rng) < 0.5 ? -1 : 1) * rho * std::abs(u0[i]);
        }
        const Vec3 u = (u0 + du).normalized();
        const Vec3 d = u - u0;
        Vec3 x0, xu;
        Mat3 J0, Ju;
        support_with_jacobian(A, u0, &x0, &J0);
        support_with_jacobian(A, u, &xu, &Ju);
        const Vec3 Jd = J0 * d;
        const Vec3 xT = x0 + Jd - (0.5 * d.dot(Jd)) * u0;  // detail::taylor_support
        const double h0 = u0.dot(x0), E = std::abs(u.dot(xT) - u.dot(xu));
        double share = 0, rmax = 0, point = 0, off = 0;
        int dom;
        u0.cwiseAbs().maxCoeff(&dom);
        for (int i = 0; i < 3; ++i) {
          const double rho = std::abs(d[i]) / std::abs(u0[i]);
          rmax = std::max(rmax, rho);
          share += std::max(u0[i] * x0[i], 0.0) / h0 * rho * rho;
          point = std::max(point, rho * std::abs(x0[i]));
          if (i != dom) off = std::max(off, std::abs(x0[i]));
        }
        // The shape's face bound: across e = 1 the wider one (detail.h, ReuseWindow::across).
        const bool across = !((A.e1() <= 1 && A.e2() <= 1) || (A.e1() >= 1 && A.e2() >= 1));
        if (across) point = std::max(point, rmax * off);
        if (!(rmax <= cap)) continue;
        share_ratio.push_back(E / (coef * share + floor));
        plain_max = std::max(plain_max, E / (coef * rmax * rmax + floor));
        double& pm = across ? across_max : point_max;
        pm = std::max(pm, (xT - xu).cwiseAbs().maxCoeff() / (point + floor));
      }
    }
    std::sort(share_ratio.begin(), share_ratio.end());
    char range[32];
    std::snprintf(range, sizeof range, "[%g, %g]", g.lo, g.hi);
    std::printf("%-13s %-11s %9zu | %10.3g %10.3g | %10.3g | %10.3g %10.3g\n", g.name, range, share_ratio.size(),
                share_ratio.back(), share_ratio[static_cast<std::size_t>(0.99999 * double(share_ratio.size()))], plain_max,
                point_max, across_max);
    std::fflush(stdout);
  }
  return 0;
}
