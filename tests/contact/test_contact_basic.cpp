// Contact detection: support derivative, analytic paths, walls, facets, basic pairs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "grains/contact/contact.h"
#include "grains/contact/support_map.h"
#include "grains/contact/validation.h"
#include "grains/shape/mass_properties.h"

using namespace grains;
using namespace grains::contact;

namespace {

PosedShape posed(const PolySuperellipsoid& s, const Vec3& pos, const Quat& q = Quat::Identity()) {
  return PosedShape(s, mass_properties(s).mass_centre, pos, q);
}

}  // namespace

TEST(ContactSupport, JacobianMatchesSupportAndFiniteDifferences) {
  std::mt19937_64 rng(7);
  validation::ShapeRanges r;
  r.e_lo = 0.3, r.e_hi = 1.8;
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    const PolySuperellipsoid s = i % 10 == 0 ? PolySuperellipsoid::ellipsoid(1, 0.5, 2)
                                             : (i % 10 == 1 ? PolySuperellipsoid::sphere(0.7)
                                                            : validation::random_shape(r, rng));
    const Vec3 n = validation::random_unit(rng) * (0.5 + i * 0.01);
    Vec3 x;
    Mat3 J;
    support_with_jacobian(s, n, &x, &J);
    ASSERT_LT((x - s.support(n)).norm(), 1e-13) << i;
    ASSERT_TRUE(J.allFinite());
    EXPECT_LT((J * n).norm(), 1e-8 * J.norm() + 1e-12) << "J n = 0 (degree-0 homogeneity) " << i;
    // Skip directions within 1e-3 of an octant boundary: the map is only piecewise smooth.
    if (n.cwiseAbs().minCoeff() / n.norm() < 1e-2) continue;
    const double h = 1e-6 * n.norm();
    Mat3 fd;
    for (int k = 0; k < 3; ++k) {
      Vec3 dp = n, dm = n;
      dp[k] += h, dm[k] -= h;
      fd.col(k) = (s.support(dp) - s.support(dm)) / (2 * h);
    }
    EXPECT_LT((fd - J).norm(), 1e-5 * (1 + J.norm())) << i << "\n" << J << "\nfd\n" << fd;
    EXPECT_LT((J - J.transpose()).norm(), 1e-7 * (1 + J.norm())) << "J is a Hessian: symmetric " << i;
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

TEST(ContactSupport, JacobianAtAxisDirectionsIsFinite) {
  const PolySuperellipsoid box({1, 0.8, 0.6, 0.7, 0.5, 0.9}, 0.1, 0.2);
  const PolySuperellipsoid sharp({1, 0.8, 0.6, 0.7, 0.5, 0.9}, 1.95, 1.9);
  for (const auto* s : {&box, &sharp})
    for (const Vec3& n : {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(1, 1, 0)}) {
      Vec3 x;
      Mat3 J;
      support_with_jacobian(*s, n, &x, &J);
      EXPECT_TRUE(x.allFinite() && J.allFinite());
      EXPECT_LT((x - s->support(n)).norm(), 1e-14);
    }
}

TEST(ContactTangentBasis, OrthonormalRightHandedEverywhere) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 1000; ++i) {
    Vec3 n = i < 4 ? Vec3(0, 0, i % 2 ? 1.0 : -1.0) : validation::random_unit(rng);
    if (i == 2) n = Vec3(0, 0, -1 + 1e-17).normalized();
    Vec3 t1, t2;
    tangent_basis(n, &t1, &t2);
    EXPECT_NEAR(t1.norm(), 1, 1e-12);
    EXPECT_NEAR(t2.norm(), 1, 1e-12);
    EXPECT_NEAR(t1.dot(n), 0, 1e-12);
    EXPECT_NEAR(t2.dot(n), 0, 1e-12);
    EXPECT_NEAR(t1.cross(t2).dot(n), 1, 1e-12);
  }
}

TEST(ContactAnalytic, SphereSphere) {
  const auto s1 = PolySuperellipsoid::sphere(1.0), s2 = PolySuperellipsoid::sphere(0.5);
  const auto a = posed(s1, Vec3(1e6, 0, 0)), b = posed(s2, Vec3(1e6 + 1.4, 0, 0));
  const Result r = collide(a, b);
  EXPECT_EQ(r.method, Method::SphereSphere);
  EXPECT_TRUE(r.touching);
  EXPECT_NEAR(r.depth, 0.1, 1e-9);
  EXPECT_NEAR(r.normal.x(), 1, 1e-12);
  EXPECT_NEAR(r.point_a.x(), 1e6 + 1.0, 1e-9);
  EXPECT_NEAR(r.point_b.x(), 1e6 + 0.9, 1e-9);
  const Result far = collide(a, posed(s2, Vec3(1e6 + 1.6, 0, 0)));
  EXPECT_FALSE(far.touching);
  EXPECT_LT(far.depth, 0);
}

TEST(ContactWall, SphereAndGeneralShapeOneSupportCall) {
  const auto sp = PolySuperellipsoid::sphere(0.5);
  Result r = collide_plane(posed(sp, Vec3(0, 0, 0.4)), Vec3(0, 0, 0), Vec3(0, 0, 1));
  EXPECT_EQ(r.method, Method::SphereWall);
  EXPECT_TRUE(r.touching);
  EXPECT_NEAR(r.depth, 0.1, 1e-14);
  EXPECT_NEAR(r.normal.z(), -1, 1e-15);
  EXPECT_NEAR(r.point_b.z(), 0, 1e-15);

  const PolySuperellipsoid box({1, 1, 1, 1, 0.5, 0.7}, 0.3, 0.3);
  const Vec3 xc = mass_properties(box).mass_centre;
  // Unrotated: the lowest point is at -rz- = -0.7 from the geometric centre.
  const auto a = posed(box, Vec3(3, 4, 0.65 + xc.z()));
  r = collide_plane(a, Vec3(0, 0, 0), Vec3(0, 0, 1));
  EXPECT_EQ(r.method, Method::Wall);
  EXPECT_EQ(r.support_calls, 1);
  EXPECT_TRUE(r.touching);
  EXPECT_NEAR(r.depth, 0.05, 1e-12);
  r = collide_plane(a, Vec3(0, 0, -0.1), Vec3(0, 0, 1));
  EXPECT_FALSE(r.touching);
  EXPECT_NEAR(r.depth, -0.05, 1e-12);
}

TEST(ContactFacet, FaceEdgeVertexAndSeparated) {
  const PolySuperellipsoid s({0.5, 0.5, 0.5, 0.5, 0.5, 0.5}, 0.8, 0.8);
  const Vec3 v0(-2, -2, 0), v1(2, -2, 0), v2(0, 2, 0);
  // Face: sitting on the triangle, overlapping 0.02.
  Result r = collide_triangle(posed(s, Vec3(0, 0, 0.48)), v0, v1, v2);
  EXPECT_EQ(r.feature, Feature::Face);
  EXPECT_TRUE(r.touching);
  EXPECT_NEAR(r.depth, 0.02, 1e-12);
  EXPECT_NEAR(r.normal.z(), -1, 1e-12);
  // Two-sided: from below.
  r = collide_triangle(posed(s, Vec3(0, 0, -0.48)), v0, v1, v2);
  EXPECT_EQ(r.feature, Feature::Face);
  EXPECT_NEAR(r.depth, 0.02, 1e-12);
  EXPECT_NEAR(r.normal.z(), 1, 1e-12);
  // Edge v0-v1 (y = -2): the particle beside it, level with the plane, overlapping 0.01.
  r = collide_triangle(posed(s, Vec3(0.3, -2.49, 0.0)), v0, v1, v2);
  EXPECT_EQ(r.feature, Feature::Edge) << to_string(r.feature);
  EXPECT_TRUE(r.touching);
  EXPECT_NEAR(r.depth, 0.01, 1e-10);
  EXPECT_NEAR(r.normal.y(), 1, 1e-8);
  EXPECT_NEAR(r.point_b.y(), -2, 1e-10);
  // Vertex v2 = (0, 2, 0): the particle straight above-beyond it.
  const Vec3 dir = Vec3(0, 1, 1).normalized();
  const Vec3 ps = s.support(-dir);  // the particle point that should touch v2
  const Vec3 centre = v2 - ps - 0.01 * dir;  // overlap 0.01 along dir
  r = collide_triangle(posed(s, centre), v0, v1, v2);
  EXPECT_EQ(r.feature, Feature::Vertex) << to_string(r.feature);
  EXPECT_TRUE(r.touching);
  EXPECT_NEAR(r.depth, 0.01, 2e-3);  // a vertex inside: depth <= the constructed one
  EXPECT_LE(r.depth, 0.01 + 1e-9);
  EXPECT_LT((r.point_b - v2).norm(), 1e-9);
  // Separated beside the edge.
  r = collide_triangle(posed(s, Vec3(0.3, -2.55, 0.0)), v0, v1, v2);
  EXPECT_FALSE(r.touching);
  // Far: prefilter.
  r = collide_triangle(posed(s, Vec3(0.3, -9, 0.0)), v0, v1, v2);
  EXPECT_EQ(r.method, Method::None);
  EXPECT_FALSE(r.touching);
}

TEST(ContactPair, EllipsoidsKnownContactAndWarmStart) {
  const auto sa = PolySuperellipsoid::ellipsoid(1, 0.6, 0.4), sb = PolySuperellipsoid::ellipsoid(0.5, 0.9, 0.7);
  std::mt19937_64 rng(11);
  for (int i = 0; i < 50; ++i) {
    const Vec3 c = validation::random_unit(rng);
    const auto k = validation::make_case(sa, sb, c, 0.005, validation::random_rotation(rng));
    Vec3 warm = Vec3::Zero();
    const Result r = collide(k.a(), k.b(), Options{}, &warm);
    ASSERT_TRUE(r.touching) << i;
    EXPECT_EQ(r.status, Status::Converged);
    EXPECT_NEAR(r.depth, 0.005, 1e-9) << i;
    EXPECT_LT((r.normal - c).norm(), 1e-5) << i;
    EXPECT_LT((r.point_a - k.point_a).norm(), 1e-5) << i;
    const Result again = collide(k.a(), k.b(), Options{}, &warm);
    EXPECT_LE(again.support_calls, 2) << "warm start from the converged normal";
  }
}
