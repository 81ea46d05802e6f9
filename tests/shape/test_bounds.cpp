// Exact AABB for random rotations and the rigorous bounding radius about the mass centre.
#include <gtest/gtest.h>

#include <cmath>

#include "grains/shape/bounds.h"
#include "grains/shape/mass_properties.h"
#include "shape_test_util.h"

using namespace grains;

TEST(Bounds, AabbEqualsTheExtremesOfSampledPointsForRandomRotations) {
  std::mt19937_64 rng(21);
  for (int n = 0; n < 25; ++n) {
    const auto s = test::random_shape(rng, 0.05, 5.0, 0.1, 1.9);
    const auto samples = test::dense_surface_samples(s, 40);
    const Vec3 xc = mass_properties(s).mass_centre;
    for (int k = 0; k < 8; ++k) {
      const Mat3 R = k == 0 ? Mat3::Identity() : test::random_rotation(rng);
      const Vec3 pos(1.5, -2, 30);
      const PosedShape ps(s, xc, pos, Quat(R));
      const Aabb box = aabb(ps);
      Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
      for (const Vec3& p : samples) {
        const Vec3 w = ps.to_world(p);
        lo = lo.cwiseMin(w), hi = hi.cwiseMax(w);
      }
      const double tol = 1e-12 * (s.max_radius() + pos.norm());
      // The box contains every sample, and the samples reach its faces: tight to the
      // sampling resolution (the grid spacing of a 40-per-half-edge cube map).
      EXPECT_TRUE((box.min.array() <= lo.array() + tol).all()) << box.min.transpose() << " vs " << lo.transpose();
      EXPECT_TRUE((box.max.array() >= hi.array() - tol).all()) << box.max.transpose() << " vs " << hi.transpose();
      EXPECT_LT((box.min - lo).cwiseAbs().maxCoeff(), 5e-3 * s.max_radius());
      EXPECT_LT((box.max - hi).cwiseAbs().maxCoeff(), 5e-3 * s.max_radius());
      // Each face of the box is touched by a surface point: the support point itself.
      for (int i = 0; i < 3; ++i) {
        Vec3 e = Vec3::Zero();
        e[i] = 1;
        EXPECT_NEAR(ps.support(e)[i], box.max[i], tol);
        EXPECT_NEAR(ps.support(-e)[i], box.min[i], tol);
      }
    }
  }
}

TEST(Bounds, UnrotatedAabbOfTheReferenceShape) {
  const PolySuperellipsoid s({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4);
  const Vec3 xc = mass_properties(s).mass_centre;
  const Aabb b = aabb(s, Mat3::Identity(), xc);
  EXPECT_NEAR(b.max.x(), 1.0 - xc.x(), 1e-15);
  EXPECT_NEAR(b.min.x(), -0.5 - xc.x(), 1e-15);
  EXPECT_NEAR(b.max.y(), 0.5 - xc.y(), 1e-15);
  EXPECT_NEAR(b.min.y(), -2.5 - xc.y(), 1e-15);
  EXPECT_NEAR(b.max.z(), 0.5 - xc.z(), 1e-15);
  EXPECT_NEAR(b.min.z(), -1.7 - xc.z(), 1e-15);
}

TEST(Bounds, BoundingRadiusIsNeverBelowAnySampledDistanceAndTight) {
  std::mt19937_64 rng(22);
  for (int n = 0; n < 40; ++n) {
    const auto s = n == 0 ? PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 1.0, 1.0)
                          : test::random_shape(rng, 0.05, 5.0, 0.05, 1.95);
    const Vec3 xc = mass_properties(s).mass_centre;
    const auto br = bounding_radius_bounds(s, xc);
    SCOPED_TRACE(::testing::Message() << "shape " << n << " e " << s.e1() << "," << s.e2());
    double sampled = 0;
    for (const Vec3& p : test::dense_surface_samples(s, 40)) sampled = std::max(sampled, (p - xc).norm());
    EXPECT_GE(br.upper, sampled);
    EXPECT_LE(br.lower, br.upper);
    EXPECT_LE((br.upper - br.lower) / br.lower, 1e-6);
    // The attained distance is a real surface point.
    EXPECT_NEAR(s.inside_outside(br.farthest), 1.0, 1e-12);
    EXPECT_NEAR((br.farthest - xc).norm(), br.lower, 1e-12 * br.lower);
    // Dense sampling gets within its resolution of the bound: the bound is tight, not just safe.
    EXPECT_LT(br.upper - sampled, 3e-3 * br.upper);
    EXPECT_DOUBLE_EQ(bounding_radius(s, xc), br.upper);
  }
}

TEST(Bounds, BoundingRadiusClosedFormCases) {
  EXPECT_NEAR(bounding_radius(PolySuperellipsoid::sphere(2.0), Vec3::Zero()), 2.0, 1e-11);
  EXPECT_GE(bounding_radius(PolySuperellipsoid::sphere(2.0), Vec3::Zero()), 2.0);
  EXPECT_NEAR(bounding_radius(PolySuperellipsoid::ellipsoid(1, 3, 2), Vec3::Zero()), 3.0, 1e-11);
  // Off-centre sphere: R = r + |c| (closed form: branch and bound cannot prune a sphere
  // about a point 1e-17 off its centre).
  const auto br = bounding_radius_bounds(PolySuperellipsoid::sphere(1.0), Vec3(0.3, -0.2, 0.1));
  EXPECT_GE(br.upper, 1.0 + Vec3(0.3, -0.2, 0.1).norm());
  EXPECT_NEAR(br.upper, 1.0 + Vec3(0.3, -0.2, 0.1).norm(), 1e-6);
  // Near-box: the corner. R -> sqrt(a^2+b^2+c^2) as e -> 0; the bound must cover the true
  // corner distance of the rounded corner and lie below the sharp box's.
  const auto box = PolySuperellipsoid::superellipsoid(1, 2, 3, 0.02, 0.02);
  const double rb = bounding_radius(box, Vec3::Zero());
  EXPECT_LT(rb, std::sqrt(14.0));
  EXPECT_GT(rb, 0.95 * std::sqrt(14.0));
  // Near-octahedron: R = max radius (a vertex).
  const auto oct = PolySuperellipsoid::superellipsoid(1, 2, 3, 1.98, 1.98);
  EXPECT_NEAR(bounding_radius(oct, Vec3::Zero()), 3.0, 1e-6);
  EXPECT_GE(bounding_radius(oct, Vec3::Zero()), 3.0);
}

TEST(Bounds, BudgetExhaustedStillAnUpperBound) {
  // A near-sphere about an off-centre point with a tiny budget: looser, never too small.
  const auto s = PolySuperellipsoid::superellipsoid(1.0, 1.0, 1.0, 0.999, 1.001);
  BoundingRadiusOptions opt;
  opt.max_evaluations = 2000;
  const auto br = bounding_radius_bounds(s, Vec3(1e-3, 0, 0), opt);
  double sampled = 0;
  for (const Vec3& p : test::dense_surface_samples(s, 80)) sampled = std::max(sampled, (p - Vec3(1e-3, 0, 0)).norm());
  EXPECT_GE(br.upper, sampled);
  EXPECT_LE(br.evaluations, 2000u);
}
