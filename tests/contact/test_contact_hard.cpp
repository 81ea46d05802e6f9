// Hard cases (issue 4): flat faces, sharp edges and vertices, aspect 1:10, depths 1e-9 to
// 0.2 of the size, far from the origin, coincident centres, normals along the parameter
// pole, mirror poses. Each must give the right contact or a counted non-convergence —
// never NaN, never a silent miss.
//
// "Right" is checked against an independent oracle: the penetration depth of two convex
// bodies is the minimum over unit c of the Minkowski difference's support function
// support_overlap(c) = c.(S_A(c) - S_B(-c)); the oracle finds it by a dense search of the sphere and a
// pattern-search refinement, with no LM, no GJK and no derivative.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "grains/contact/contact.h"
#include "grains/contact/support_map.h"
#include "grains/contact/validation.h"
#include "grains/shape/mass_properties.h"

using namespace grains;
using namespace grains::contact;

namespace {

// min over the unit sphere of support_overlap (contact.h): the true depth (> 0) or a lower bound of the gap (< 0).
double oracle_depth(const PosedShape& a, const PosedShape& b, Vec3* best_c = nullptr) {
  const int n = 20000;
  double best = INFINITY;
  Vec3 bc = Vec3::UnitZ();
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  std::vector<Vec3> seeds;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2.0 * i + 1) / n, r = std::sqrt(1 - z * z), t = golden * i;
    seeds.emplace_back(r * std::cos(t), r * std::sin(t), z);
  }
  for (const Vec3 s : {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()}) seeds.push_back(s), seeds.push_back(-s);
  for (const Vec3& c : seeds) {
    const double h = support_overlap(a, b, c);
    if (h < best) best = h, bc = c;
  }
  double step = 0.05;
  while (step > 1e-12) {
    Vec3 t1, t2;
    tangent_basis(bc, &t1, &t2);
    bool moved = false;
    for (int k = 0; k < 8; ++k) {
      const double ang = k * M_PI / 4;
      const Vec3 c = (bc + step * (std::cos(ang) * t1 + std::sin(ang) * t2)).normalized();
      const double h = support_overlap(a, b, c);
      if (h < best) best = h, bc = c, moved = true;
    }
    if (!moved) step *= 0.5;
  }
  if (best_c) *best_c = bc;
  return best;
}

struct Check {
  int not_converged = 0, checked = 0;
};

// Every result: finite; touching iff the oracle says overlap (beyond rounding); depth equal
// to the oracle's within tol (absolute, in units of the size); or a counted NotConverged
// whose depth is still a valid upper bound.
void check_pair(const PosedShape& a, const PosedShape& b, double size, const std::string& what, Check* ck,
                const Options& opt = {}, double tol = 1e-6) {
  const double D = oracle_depth(a, b);
  const Result r = collide(a, b, opt);
  ++ck->checked;
  ASSERT_TRUE(std::isfinite(r.depth) && r.normal.allFinite() && r.point_a.allFinite() && r.point_b.allFinite())
      << what;
  EXPECT_NEAR(r.normal.norm(), 1, 1e-12) << what;
  if (D > 1e-12 * size) {
    EXPECT_TRUE(r.touching) << what << " missed contact, oracle depth " << D;
  }
  if (D < -1e-12 * size) {
    EXPECT_FALSE(r.touching) << what << " false contact, oracle " << D;
  }
  if (r.status == Status::NotConverged) {
    ++ck->not_converged;
    EXPECT_GE(r.depth, D - 1e-9 * size) << what;
    return;
  }
  if (r.touching) {
    // Never deeper than the oracle's (a shallower one is fine: support_overlap(normal) = depth below
    // proves it is a real upper bound of the depth, so the oracle missed that minimum).
    EXPECT_LE(r.depth, D + tol * size + 1e-4 * std::abs(D)) << what << " method " << to_string(r.method);
    EXPECT_GE(r.depth, D - 0.05 * std::abs(D)) << what << " far shallower than the oracle: check the oracle";
    // The returned normal really has that depth: support_overlap(normal) == depth.
    EXPECT_NEAR(support_overlap(a, b, r.normal), r.depth, 1e-9 * size) << what;
    EXPECT_LT((r.point_a - r.point_b - r.depth * r.normal).norm(), 1e-3 * size + 1e3 * std::abs(r.depth))
        << what << " contact points not along the normal";
  }
}

PosedShape posed(const PolySuperellipsoid& s, const Vec3& pos, const Quat& q = Quat::Identity()) {
  return PosedShape(s, mass_properties(s).mass_centre, pos, q);
}

}  // namespace

TEST(ContactHard, FlatFaceToFaceParallelAndTilted) {
  Check ck;
  for (double e : {0.1, 0.2, 0.3}) {
    const PolySuperellipsoid A({1.0, 1.0, 0.8, 0.8, 0.5, 0.5}, e, e), B({0.7, 0.7, 0.9, 0.9, 0.4, 0.4}, e, e);
    for (double tilt : {0.0, 1e-8, 1e-6, 1e-4, 1e-2}) {
      for (double d : {1e-3, 1e-2}) {
        for (const Vec3& off : {Vec3(0, 0, 0), Vec3(0.3, -0.2, 0)}) {
          const Quat q(Eigen::AngleAxisd(tilt, Vec3(1, 0.3, 0).normalized()));
          const PosedShape a = posed(A, Vec3::Zero());
          const PosedShape b = posed(B, off + Vec3(0, 0, 0.5 + 0.4 - d), q);
          check_pair(a, b, 1.0, "flat e=" + std::to_string(e) + " tilt=" + std::to_string(tilt) + " d=" + std::to_string(d),
                     &ck, {}, 1e-6);
        }
      }
    }
  }
  EXPECT_EQ(ck.not_converged, 0);
}

// Cold detections of shallow overlaps between pointed grains (e1, e2 in [1.4, 1.95]), checked
// against a bound that needs no oracle: B's support point along -n is put delta inside A's
// along n, so translating B by delta n separates the pair and the depth is at most delta,
// while support_overlap(n) = delta makes delta the depth whenever n is a common normal. From the
// centre direction alone LM stopped at a deeper local minimum (a corner of C has one per
// face) in 0.8 % of 1 %-deep pairs, up to 29 % too deep.
TEST(ContactHard, ShallowOverlapsOfPointedShapes) {
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> U(0, 1);
  for (const double rel : {1e-3, 1e-2}) {
    int more_than_1e4 = 0, more_than_1pc = 0;
    double worst = 0;
    const int n_pairs = 1500;
    for (int t = 0; t < n_pairs; ++t) {
      auto shape = [&] {
        std::array<double, 6> r;
        for (double& v : r) v = 0.3 + 0.7 * U(rng);
        return PolySuperellipsoid(r, 1.4 + 0.55 * U(rng), 1.4 + 0.55 * U(rng));
      };
      const PolySuperellipsoid sa = shape(), sb = shape();
      auto rot = [&] { return Quat(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized(); };
      const Quat qa = rot(), qb = rot();
      Vec3 n(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
      n.normalize();
      const PosedShape a = posed(sa, Vec3::Zero(), qa), b0 = posed(sb, Vec3::Zero(), qb);
      const double delta = rel * (sa.max_radius() + sb.max_radius());
      const PosedShape b = posed(sb, a.support(n) - delta * n - b0.support(-n), qb);
      const Result r = collide_unfiltered(a, b);  // they overlap: the prefilter cannot reject
      ASSERT_TRUE(r.touching) << "pair " << t << " rel " << rel << ": missed contact\n" << pair_json(a, b);
      const double excess = r.depth / delta - 1;
      worst = std::max(worst, excess);
      more_than_1e4 += excess > 1e-4;
      more_than_1pc += excess > 1e-2;
    }
    EXPECT_EQ(more_than_1pc, 0) << "rel " << rel << ": worst depth " << worst << " too deep";
    EXPECT_LE(more_than_1e4, n_pairs / 1000) << "rel " << rel << ": worst depth " << worst << " too deep";
  }
}

TEST(ContactHard, SharpEdgesAndVertices) {
  std::mt19937_64 rng(21);
  Check ck;
  for (double e : {1.8, 1.9, 1.95}) {
    for (int i = 0; i < 12; ++i) {
      const PolySuperellipsoid A({1.0, 0.8, 0.7, 0.9, 0.6, 0.5}, e, 0.5 * (e + 1.8)),
          B({0.6, 0.9, 1.0, 0.5, 0.8, 0.7}, 0.5 * (e + 1.8), e);
      const auto k = validation::make_case(A, B, validation::random_unit(rng), 1e-3,
                                           validation::random_rotation(rng), Vec3::Zero(), validation::random_rotation(rng));
      check_pair(k.a(), k.b(), 1.0, "sharp e=" + std::to_string(e) + " #" + std::to_string(i), &ck);
    }
  }
  // Vertex-to-face and edge-to-edge, aligned: the octahedron-like tips straight on.
  const PolySuperellipsoid S({1, 1, 1, 1, 1, 1}, 1.9, 1.9);
  check_pair(posed(S, Vec3::Zero()), posed(S, Vec3(0, 0, 1.999)), 1.0, "vertex-vertex", &ck);
  check_pair(posed(S, Vec3::Zero()), posed(S, Vec3(1.0, 0, 0.999), Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()))),
             1.0, "edge-edge", &ck);
  EXPECT_LE(ck.not_converged, 1) << "of " << ck.checked;
}

TEST(ContactHard, AspectRatioOneToTen) {
  std::mt19937_64 rng(31);
  Check ck;
  const PolySuperellipsoid rod({1.0, 1.0, 0.1, 0.1, 0.1, 0.1}, 0.8, 1.2), plate({1.0, 1.0, 1.0, 1.0, 0.1, 0.1}, 1.0, 0.6);
  for (int i = 0; i < 30; ++i) {
    const auto& A = i % 2 ? rod : plate;
    const auto& B = i % 3 ? rod : plate;
    const auto k = validation::make_case(A, B, validation::random_unit(rng), 2e-3, validation::random_rotation(rng),
                                         Vec3::Zero(), validation::random_rotation(rng));
    check_pair(k.a(), k.b(), 1.0, "aspect #" + std::to_string(i), &ck);
  }
  EXPECT_EQ(ck.not_converged, 0);
}

TEST(ContactHard, DepthsFromTinyToDeep) {
  std::mt19937_64 rng(41);
  Check ck;
  const validation::ShapeRanges r = validation::ShapeRanges::of(validation::Group::PolySuperellipsoid);
  for (double d : {1e-9, 1e-7, 1e-5, 1e-3, 0.05, 0.2}) {
    for (int i = 0; i < 6; ++i) {
      const auto A = validation::random_shape(r, rng), B = validation::random_shape(r, rng);
      const auto k = validation::make_case(A, B, validation::random_unit(rng), d, validation::random_rotation(rng));
      const double size = k.mean_radius;
      const PosedShape a = k.a(), b = k.b();
      const auto dd = posed(A, Vec3::Zero());  // keep A, rescale the depth to the size below
      (void)dd;
      check_pair(a, b, size, "depth " + std::to_string(d) + " #" + std::to_string(i), &ck, {}, 1e-7);
    }
  }
  EXPECT_EQ(ck.not_converged, 0);
}

TEST(ContactHard, FarFromOriginSameAnswer) {
  std::mt19937_64 rng(51);
  const validation::ShapeRanges r = validation::ShapeRanges::of(validation::Group::PolySuperellipsoid);
  for (int i = 0; i < 30; ++i) {
    const auto A = validation::random_shape(r, rng), B = validation::random_shape(r, rng);
    const Vec3 c = validation::random_unit(rng);
    const Quat qb = validation::random_rotation(rng);
    const auto near = validation::make_case(A, B, c, 5e-3, qb);
    const auto far = validation::make_case(A, B, c, 5e-3, qb, Vec3(1e6, -1e6, 1e6));
    const Result rn = collide(near.a(), near.b()), rf = collide(far.a(), far.b());
    ASSERT_TRUE(rf.touching) << i;
    // The positions themselves round at 1e6 * 2^-52 ~ 2e-10: that, not the solver, limits.
    EXPECT_NEAR(rf.depth, rn.depth, 1e-8) << i;
    EXPECT_LT((rf.normal - rn.normal).norm(), 1e-5) << i;
    EXPECT_LT(((rf.point_a - far.position_a) - (rn.point_a - near.position_a)).norm(), 1e-6) << i;
    EXPECT_NEAR(rf.depth, 5e-3, 5e-6) << i;
  }
}

TEST(ContactHard, CoincidentCentres) {
  Check ck;
  std::mt19937_64 rng(61);
  const validation::ShapeRanges r = validation::ShapeRanges::of(validation::Group::PolySuperellipsoid);
  for (int i = 0; i < 10; ++i) {
    const auto A = validation::random_shape(r, rng), B = validation::random_shape(r, rng);
    const PosedShape a = posed(A, Vec3(1, 2, 3), validation::random_rotation(rng));
    const PosedShape b = posed(B, Vec3(1, 2, 3), validation::random_rotation(rng));
    check_pair(a, b, 1.0, "coincident #" + std::to_string(i), &ck, {}, 1e-5);
  }
  const auto sp = PolySuperellipsoid::sphere(1.0);
  const Result s = collide(posed(sp, Vec3::Zero()), posed(sp, Vec3::Zero()));
  EXPECT_TRUE(s.touching);
  EXPECT_NEAR(s.depth, 2.0, 1e-15);
  EXPECT_LE(ck.not_converged, 1);
}

TEST(ContactHard, NormalAlongThePoles) {
  Check ck;
  std::mt19937_64 rng(71);
  const validation::ShapeRanges r = validation::ShapeRanges::of(validation::Group::PolySuperellipsoid);
  for (int i = 0; i < 20; ++i) {
    const auto A = validation::random_shape(r, rng), B = validation::random_shape(r, rng);
    const Vec3 c = i % 2 ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ());
    const auto k = validation::make_case(A, B, c, 3e-3, i < 10 ? Quat::Identity() : validation::random_rotation(rng));
    const Result res = collide(k.a(), k.b());
    ASSERT_TRUE(res.touching) << i;
    ASSERT_TRUE(res.normal.allFinite());
    check_pair(k.a(), k.b(), 1.0, "pole #" + std::to_string(i), &ck);
  }
  EXPECT_EQ(ck.not_converged, 0);
}

TEST(ContactHard, IdenticalShapesMirrorPoses) {
  Check ck;
  std::mt19937_64 rng(81);
  const validation::ShapeRanges r = validation::ShapeRanges::of(validation::Group::PolySuperellipsoid);
  for (int i = 0; i < 10; ++i) {
    const auto S = validation::random_shape(r, rng);
    const Quat qa = validation::random_rotation(rng);
    // B: A turned half a revolution about an axis of the contact plane z = 0.
    const Quat half(Eigen::AngleAxisd(M_PI, Vec3(std::cos(i), std::sin(i), 0)));
    const PosedShape a = posed(S, Vec3(0, 0, -0.5), qa);
    PosedShape b = posed(S, Vec3::Zero(), half * qa);
    b.position = half.toRotationMatrix() * a.position;
    // Bring them to a small overlap along z.
    const double gap = support_overlap(a, b, Vec3::UnitZ());
    b.position.z() -= (0.004 - gap) * 0.5, const_cast<Vec3&>(a.position).z() += (0.004 - gap) * 0.5;
    check_pair(a, b, 1.0, "mirror #" + std::to_string(i), &ck);
  }
  EXPECT_EQ(ck.not_converged, 0);
}

TEST(ContactHard, NonConvergenceIsCountedAndReplayable) {
  // An absurdly small iteration budget forces the LM-only path to give up: the result must
  // say so, stay finite, be counted, and the replay line must parse as a pair.
  const PolySuperellipsoid A({1.0, 1.0, 0.8, 0.8, 0.5, 0.5}, 0.1, 0.1);
  const PosedShape a = posed(A, Vec3::Zero()), b = posed(A, Vec3(0.3, 0.2, 0.999), Quat(Eigen::AngleAxisd(1e-3, Vec3::UnitX())));
  Options opt;
  opt.algorithm = Options::Algorithm::LM;
  opt.max_iterations = 1;
  reset_counters();
  set_log_nonconvergence(false);
  const Result r = collide(a, b, opt);
  EXPECT_EQ(r.status, Status::NotConverged);
  EXPECT_TRUE(std::isfinite(r.depth));
  EXPECT_EQ(counters().not_converged.load(), 1);
  const std::string line = pair_json(a, b);
  EXPECT_NE(line.find("\"orientation\""), std::string::npos);
  EXPECT_EQ(line.find("nan"), std::string::npos);
}
