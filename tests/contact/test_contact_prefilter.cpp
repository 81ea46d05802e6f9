// The bounding prefilter of collide(): exact radius about the mass centre and the shape's
// exact box, posed (issue 4: "the exact AABB and the true bounding radius, never rejects a
// real contact"). Checked against dense sampling of the surface, against constructed
// contacts of sharp, blocky, elongated and far-away pairs, and against the support
// functions themselves (every rejection must be a real separating axis). The last tests fail
// with the former O(1) radius, which kept those pairs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "grains/contact/contact.h"
#include "grains/contact/validation.h"
#include "grains/shape/bounds.h"
#include "grains/shape/mass_properties.h"

using namespace grains;
using namespace grains::contact;

namespace {

PosedShape posed(const PolySuperellipsoid& s, const Vec3& pos, const Quat& q = Quat::Identity()) {
  return PosedShape(s, mass_properties(s).mass_centre, pos, q);
}

// The families of issue 4's hard cases, plus the analytic kinds.
std::vector<PolySuperellipsoid> families() {
  return {
      PolySuperellipsoid({1.0, 0.6, 0.8, 0.5, 0.7, 0.9}, 1.9, 1.9),   // sharp poly
      PolySuperellipsoid::superellipsoid(1.0, 0.8, 0.6, 1.95, 1.8),   // sharp
      PolySuperellipsoid({1.0, 0.6, 0.8, 0.5, 0.7, 0.9}, 0.1, 0.1),   // blocky poly
      PolySuperellipsoid::superellipsoid(0.9, 0.7, 0.5, 0.1, 0.3),    // blocky
      PolySuperellipsoid({5.0, 5.0, 0.5, 0.5, 0.5, 0.5}, 1.0, 1.0),   // aspect 1:10 ellipsoid
      PolySuperellipsoid({6.0, 4.0, 0.5, 0.5, 0.6, 0.4}, 0.3, 0.8),   // aspect 1:10 poly
      PolySuperellipsoid({1.2, 0.5, 0.9, 0.4, 0.7, 1.1}, 0.6, 1.4),   // general poly
      PolySuperellipsoid::sphere(0.7),
      PolySuperellipsoid::ellipsoid(1.0, 0.4, 0.7),
  };
}

}  // namespace

TEST(ContactPrefilter, ExactBoundMatchesDenseSurfaceSampling) {
  for (const PolySuperellipsoid& s : families()) {
    const Vec3 xc = mass_properties(s).mass_centre;
    const Bound b = bound(s, xc);
    // Independent of bounds.h: the parametric surface on a fine grid (poles and the octant
    // seams included, where theta, phi hit 0, pi/2, ...) and support points of many directions.
    double far = 0;
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    auto take = [&](const Vec3& x) {
      const Vec3 d = x - xc;
      far = std::max(far, d.norm());
      lo = lo.cwiseMin(d), hi = hi.cwiseMax(d);
    };
    const int nt = 720, np = 360;
    for (int i = 0; i < nt; ++i)
      for (int j = 0; j <= np; ++j) take(s.surface_point(2 * M_PI * i / nt, -M_PI / 2 + M_PI * j / np));
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < 40000; ++k) {
      const double z = 1 - (2.0 * k + 1) / 40000, r = std::sqrt(1 - z * z);
      take(s.support(Vec3(r * std::cos(golden * k), r * std::sin(golden * k), z)));
    }
    SCOPED_TRACE(::testing::Message() << "shape " << s.radii()[0] << "," << s.radii()[2] << " e " << s.e1() << ","
                                      << s.e2());
    // Never below the surface; within the sampling's own resolution of it (the sampled
    // maximum is a lower bound of the true radius).
    EXPECT_GE(b.radius, far * (1 - 1e-12));
    EXPECT_LE(b.radius, far * (1 + 2e-4));
    // The old O(1) radius is never tighter.
    EXPECT_GE(cheap_bounding_radius(posed(s, Vec3::Zero())), b.radius * (1 - 1e-6));  // rel_tol 1e-7
    // The box holds every sample and is attained on every face (the poles are sampled).
    const Vec3 blo = b.box_centre - b.box_half, bhi = b.box_centre + b.box_half;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(blo[k], lo[k]);
      EXPECT_GE(bhi[k], hi[k]);
      EXPECT_NEAR(blo[k], lo[k], 1e-9 * b.radius);
      EXPECT_NEAR(bhi[k], hi[k], 1e-9 * b.radius);
    }
    // Scaling the shape scales the bound (what the DEM's radius expansion relies on).
    const Bound b2 = b.scaled(1.5);
    std::array<double, 6> r2 = s.radii();
    for (double& v : r2) v *= 1.5;
    const PolySuperellipsoid s2(r2, s.e1(), s.e2());
    const Bound ref = bound(s2, mass_properties(s2).mass_centre);
    EXPECT_NEAR(b2.radius, ref.radius, 1e-6 * ref.radius);
    EXPECT_LT((b2.box_half - ref.box_half).norm(), 1e-9 * ref.radius);
  }
}

TEST(ContactPrefilter, NeverRejectsARealContact) {
  const auto shapes = families();
  std::vector<Vec3> centres;
  std::vector<Bound> bounds;
  for (const auto& s : shapes) centres.push_back(mass_properties(s).mass_centre), bounds.push_back(bound(s, centres.back()));
  std::mt19937_64 rng(41);
  const double depths[] = {0.0, 1e-9, 1e-6, 1e-3, 0.01, 0.2};
  int checked = 0;
  for (std::size_t ia = 0; ia < shapes.size(); ++ia)
    for (std::size_t ib = 0; ib < shapes.size(); ++ib)
      for (int k = 0; k < 24; ++k) {
        const double size = std::min(shapes[ia].mean_radius(), shapes[ib].mean_radius());
        const bool far = k % 3 == 2;  // 1e6 from the origin, both shapes rotated
        double d = depths[k % 6] * size;
        if (far && d < 1e-9 * size) d = 1e-9 * 1e3;  // positions round to ~1e-10 there
        const Vec3 offset = far ? Vec3(1e6, -1e6, 1e6) : Vec3::Zero();
        const Quat qa = k % 2 ? validation::random_rotation(rng) : Quat::Identity();
        const auto c = validation::make_case(shapes[ia], shapes[ib], validation::random_unit(rng), d,
                                             validation::random_rotation(rng), offset, qa);
        const PosedShape a = c.a(), b = c.b();
        Result r;
        ASSERT_FALSE(prefilter_rejects(a, b, bounds[ia], bounds[ib], &r))
            << "rejected a real contact of depth " << d << ": " << pair_json(a, b);
        ++checked;
      }
  EXPECT_EQ(checked, 9 * 9 * 24);
}

TEST(ContactPrefilter, EveryRejectionIsASeparatingAxisOfTheRealShapes) {
  // Random poses up to the old radii's reach: what a neighbour list hands the detector.
  const auto shapes = families();
  std::vector<Bound> bounds;
  for (const auto& s : shapes) bounds.push_back(bound(s, mass_properties(s).mass_centre));
  std::mt19937_64 rng(43);
  int rejected = 0, rejected_old = 0, n = 0;
  for (int k = 0; k < 20000; ++k) {
    const std::size_t ia = rng() % shapes.size(), ib = rng() % shapes.size();
    const Vec3 origin = k % 2 ? Vec3(1e6, 1e6, -1e6) : Vec3::Zero();
    PosedShape a = posed(shapes[ia], origin, validation::random_rotation(rng));
    PosedShape b = posed(shapes[ib], origin, validation::random_rotation(rng));
    const double reach = cheap_bounding_radius(a) + cheap_bounding_radius(b);
    b.position = origin + std::uniform_real_distribution<double>(0, reach)(rng) * validation::random_unit(rng);
    Result r;
    ++n;
    if (!prefilter_rejects(a, b, bounds[ia], bounds[ib], &r)) continue;
    ++rejected;
    rejected_old += (b.position - a.position).norm() > reach;
    ASSERT_TRUE(r.normal.allFinite() && std::isfinite(r.depth));
    EXPECT_NEAR(r.normal.norm(), 1, 1e-12);
    EXPECT_LT(r.depth, 0);
    EXPECT_FALSE(r.touching);
    EXPECT_EQ(r.method, Method::None);
    EXPECT_EQ(r.support_calls, 0);
    // The real shapes' support planes along the normal are at least |depth| apart.
    EXPECT_LE(support_overlap(a, b, r.normal), r.depth + 1e-9 * reach) << pair_json(a, b);
    // The reported points lie on the bounding volumes' planes: |depth| apart along the normal.
    EXPECT_NEAR((r.point_b - r.point_a).dot(r.normal), -r.depth, 1e-9 * reach);
    // And it is exactly what collide() returns, cached bounds or not.
    const Result full = collide(a, b, Options{}, nullptr, &bounds[ia], &bounds[ib]);
    EXPECT_EQ(full.method, Method::None);
    EXPECT_EQ(full.depth, r.depth);
  }
  EXPECT_EQ(rejected_old, 0);  // all within the old reach: every rejection here is new
  // About a third of these pairs are provably apart by the exact volumes alone (measured
  // 0.3-0.4 with these shapes); the old prefilter rejected none of them.
  EXPECT_GT(rejected, n / 5);
}

TEST(ContactPrefilter, RejectsPairsTheOldRadiusKept) {
  // (a) Exact spheres apart, old radii overlapping: a rounded cube (e = 0.6, whose old radius
  // is the octant box's corner) and a poly-ellipsoid (old: largest radius + |mass centre|).
  {
    const PolySuperellipsoid sa = PolySuperellipsoid::superellipsoid(1, 1, 1, 0.6, 0.6);
    const PolySuperellipsoid sb({1.5, 0.5, 1.0, 1.0, 1.0, 1.0}, 1.0, 1.0);
    const PosedShape a = posed(sa, Vec3::Zero()), b0 = posed(sb, Vec3::Zero());
    const Bound ba = bound(a), bb = bound(b0);
    const double exact = ba.radius + bb.radius, old = cheap_bounding_radius(a) + cheap_bounding_radius(b0);
    ASSERT_LT(exact, 0.95 * old);
    for (const Vec3& dir : {Vec3(1, 1, 1).normalized(), Vec3(-1, 2, 0.5).normalized(), Vec3(0.3, -0.2, -1).normalized()}) {
      PosedShape b = b0;
      b.position = 0.5 * (exact + old) * dir;
      const Result r = collide(a, b, Options{}, nullptr, &ba, &bb);
      EXPECT_EQ(r.method, Method::None) << "exact spheres are apart: no support call needed";
      EXPECT_EQ(r.support_calls, 0);
      EXPECT_FALSE(r.touching);
      EXPECT_LE(support_overlap(a, b, r.normal), r.depth + 1e-12);
      EXPECT_EQ(collide(a, b).method, Method::None) << "without cached bounds: computed, same answer";
    }
  }
  const PolySuperellipsoid needle({5.0, 5.0, 0.5, 0.5, 0.5, 0.5}, 0.2, 0.2);  // 1:10, blocky
  const Bound bn = bound(needle, mass_properties(needle).mass_centre);
  // (b) Exact boxes apart, spheres overlapping: two parallel needles side by side, 0.2 apart.
  {
    const PosedShape a = posed(needle, Vec3(3, -2, 1)), b = posed(needle, Vec3(3, -2 + 1.2, 1));
    ASSERT_LT(1.2, bn.radius + bn.radius);
    const Result r = collide(a, b, Options{}, nullptr, &bn, &bn);
    EXPECT_EQ(r.method, Method::None);
    EXPECT_EQ(r.support_calls, 0);
    EXPECT_NEAR(r.depth, -0.2, 1e-9);
    EXPECT_NEAR(r.normal.y(), 1, 1e-12);
    // Crossed needles, one above the other: apart along z by 0.1.
    const PosedShape c = posed(needle, Vec3(3, -2, 1 + 1.1), Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ())));
    const Result rc = collide(a, c, Options{}, nullptr, &bn, &bn);
    EXPECT_EQ(rc.method, Method::None);
    EXPECT_NEAR(rc.depth, -0.1, 1e-9);
    EXPECT_NEAR(rc.normal.z(), 1, 1e-12);
  }
  // (c) Posed boxes apart although even the EXACT world AABBs overlap: both needles turned
  // 45 degrees about z, side by side across their length. A world-AABB test keeps this pair.
  {
    const Quat q(Eigen::AngleAxisd(M_PI / 4, Vec3::UnitZ()));
    const Vec3 across(-std::sqrt(0.5), std::sqrt(0.5), 0);
    const PosedShape a = posed(needle, Vec3(1e6, 0, 0), q), b = posed(needle, Vec3(1e6, 0, 0) + 1.3 * across, q);
    const Aabb wa = aabb(a), wb = aabb(b);
    ASSERT_TRUE((wa.max.array() > wb.min.array()).all() && (wb.max.array() > wa.min.array()).all());
    const Result r = collide(a, b, Options{}, nullptr, &bn, &bn);
    EXPECT_EQ(r.method, Method::None);
    EXPECT_NEAR(r.depth, -0.3, 1e-9);
    EXPECT_LT((r.normal - across).norm(), 1e-9);
    EXPECT_LE(support_overlap(a, b, r.normal), r.depth + 1e-9);
    // Just touching (a real contact of depth 0 up to rounding at 1e6): kept.
    const PosedShape t = posed(needle, Vec3(1e6, 0, 0) + (1.0 - 1e-9) * across, q);
    EXPECT_FALSE(prefilter_rejects(a, t, bn, bn));
  }
  // (d) Triangles: a facet beyond the exact radius but within the old one.
  {
    const PolySuperellipsoid s = PolySuperellipsoid::superellipsoid(1, 1, 1, 0.6, 0.6);
    const PosedShape a = posed(s, Vec3::Zero());
    const Bound b = bound(a);
    const double h = 0.5 * (b.radius + cheap_bounding_radius(a));
    const Vec3 n = Vec3(1, 1, 1).normalized();
    Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    const Result r = collide_triangle(a, h * n + t1, h * n - 0.5 * t1 + t2, h * n - 0.5 * t1 - t2, Options{}, nullptr, &b);
    EXPECT_EQ(r.method, Method::None);
    EXPECT_EQ(r.support_calls, 0);
  }
}

TEST(ContactPrefilter, CachedBoundsGiveTheSameResultAsComputedOnes) {
  const auto cases = validation::random_cases(validation::Group::PolySuperellipsoid, 12, -0.2, 0.01, 5);
  for (const auto& k : cases) {
    const PosedShape a = k.a(), b = k.b();
    const Bound ba = bound(a), bb = bound(b);
    const Result r1 = collide(a, b), r2 = collide(a, b, Options{}, nullptr, &ba, &bb);
    EXPECT_EQ(r1.method, r2.method);
    EXPECT_EQ(r1.depth, r2.depth);
    EXPECT_EQ(r1.normal, r2.normal);
    EXPECT_EQ(r1.support_calls, r2.support_calls);
  }
}

// collide_unfiltered reads only the bounds' length scale (the solvers' tolerances), which
// must be the number it computes without them: the same answer to the bit.
TEST(ContactPrefilter, UnfilteredSolveIsTheSameWithOrWithoutBounds) {
  const auto cases = validation::random_cases(validation::Group::PolySuperellipsoid, 12, -0.01, 0.05, 6);
  for (const auto& k : cases) {
    const PosedShape a = k.a(), b = k.b();
    const Bound ba = bound(a), bb = bound(b);
    EXPECT_EQ(ba.length_scale, cheap_bounding_radius(a));
    const Result r1 = collide_unfiltered(a, b), r2 = collide_unfiltered(a, b, Options{}, nullptr, nullptr, &ba, &bb);
    EXPECT_EQ(r1.status, r2.status);
    EXPECT_EQ(r1.depth, r2.depth);
    EXPECT_EQ(r1.normal, r2.normal);
    EXPECT_EQ(r1.iterations, r2.iterations);
  }
}
