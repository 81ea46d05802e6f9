// Surface area quadrature against exact areas (sphere, ellipsoids by elliptic integrals,
// poly-ellipsoids by octant sums) and the box / octahedron limits.
#include <gtest/gtest.h>

#include <cmath>

#include "grains/shape/mesh.h"
#include "grains/shape/surface.h"
#include "shape_test_util.h"

using namespace grains;

namespace {

// Exact ellipsoid area (Legendre): a >= b >= c, cos(phi) = c/a,
// k^2 = a^2 (b^2 - c^2) / (b^2 (a^2 - c^2)).
double ellipsoid_area(double a, double b, double c) {
  double r[3] = {a, b, c};
  std::sort(r, r + 3, std::greater<double>());
  a = r[0], b = r[1], c = r[2];
  if (a - c < 1e-14 * a) return 4 * M_PI * a * a;
  const double phi = std::acos(c / a);
  const double k = std::sqrt(a * a * (b * b - c * c) / (b * b * (a * a - c * c)));
  const double sp = std::sin(phi), cp = std::cos(phi);
  return 2 * M_PI * c * c + 2 * M_PI * a * b / sp * (std::ellint_2(k, phi) * sp * sp + std::ellint_1(k, phi) * cp * cp);
}

}  // namespace

TEST(SurfaceArea, Sphere) {
  for (double r : {1e-3, 1.0, 7.5, 1e5}) {
    const auto a = surface_area_estimate(PolySuperellipsoid::sphere(r));
    EXPECT_NEAR(a.area, 4 * M_PI * r * r, 1e-11 * 4 * M_PI * r * r) << r;
    EXPECT_TRUE(a.converged);
  }
}

TEST(SurfaceArea, EllipsoidsAgainstEllipticIntegrals) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0.05, 5.0);
  for (int n = 0; n < 20; ++n) {
    const double a = u(rng), b = u(rng), c = u(rng);
    const double want = ellipsoid_area(a, b, c);
    const auto got = surface_area_estimate(PolySuperellipsoid::ellipsoid(a, b, c));
    EXPECT_NEAR(got.area, want, 1e-10 * want) << a << " " << b << " " << c;
    EXPECT_LE(got.error_estimate, 1e-10 * want);
  }
}

TEST(SurfaceArea, PolyEllipsoidIsTheSumOfItsOctants) {
  const std::array<double, 6> r = {1.0, 0.5, 0.5, 2.5, 0.5, 1.7};  // the paper's Fig. 2 shape
  double want = 0;
  for (int o = 0; o < 8; ++o) want += ellipsoid_area(r[o & 1], r[2 + ((o >> 1) & 1)], r[4 + ((o >> 2) & 1)]) / 8;
  const auto got = surface_area_estimate(PolySuperellipsoid(r, 1.0, 1.0));
  EXPECT_NEAR(got.area, want, 1e-10 * want);
}

TEST(SurfaceArea, BoxAndOctahedronLimits) {
  // Box 2a x 2b x 2c: 8 (ab + bc + ca); octahedron: 8 triangles of area
  // |(a,-b,0) x (a,0,-c)| / 2 = sqrt(b^2c^2 + a^2c^2 + a^2b^2) / 2. The rounding defect of a
  // superellipsoid shrinks like e, so the limits are approached from below.
  const double a = 1, b = 2, c = 0.5;
  const double box = 8 * (a * b + b * c + c * a), oct = 4 * std::sqrt(b * b * c * c + a * a * c * c + a * a * b * b);
  double last = 0;
  for (double e : {0.2, 0.1, 0.05, 0.02}) {
    const auto s = surface_area_estimate(PolySuperellipsoid::superellipsoid(a, b, c, e, e));
    EXPECT_TRUE(s.converged) << e;
    EXPECT_LT(s.area, box);
    EXPECT_GT(s.area, last);
    EXPECT_LT(box - s.area, 1.5 * e * box) << e;
    last = s.area;
  }
  last = 1e300;
  for (double e : {1.8, 1.9, 1.95, 1.98}) {
    const auto s = surface_area_estimate(PolySuperellipsoid::superellipsoid(a, b, c, e, e));
    EXPECT_TRUE(s.converged) << e;
    EXPECT_GT(s.area, oct);
    EXPECT_LT(s.area, last);
    EXPECT_LT(s.area - oct, 1.0 * (2 - e) * oct) << e;
    last = s.area;
  }
}

TEST(SurfaceArea, ConvergedForRandomShapesAndMatchesFineMeshes) {
  // The fine mesh's area converges to the true area from below (inscribed polyhedron); the
  // quadrature must sit just above the finest mesh and above every coarser one.
  std::mt19937_64 rng(32);
  for (int n = 0; n < 8; ++n) {
    const auto s = test::random_shape(rng, 0.1, 5.0, 0.1, 1.9);
    const auto q = surface_area_estimate(s);
    EXPECT_TRUE(q.converged) << s.e1() << "," << s.e2();
    EXPECT_LE(q.error_estimate, 1e-10 * q.area);
    double prev = 0;
    for (int res : {8, 24, 64}) {
      const double m = mesh_area(surface_mesh(s, res));
      EXPECT_LT(m, q.area * (1 + 1e-12)) << res;
      EXPECT_GT(m, prev) << res;
      prev = m;
    }
    EXPECT_NEAR(prev, q.area, 4e-3 * q.area) << s.e1() << "," << s.e2();
  }
}

TEST(SurfaceArea, CubeMapPointsAreOnTheSurface) {
  std::mt19937_64 rng(33);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n = 0; n < 30; ++n) {
    const auto s = test::random_shape(rng, 0.05, 5.0, 0.02, 1.98);
    for (int k = 0; k < 100; ++k) {
      Vec3 q(u(rng), u(rng), u(rng));
      q[k % 3] = k % 2 ? 1.0 : -1.0;
      EXPECT_NEAR(s.inside_outside(cube_map_point(s, q)), 1.0, 1e-12);
    }
  }
}
