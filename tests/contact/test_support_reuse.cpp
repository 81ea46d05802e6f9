// Support reuse (Options::reuse_tol with a SupportCache): a pair followed over many small
// steps, as in a settled DEM packing, against the exact detector at every step. The depth
// may differ by at most reuse_tol x depth; separated answers and tolerance 0 are exact;
// blocky, sharp and mixed shapes, tiny and deep overlaps.
#include <gtest/gtest.h>

#include <random>

#include "grains/contact/contact.h"
#include "grains/contact/validation.h"

using namespace grains;
using namespace grains::contact;

namespace {

// Shapes with exponents in [e_lo, e_hi], semi-axes 1-3, eccentricities 0.25-0.75.
validation::ShapeRanges ranges(double e_lo, double e_hi) {
  validation::ShapeRanges r;
  r.e_lo = e_lo, r.e_hi = e_hi;
  r.l_lo = 1.0, r.l_hi = 3.0;
  r.ecc_lo = 0.25, r.ecc_hi = 0.75;
  return r;
}

struct Walk {
  long steps = 0, reused = 0, calls = 0, exact_calls = 0, over = 0, nan = 0, status_mismatch = 0;
  double worst = 0;  // largest |d - d_exact| / (reuse_tol d_exact)
};

// n pairs of shapes with exponents in [e_lo, e_hi], depth d_rel x size, each walked `steps`
// steps: A turns by `turn` rad per step about a random axis, B drifts along the normal by
// `push` x d per step (the depth changes too); B turns as much about another axis.
Walk walk(double e_lo, double e_hi, double d_rel, double turn, double push, double tol, int n = 30, int steps = 40) {
  std::mt19937_64 rng(11);
  const validation::ShapeRanges r = ranges(e_lo, e_hi);
  Options reuse;
  reuse.reuse_tol = tol;
  const Options exact;
  Walk w;
  for (int i = 0; i < n; ++i) {
    const PolySuperellipsoid A = validation::random_shape(r, rng), B = validation::random_shape(r, rng);
    const double size = A.mean_radius() + B.mean_radius();
    auto k = validation::make_case(A, B, validation::random_unit(rng), d_rel * size, validation::random_rotation(rng));
    const Vec3 axis = validation::random_unit(rng);
    const Quat dq(Eigen::AngleAxisd(turn, axis));
    const Quat dq_b(Eigen::AngleAxisd(turn, validation::random_unit(rng)));
    const Vec3 dx = (push * k.depth) * k.normal;
    Vec3 warm_r = k.normal, warm_e = k.normal;
    SupportCache cache;
    for (int s = 0; s < steps; ++s) {
      k.q_a = (dq * k.q_a).normalized();
      k.q_b = (dq_b * k.q_b).normalized();
      k.position_b += dx;
      const Result a = collide_unfiltered(k.a(), k.b(), reuse, &warm_r, &cache);
      const Result e = collide_unfiltered(k.a(), k.b(), exact, &warm_e);
      ++w.steps;
      w.reused += a.reused;
      w.calls += a.support_calls;
      w.exact_calls += e.support_calls;
      if (!std::isfinite(a.depth) || !a.normal.allFinite()) ++w.nan;
      if (a.touching != e.touching) ++w.status_mismatch;
      if (!e.touching) {
        // Separated answers are exact: no reused point, and the gap is the exact support
        // planes' distance along the axis reported (the two runs' axes may differ: any
        // separating axis proves a gap).
        EXPECT_EQ(a.reused, 0) << "pair " << i << " step " << s;
        const PosedShape pa = k.a(), pb = k.b();
        const Vec3 c = a.normal;
        const double h = support_overlap(pa, pb, c);
        EXPECT_NEAR(a.depth, h, 1e-12 * size) << "pair " << i << " step " << s;
        continue;
      }
      const double err = std::abs(a.depth - e.depth);
      // Rounding of the two solves (both converged to eps_m) on top of the tolerance.
      const double allowed = tol * e.depth + 1e-13 * size;
      if (err > allowed) ++w.over;
      if (tol > 0) w.worst = std::max(w.worst, err / (tol * e.depth));
    }
  }
  return w;
}

}  // namespace

TEST(SupportReuse, IsValidRefusesImpossibleTolerances) {
  Options o;
  std::string why;
  o.reuse_tol = 1;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("reuse_tol"), std::string::npos) << why;
  o.reuse_tol = -1e-3;
  EXPECT_FALSE(o.is_valid(&why));
  o.reuse_tol = 1e-3;
  EXPECT_TRUE(o.is_valid(&why)) << why;
}

// The settled-packing case: grains turning 1e-6 rad per step, overlaps 1e-3 of the size.
// Most shape points come from the cache, and every depth is within the tolerance.
TEST(SupportReuse, SlowlyTurningPairsStayWithinTolerance) {
  for (const auto& [lo, hi] : {std::pair{0.5, 0.5}, std::pair{0.1, 0.2}, std::pair{1.7, 1.9}, std::pair{0.3, 1.6}}) {
    const Walk w = walk(lo, hi, 1e-3, 1e-6, 1e-3, 1e-3);
    SCOPED_TRACE(testing::Message() << "e in [" << lo << ", " << hi << "]");
    EXPECT_EQ(w.nan, 0);
    EXPECT_EQ(w.over, 0) << "worst error / (tol x depth) " << w.worst;
    EXPECT_EQ(w.status_mismatch, 0);
    // Reuse must actually happen (else this test proves nothing): the steps after a pair's
    // first take most of their points from the cache (sharp shapes, whose windows are the
    // smallest, about 40 %; the others over 90 %).
    EXPECT_GT(double(w.reused), (hi > 1.8 ? 0.3 : 0.9) * 2.0 * double(w.calls)) << w.reused << " of " << 2 * w.calls;
    // And it must not cost LM steps: the reused points' depth is right to second order, so
    // LM takes about as many evaluations as the exact detector. (With the first-order
    // points alone the depth's curvature was doubled, Newton steps gained nothing and were
    // rejected until damped: 5-8x the exact detector's evaluations.)
    EXPECT_LT(double(w.calls), 1.25 * double(w.exact_calls)) << w.calls << " evaluations, exact detector " << w.exact_calls;
  }
}

// Deep (5 % of the size) and tiny (1e-7) overlaps: the windows scale with the depth, so a
// tiny overlap is (nearly) always solved exactly and a deep one reuses more.
TEST(SupportReuse, TinyAndDeepOverlapsStayWithinTolerance) {
  for (const double d : {1e-7, 5e-2}) {
    const Walk w = walk(0.3, 1.7, d, 1e-6, 1e-4, 1e-3);
    SCOPED_TRACE(testing::Message() << "depth " << d << " of the size");
    EXPECT_EQ(w.nan, 0);
    EXPECT_EQ(w.over, 0) << "worst error / (tol x depth) " << w.worst;
    EXPECT_EQ(w.status_mismatch, 0);
  }
}

// Fast-turning grains (1e-2 rad per step) leave their windows at every step: each call
// starts exact (only the LM's last, tiny steps within one call may reuse), within tolerance.
TEST(SupportReuse, FastTurningPairsStayWithinTolerance) {
  const Walk w = walk(0.4, 1.6, 1e-3, 1e-2, 0, 1e-3);
  EXPECT_EQ(w.nan, 0);
  EXPECT_EQ(w.over, 0) << "worst error / (tol x depth) " << w.worst;
  EXPECT_EQ(w.status_mismatch, 0);
}

// Pulled apart: once separated every answer is exact (a DEM keeps it as a proven gap).
TEST(SupportReuse, SeparatingPairsGetExactGaps) {
  // push -0.2 x depth per step: apart after ~5 of the 40 steps.
  const Walk w = walk(0.3, 1.7, 1e-3, 1e-6, -0.2, 1e-3);
  EXPECT_EQ(w.nan, 0);
  EXPECT_EQ(w.status_mismatch, 0);
  EXPECT_EQ(w.over, 0);
}

// Tolerance 0 with a cache: the same answer to the bit as no cache.
TEST(SupportReuse, ZeroToleranceIsTheExactPath) {
  const auto cases = validation::random_cases(validation::Group::PolySuperellipsoid, 50, 1e-4, 1e-2, 5);
  Options o;
  o.reuse_tol = 0;
  SupportCache cache;
  for (const auto& k : cases) {
    Vec3 w1 = k.normal, w2 = k.normal;
    const Result a = collide_unfiltered(k.a(), k.b(), o, &w1, &cache);
    const Result b = collide_unfiltered(k.a(), k.b(), o, &w2);
    EXPECT_EQ(a.depth, b.depth);
    EXPECT_EQ(a.normal, b.normal);
    EXPECT_EQ(a.reused, 0);
  }
}

// Plane walls (plane_contact_point with a PlaneCache): a grain resting on a plane at depth
// d_rel x size turns by `turn` rad per step and is pushed by `push` x depth; every answer is
// compared with the exact support (no cache). Blocky, sharp and mixed shapes, tiny and deep
// overlaps, a plane 1e6 from the origin; reuse must happen where the grain barely turns, never
// beyond reuse_tol x depth, and every answer that is not an overlap is exact.
TEST(SupportReuse, PlaneContactsStayWithinTolerance) {
  std::mt19937_64 rng(23);
  const double tol = 1e-3;
  Options opt;
  opt.reuse_tol = tol;
  struct Case {
    double e_lo, e_hi, d_rel, turn, push, far;
    double min_reused;  // share of the calls that must reuse
  };
  for (const Case& c : {Case{0.5, 0.5, 1e-3, 1e-6, 1e-3, 0, 0.8}, Case{0.1, 0.2, 1e-3, 1e-6, 1e-3, 0, 0.8},
                        Case{1.7, 1.9, 1e-3, 1e-6, 1e-3, 0, 0.3}, Case{0.3, 1.6, 1e-7, 1e-6, 1e-4, 0, 0},
                        Case{0.3, 1.6, 5e-2, 1e-6, 1e-4, 1e6, 0.8}, Case{0.4, 1.6, 1e-3, 1e-2, 0, 0, 0},
                        Case{0.3, 1.7, 1e-3, 1e-6, -0.2, 0, 0}}) {
    SCOPED_TRACE(testing::Message() << "e in [" << c.e_lo << ", " << c.e_hi << "], depth " << c.d_rel << ", turn "
                                    << c.turn << ", push " << c.push << ", plane at " << c.far);
    const validation::ShapeRanges r = ranges(c.e_lo, c.e_hi);
    long calls = 0, reused = 0, over = 0, apart_inexact = 0, nan = 0;
    double worst = 0;
    for (int i = 0; i < 20; ++i) {
      const PolySuperellipsoid A = validation::random_shape(r, rng);
      const Vec3 n = validation::random_unit(rng);  // the plane's outward normal
      const Vec3 point = c.far * validation::random_unit(rng);
      Quat q = validation::random_rotation(rng);
      const Vec3 mc = Vec3::Zero();
      PosedShape a(A, mc, Vec3::Zero(), q);
      // Place the grain so its deepest point lies d_rel x size below the plane.
      const double size = A.mean_radius();
      a.position = point - a.support_local(-n) - c.d_rel * size * n;
      const Vec3 axis = validation::random_unit(rng);
      const Quat dq(Eigen::AngleAxisd(c.turn, axis));
      const Vec3 dx = (c.push * c.d_rel * size) * (-n);
      PlaneCache cache;
      for (int s = 0; s < 40; ++s) {
        q = (dq * q).normalized();
        a.rotation = q.toRotationMatrix();
        a.position += dx;
        double d = 0, e = 0;
        bool re = false;
        const Vec3 pa = plane_contact_point(a, point, n, opt, &cache, &d, &re);
        const Vec3 pe = plane_contact_point(a, point, n, opt, nullptr, &e);
        ++calls;
        reused += re;
        if (!std::isfinite(d) || !pa.allFinite()) ++nan;
        const double round = 1e-12 * (size + c.far);
        if (!(e > 0)) {
          if (re || !(std::abs(d - e) <= round)) ++apart_inexact;
          continue;
        }
        const double err = std::abs(d - e);
        worst = std::max(worst, err / (tol * e));
        if (!(err <= tol * e + round)) ++over;
        EXPECT_NEAR((pa - pe).dot(n), e - d, round);
      }
    }
    EXPECT_EQ(nan, 0);
    EXPECT_EQ(over, 0) << "worst error / (tol x depth) " << worst;
    EXPECT_EQ(apart_inexact, 0);
    EXPECT_GE(double(reused), c.min_reused * double(calls)) << reused << " of " << calls;
  }
}

// Grains resting face to face (blocky to round, round to sharp tip to tip, and shapes with
// one exponent on each side of 1: the face test of the reuse, detail.h): the
// normal lies within 1e-7 rad of both grains' z axes, so its small components in the shape
// frames change by ~1 % per step as the grains turn by 1e-9 rad, beyond the plain window
// (~1e-3 here: the plain test reuses nothing); the face test takes many of them from the
// cache anyway. Every step: the depth within reuse_tol x depth of the exact overlap along
// the normal found, each support point within the face test's point tolerance (half of
// eps_t x the largest radius) of the exact support point there. Blocky faces reuse least:
// their support points lie far out on the face (|x_i| ~ 0.2 r at a 1e-7 tilt), so the
// point bound (first order in the change) fails first.
TEST(SupportReuse, FaceToFaceContactsReuseWithinTolerance) {
  std::mt19937_64 rng(31);
  const double tol = 1e-3;
  Options opt;
  opt.reuse_tol = tol;
  struct Group {
    double lo, hi, min_reused;
  };
  for (const auto& [lo, hi, min_reused] :
       {Group{0.1, 0.3, 0.01}, Group{0.1, 1.0, 0.4}, Group{0.8, 1.0, 0.4}, Group{1.2, 1.9, 0.8}, Group{0.5, 1.5, 0.4}}) {
    SCOPED_TRACE(testing::Message() << "e in [" << lo << ", " << hi << "]");
    const validation::ShapeRanges r = ranges(lo, hi);
    long points = 0, reused = 0, over = 0, far_points = 0, nan = 0, apart = 0;
    for (int i = 0; i < 20; ++i) {
      const PolySuperellipsoid A = validation::random_shape(r, rng), B = validation::random_shape(r, rng);
      auto tilt = [&] { return Quat(Eigen::AngleAxisd(1e-7, validation::random_unit(rng))); };
      Quat qa = tilt(), qb = Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitX())) * tilt();  // B's z axis down
      PosedShape a(A, Vec3::Zero(), Vec3::Zero(), qa), b(B, Vec3::Zero(), Vec3::Zero(), qb);
      const double size = A.mean_radius() + B.mean_radius(), d0 = 1e-3 * size;
      b.position = a.support_local(Vec3::UnitZ()) - b.support_local(-Vec3::UnitZ()) - d0 * Vec3::UnitZ();
      const Quat dqa(Eigen::AngleAxisd(1e-9, validation::random_unit(rng)));
      const Quat dqb(Eigen::AngleAxisd(1e-9, validation::random_unit(rng)));
      Vec3 warm = Vec3::UnitZ();
      SupportCache cache;
      for (int s = 0; s < 60; ++s) {
        qa = (dqa * qa).normalized(), qb = (dqb * qb).normalized();
        a.rotation = qa.toRotationMatrix(), b.rotation = qb.toRotationMatrix();
        const Result res = collide_unfiltered(a, b, opt, &warm, &cache);
        if (!std::isfinite(res.depth) || !res.normal.allFinite()) {
          ++nan;
          continue;
        }
        if (!res.touching) {
          ++apart;
          continue;
        }
        if (s > 0) points += 2 * res.support_calls, reused += res.reused;
        const Vec3& c = res.normal;
        const Vec3 ea = a.position + a.support_local(c), eb = b.position + b.support_local(-c);
        const double h = c.dot(ea - eb), round = 1e-12 * size;
        if (!(std::abs(res.depth - h) <= tol * h + round)) ++over;
        if (!((res.point_a - ea).cwiseAbs().maxCoeff() <= 0.5 * opt.eps_t * A.max_radius() + round)) ++far_points;
        if (!((res.point_b - eb).cwiseAbs().maxCoeff() <= 0.5 * opt.eps_t * B.max_radius() + round)) ++far_points;
      }
    }
    EXPECT_EQ(nan, 0);
    EXPECT_EQ(apart, 0);
    EXPECT_EQ(over, 0);
    EXPECT_EQ(far_points, 0);
    EXPECT_GT(double(reused), min_reused * double(points)) << reused << " of " << points;
  }
}
