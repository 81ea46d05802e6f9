// The Sobol generator and the quasi-Monte-Carlo mass properties against the closed form:
// the paper's Fig. 7 protocol (50 random shapes, r in [0.01, 5], e in [0.1, 1.9]) plus
// the products of inertia it omits. Tolerances come from the replicate standard errors.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "grains/shape/quasi_monte_carlo.h"
#include "shape_test_util.h"

using namespace grains;

TEST(Sobol, FirstPointsOfThePlainSequence) {
  // Joe-Kuo direction numbers, Gray-code order (the values every Sobol implementation with
  // these direction numbers produces).
  const double want[8][3] = {{0, 0, 0},           {0.5, 0.5, 0.5},     {0.75, 0.25, 0.25},  {0.25, 0.75, 0.75},
                             {0.375, 0.375, 0.625}, {0.875, 0.875, 0.125}, {0.625, 0.125, 0.875}, {0.125, 0.625, 0.375}};
  Sobol3 s;
  for (auto& w : want) {
    const auto p = s.next();
    for (int d = 0; d < 3; ++d) EXPECT_EQ(p[d], w[d]);
  }
}

// Number of the first 2^m points in each elementary box of the given per-dimension digit
// counts (k0 + k1 + k2 = m - t): a (t, m, 3)-net puts exactly 2^t points in every box.
static bool is_net(Sobol3 s, int m, int k0, int k1, int k2, int per_box) {
  std::vector<int> count(1u << (k0 + k1 + k2), 0);
  for (std::uint64_t i = 0; i < (1u << m); ++i) {
    const auto p = s.next();
    const unsigned a = static_cast<unsigned>(p[0] * (1u << k0)), b = static_cast<unsigned>(p[1] * (1u << k1)),
                   c = static_cast<unsigned>(p[2] * (1u << k2));
    ++count[(a << (k1 + k2)) | (b << k2) | c];
  }
  for (int c : count)
    if (c != per_box) return false;
  return true;
}

TEST(Sobol, NetPropertyPlainAndScrambled) {
  // Dimensions 1 and 2 form a (0, m, 2)-net; all three a (1, m, 3)-net. Scrambling
  // (linear matrix + digital shift) preserves both.
  for (std::uint64_t seed : {0ull, 1ull, 77ull}) {
    const Sobol3 s = seed == 0 ? Sobol3() : Sobol3(seed);
    const int m = 10;
    for (int k0 = 0; k0 <= m; ++k0) EXPECT_TRUE(is_net(s, m, k0, m - k0, 0, 1)) << "seed " << seed << " k0 " << k0;
    for (int k0 = 0; k0 <= m - 1; ++k0)
      for (int k1 = 0; k0 + k1 <= m - 1; ++k1)
        EXPECT_TRUE(is_net(s, m, k0, k1, m - 1 - k0 - k1, 2)) << "seed " << seed << " " << k0 << "," << k1;
  }
}

TEST(Sobol, ScramblesDiffer) {
  Sobol3 a(1), b(2);
  std::set<double> seen;
  for (int i = 0; i < 16; ++i) {
    const auto p = a.next(), q = b.next();
    EXPECT_NE(p[0], q[0]);
    seen.insert(p[0]);
  }
  EXPECT_EQ(seen.size(), 16u);
}

TEST(Qmc, RejectsBadOptions) {
  const auto s = PolySuperellipsoid::sphere(1);
  EXPECT_THROW(qmc_mass_properties(s, {0, 4, 1, true}), std::invalid_argument);
  EXPECT_THROW(qmc_mass_properties(s, {1024, 0, 1, true}), std::invalid_argument);
  EXPECT_THROW(qmc_mass_properties(s, {1024, 2, 1, false}), std::invalid_argument);
  const auto plain = qmc_mass_properties(s, {1u << 14, 1, 1, false});
  EXPECT_NEAR(plain.properties.volume, 4.0 * M_PI / 3.0, 1e-2);  // 2^14 plain points
  EXPECT_TRUE(std::isinf(plain.volume_error));
}

TEST(Qmc, AgreesWithClosedFormForFiftyRandomShapes) {
  std::mt19937_64 rng(20240607);
  const QmcOptions opt{1u << 13, 16, 99, true};
  double chi2 = 0;
  int terms = 0;
  for (int n = 0; n < 50; ++n) {
    const auto s = test::random_shape(rng);
    const double rho = 2.5;
    const auto exact = mass_properties(s, rho);
    const auto q = qmc_mass_properties(s, opt, rho);
    SCOPED_TRACE(::testing::Message() << "shape " << n << " e1 " << s.e1() << " e2 " << s.e2());
    // 6 sigma of a 15-degree-of-freedom t statistic: ~2e-5 false alarms per comparison; the
    // floor (1e-12 of the scale) only matters for components that vanish identically.
    auto check = [&](double got, double want, double se, double scale, const char* what) {
      EXPECT_NEAR(got, want, 6.0 * se + 1e-12 * scale) << what;
      if (se > 1e-9 * scale) {
        chi2 += (got - want) * (got - want) / (se * se);
        ++terms;
      }
    };
    const double lscale = s.max_radius(), iscale = exact.inertia.diagonal().maxCoeff();
    check(q.properties.volume, exact.volume, q.volume_error, exact.volume, "volume");
    EXPECT_NEAR(q.properties.mass, rho * q.properties.volume, 1e-12 * exact.mass);
    // The standard errors must be useful, not merely loose: well under 1 % of the scale.
    EXPECT_LT(q.volume_error, 3e-3 * exact.volume);
    for (int i = 0; i < 3; ++i) check(q.properties.mass_centre[i], exact.mass_centre[i], q.mass_centre_error[i], lscale, "centre");
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        check(q.properties.inertia(i, j), exact.inertia(i, j), q.inertia_error(i, j), iscale,
              i == j ? "inertia diagonal" : "product of inertia");
        EXPECT_LT(q.inertia_error(i, j), 1e-2 * iscale);
      }
  }
  // Calibration: (error / standard error)^2 averages ~1 if the estimator is unbiased, the
  // closed form is right and the standard errors are honest. A biased formula (e.g. a
  // wrong product of inertia) or overstated errors drive it out of this band.
  ASSERT_GT(terms, 400);
  const double mean_chi2 = chi2 / terms;
  EXPECT_GT(mean_chi2, 0.4);
  EXPECT_LT(mean_chi2, 2.5);
}

TEST(Qmc, ErrorShrinksWithSamples) {
  const auto s = PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4);
  const double v = mass_properties(s).volume;
  const auto coarse = qmc_mass_properties(s, {1u << 10, 16, 5, true});
  const auto fine = qmc_mass_properties(s, {1u << 16, 16, 5, true});
  // Hit-or-miss QMC in 3-D converges at least like N^-1/2 (randomised) and typically near
  // N^-2/3; 64x the samples must cut the standard error by more than 4.
  EXPECT_LT(fine.volume_error, coarse.volume_error / 4.0);
  EXPECT_NEAR(fine.properties.volume, v, 6 * fine.volume_error);
  EXPECT_EQ(fine.evaluations, 16u << 16);
}
