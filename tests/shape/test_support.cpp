// The support function S(n): on the surface, maximal, normal parallel to n, continuous
// across octant boundaries, and robust for every degenerate direction (zero, -0, 1e-17
// residues, 1e-300, huge) for e from 0.05 to 1.95.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "grains/shape/posed_shape.h"
#include "shape_test_util.h"

using namespace grains;

namespace {

std::vector<double> exponents() {
  std::vector<double> e;
  for (double v = 0.05; v < 1.96; v += 0.1) e.push_back(v);
  e.push_back(1.0);
  e.push_back(1.95);
  return e;
}

}  // namespace

TEST(Support, OnTheSurfaceMaximalAndNormalParallel) {
  std::mt19937_64 rng(11);
  for (int n = 0; n < 40; ++n) {
    const auto s = n < 4 ? std::array<PolySuperellipsoid, 4>{PolySuperellipsoid::sphere(1.3),
                                                              PolySuperellipsoid::ellipsoid(1, 0.3, 2),
                                                              PolySuperellipsoid({1, 2, 0.5, 1, 1, 3}, 1, 1),
                                                              PolySuperellipsoid::superellipsoid(1, 2, 3, 0.3, 1.7)}[n]
                         : test::random_shape(rng, 0.1, 3.0, 0.2, 1.8);
    SCOPED_TRACE(::testing::Message() << "shape " << n << " kind " << to_string(s.kind()) << " e " << s.e1() << ","
                                      << s.e2());
    const auto samples = test::dense_surface_samples(s, 30);
    for (int k = 0; k < 100; ++k) {
      const Vec3 u = test::random_unit(rng);
      const Vec3 x = s.support(u);
      ASSERT_TRUE(x.allFinite());
      EXPECT_NEAR(s.inside_outside(x), 1.0, 1e-12);
      // Maximal: no sampled surface point lies further along u (to rounding).
      double best = -1e300;
      for (const Vec3& p : samples) best = std::max(best, u.dot(p));
      EXPECT_GE(u.dot(x), best - 1e-12 * s.max_radius());
      // The surface normal at S(u) is u (away from edges where the normal is ill-defined,
      // the support point has a nonzero component on every axis that u has).
      const Vec3 nrm = s.normal(x);
      EXPECT_GT(nrm.dot(u), 1.0 - 1e-9) << "u " << u.transpose() << " x " << x.transpose();
    }
  }
}

TEST(Support, ScaleInvariantAndOctantCorrect) {
  std::mt19937_64 rng(12);
  for (int n = 0; n < 40; ++n) {
    const auto s = test::random_shape(rng, 0.05, 5.0, 0.05, 1.95);
    for (int k = 0; k < 50; ++k) {
      const Vec3 u = test::random_unit(rng);
      const Vec3 x = s.support(u);
      for (double scale : {1e-300, 1e-150, 1e-20, 3.0, 1e150, 1e300}) {
        const Vec3 y = s.support(scale * u);
        EXPECT_LT((x - y).norm(), 1e-13 * s.max_radius()) << scale;
      }
      for (int i = 0; i < 3; ++i) {
        if (u[i] != 0) {
          EXPECT_EQ(std::signbit(x[i]), std::signbit(u[i]));
        }
      }
    }
  }
}

TEST(Support, ContinuousAcrossOctantBoundaries) {
  // A direction component delta -> 0 from either side of a coordinate plane (where the
  // octant radii switch) must converge to the support of the direction with that component
  // exactly 0. The rate is delta^(e/(2-e)): fast for sharp shapes, slow for blocky ones
  // (a box's support jumps from face centre to edge for any tilt), so the test asks for
  // monotone convergence and closeness at delta = 1e-300, which every e >= 0.05 reaches.
  std::mt19937_64 rng(13);
  for (double e1 : exponents())
    for (double e2 : {0.05, 0.1, 0.6, 1.0, 1.5, 1.9, 1.95}) {
      const PolySuperellipsoid s({1.0, 0.5, 0.7, 2.5, 0.5, 1.7}, e1, e2);
      for (int k = 0; k < 20; ++k) {
        const Vec3 u = test::random_unit(rng);
        for (int axis = 0; axis < 3; ++axis) {
          Vec3 z = u;
          z[axis] = 0.0;
          const Vec3 pz = s.support(z);
          EXPECT_EQ(pz[axis], 0.0);
          for (double side : {1.0, -1.0}) {
            double last = 1e300;
            for (double delta : {1e-2, 1e-4, 1e-8, 1e-16, 1e-32, 1e-64, 1e-128, 1e-300}) {
              Vec3 a = u;
              a[axis] = side * delta;
              const double d = (s.support(a) - pz).norm();
              EXPECT_LE(d, last + 1e-15) << "e " << e1 << "," << e2 << " axis " << axis << " delta " << delta;
              last = d;
            }
            EXPECT_LT(last, 1e-6) << "e " << e1 << "," << e2 << " axis " << axis << " side " << side;
          }
        }
      }
    }
}

TEST(Support, EveryDegenerateDirection) {
  // Components drawn from a set of hard values, all 3^k sign/zero patterns; every e from
  // 0.05 to 1.95 and radii with r+ != r-. Never NaN or inf, on the surface, right octant,
  // and a zero component gives exactly zero.
  const double vals[] = {0.0, -0.0, 1e-300, -1e-300, 1e-17, -1e-17, 4.9e-324, 1e-8, -0.3, 1.0, -1.0, 1e300, -1e300,
                         std::numeric_limits<double>::max(), -std::numeric_limits<double>::min()};
  int checked = 0;
  for (double e1 : exponents())
    for (double e2 : exponents()) {
      const PolySuperellipsoid s({1.0, 0.5, 0.7, 2.5, 0.5, 1.7}, e1, e2);
      for (double x : vals)
        for (double y : vals)
          for (double z : vals) {
            const Vec3 n(x, y, z);
            const Vec3 p = s.support(n);
            ASSERT_TRUE(p.allFinite()) << n.transpose() << " e " << e1 << "," << e2;
            EXPECT_NEAR(s.inside_outside(p), 1.0, 1e-12) << n.transpose() << " e " << e1 << "," << e2;
            for (int i = 0; i < 3 && !n.isZero(0); ++i) {
              if (n[i] == 0) EXPECT_EQ(p[i], 0.0) << n.transpose();
              else if (n[i] > 0) EXPECT_GE(p[i], 0.0) << n.transpose() << " e " << e1 << "," << e2;
              else EXPECT_LE(p[i], 0.0) << n.transpose() << " e " << e1 << "," << e2;
            }
            // The dominant component always wins its own axis: S(n).n is the maximum, so it
            // is at least the value at the axis pole of that component.
            const int big = [&] { int b = 0; for (int i = 1; i < 3; ++i) if (std::abs(n[i]) > std::abs(n[b])) b = i; return b; }();
            if (n[big] != 0) {
              const Vec3 r = s.octant_radii(n);
              const double scale = std::abs(n[big]);
              EXPECT_GE(p.dot(n / scale), r[big] * (std::abs(n[big]) / scale) * (1 - 1e-12)) << n.transpose() << " e " << e1 << "," << e2;
            }
            ++checked;
          }
      // Zero direction: the documented +z pole. NaN and inf never leak.
      EXPECT_EQ(s.support(Vec3::Zero()), Vec3(0, 0, 1.0 * 0.5));
      EXPECT_TRUE(s.support(Vec3(std::nan(""), 1, 0)).allFinite());
      EXPECT_TRUE(s.support(Vec3(INFINITY, -INFINITY, 1)).allFinite());
    }
  EXPECT_GT(checked, 100000);
}

TEST(Support, ExtremeExponentsStayOnSurfaceWithTinyComponents) {
  // The reference code's failure: e >= 1.9 with round-off residues in the direction.
  for (double e : {1.9, 1.95, 1.99, 0.05, 0.01}) {
    const auto s = PolySuperellipsoid::superellipsoid(1.0, 2.0, 0.5, e, e);
    for (const Vec3& n : {Vec3(1, 1e-17, 0), Vec3(1e-17, 1, 1e-17), Vec3(1e-17, 1e-17, -1), Vec3(1, 1, 1e-17),
                          Vec3(0.5, -1e-300, 0.5)}) {
      const Vec3 p = s.support(n);
      EXPECT_NEAR(s.inside_outside(p), 1.0, 1e-12) << e << " " << n.transpose();
      // Against the axis pole: the support value can only be larger.
      for (int i = 0; i < 3; ++i) {
        Vec3 pole = Vec3::Zero();
        pole[i] = std::copysign(s.octant_radii(n)[i], n[i]);
        EXPECT_GE(p.dot(n), pole.dot(n) - 1e-15) << e << " " << n.transpose();
      }
    }
  }
}

TEST(Support, FastPathsAgreeWithTheGeneralPath) {
  // The sphere/ellipsoid shortcuts against the general formula at e = 1 reached through a
  // superellipsoid of e = 1 - tiny (continuous in e).
  std::mt19937_64 rng(14);
  const PolySuperellipsoid fast({1.0, 0.5, 0.7, 2.5, 0.5, 1.7}, 1.0, 1.0);
  const PolySuperellipsoid slow({1.0, 0.5, 0.7, 2.5, 0.5, 1.7}, 1.0 - 1e-12, 1.0 + 1e-12);
  ASSERT_EQ(fast.kind(), ShapeKind::PolyEllipsoid);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 u = test::random_unit(rng);
    EXPECT_LT((fast.support(u) - slow.support(u)).norm(), 1e-9);
  }
  const auto sph = PolySuperellipsoid::sphere(2.0);
  const auto sph_slow = PolySuperellipsoid::superellipsoid(2, 2, 2, 1 - 1e-12, 1 + 1e-12);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 u = test::random_unit(rng);
    EXPECT_LT((sph.support(u) - sph_slow.support(u)).norm(), 1e-9);
  }
}

TEST(Support, PosedWorldSupport) {
  std::mt19937_64 rng(15);
  const PolySuperellipsoid s({1.0, 0.5, 0.7, 2.5, 0.5, 1.7}, 0.6, 1.4);
  const Vec3 xc(0.1, -0.2, 0.3), pos(5, -3, 2);
  const Quat q(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  const PosedShape ps(s, xc, pos, q);
  for (int k = 0; k < 100; ++k) {
    const Vec3 u = test::random_unit(rng);
    const Vec3 w = ps.support(u);
    EXPECT_LT((ps.to_shape(w) - s.support(q.toRotationMatrix().transpose() * u)).norm(), 1e-12);
    EXPECT_LT((w - pos - ps.support_local(u)).norm(), 1e-12);
  }
}

TEST(Surface, NormalMatchesTheParametricDualAndIsScaleInvariant) {
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> ang(0.05, 1.5);
  for (int n = 0; n < 30; ++n) {
    const auto s = test::random_shape(rng, 0.1, 3.0, 0.1, 1.9);
    for (int k = 0; k < 20; ++k) {
      const double th = ang(rng) + (k % 4) * 0.5 * M_PI, ph = ang(rng) - 0.5 * M_PI;
      const Vec3 p = s.surface_point(th, ph);
      EXPECT_NEAR(s.inside_outside(p), 1.0, 1e-12);
      // Seed eq. 3: the normal of the dual superellipsoid.
      const Vec3 r = s.octant_radii(p);
      const double ct = std::cos(th), st = std::sin(th), cp = std::cos(ph), sp = std::sin(ph);
      const Vec3 d(std::copysign(std::pow(std::abs(ct), 2 - s.e1()) * std::pow(std::abs(cp), 2 - s.e2()), ct) / r.x(),
                   std::copysign(std::pow(std::abs(st), 2 - s.e1()) * std::pow(std::abs(cp), 2 - s.e2()), st) / r.y(),
                   std::copysign(std::pow(std::abs(sp), 2 - s.e2()), sp) / r.z());
      EXPECT_GT(s.normal(p).dot(d.normalized()), 1 - 1e-10);
      // Support of the normal returns the point (strictly convex away from edges).
      EXPECT_LT((s.support(s.normal(p)) - p).norm(), 1e-6 * s.max_radius());
      for (double t : {1e-200, 1e-5, 7.0, 1e200}) EXPECT_GT(s.normal(t * p).dot(s.normal(p)), 1 - 1e-12);
    }
  }
}
