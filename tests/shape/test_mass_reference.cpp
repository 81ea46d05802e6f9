// The closed-form mass properties against the reference values of
// ../shared/reference/poly-superellipsoid.md and the analytic limits.
#include <gtest/gtest.h>

#include <cmath>

#include "grains/shape/mass_properties.h"

using namespace grains;

TEST(MassReference, SharedDocumentValues) {
  const auto s = PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4);
  const auto p = mass_properties(s, 1.0);
  auto rel = [](double a, double b) { return std::abs(a - b) / std::abs(b); };
  EXPECT_LT(rel(p.volume, 4.583456673157557), 1e-9);
  const Vec3 xc(0.19152246, -0.76608986, -0.38400269);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.mass_centre[i], xc[i], 1e-8);
  const double ref[3][3] = {{3.20984147, -0.01487032, -0.04650903},
                            {-0.01487032, 1.46574095, 0.18603612},
                            {-0.04650903, 0.18603612, 2.82984268}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(p.inertia(i, j), ref[i][j], 1e-8) << i << "," << j;
}

TEST(MassReference, SphereVolume) {
  const auto p = mass_properties(PolySuperellipsoid::sphere(1.0));
  EXPECT_NEAR(p.volume, 4.0 * M_PI / 3.0, 1e-12);
  EXPECT_NEAR(p.inertia(0, 0), 0.4 * p.mass, 1e-12);
  EXPECT_NEAR(p.inertia(0, 1), 0.0, 1e-15);
}

TEST(MassReference, BoxAndOctahedronLimits) {
  EXPECT_NEAR(mass_properties(PolySuperellipsoid::superellipsoid(1, 1, 1, 1e-4, 1e-4)).volume, 8.0, 1e-2);
  EXPECT_NEAR(mass_properties(PolySuperellipsoid::superellipsoid(1, 1, 1, 1.9999, 1.9999)).volume, 4.0 / 3.0, 1e-3);
}
