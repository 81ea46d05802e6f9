// Grazing contacts started from the previous step's normal, as in a settled DEM packing
// (bench/dem.md): overlaps of 1e-4..1e-3 of the grain size on blocky grains (e = 0.5, the
// LIGGGHTS bench shape), faces included. The seed's common-normal test alone (eps_t = 0)
// measures the support points' offset against |S_C| = the overlap and keeps iterating
// (or stalls and falls back to GJK) long after the normal is right; with eps_t the warm
// start must cost one or two support calls and give the same depth and normal.
#include <gtest/gtest.h>

#include <random>

#include "grains/contact/contact.h"
#include "grains/contact/validation.h"

using namespace grains;
using namespace grains::contact;

namespace {

struct Tally {
  long calls = 0, n = 0, not_converged = 0;
  double worst_depth = 0, worst_angle = 0;
};

// Constructed contacts of depth d, warm-started from the true normal turned by `tilt` rad
// (one DEM step's relative rotation), against the constructed answer.
Tally run(double eps_t, double tilt) {
  std::mt19937_64 rng(7);
  validation::ShapeRanges r;
  r.e_lo = r.e_hi = 0.5;
  r.l_lo = 1.0, r.l_hi = 2.0;
  r.ecc_lo = 0.3, r.ecc_hi = 0.7;
  Options opt;
  opt.eps_t = eps_t;
  Tally t;
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 400; ++i) {
    const PolySuperellipsoid A = validation::random_shape(r, rng), B = validation::random_shape(r, rng);
    // Every fourth pair face-on: the normal along one of A's axes (blocky faces, where the
    // support map is not smooth and LM converges slowly).
    Vec3 c = validation::random_unit(rng);
    if (i % 4 == 0) c = Vec3::Unit(i / 4 % 3) * (i % 8 < 4 ? 1.0 : -1.0);
    const double size = A.mean_radius() + B.mean_radius();
    const double d = size * (1e-4 + 9e-4 * u(rng));
    const auto k = validation::make_case(A, B, c, d, validation::random_rotation(rng));
    Vec3 axis = validation::random_unit(rng);
    axis -= axis.dot(k.normal) * k.normal;
    Vec3 warm = Eigen::AngleAxisd(tilt, axis.normalized()) * k.normal;
    const Result res = collide(k.a(), k.b(), opt, &warm);
    ++t.n;
    t.calls += res.support_calls;
    if (res.status == Status::NotConverged) ++t.not_converged;
    EXPECT_TRUE(res.touching) << i;
    EXPECT_TRUE(std::isfinite(res.depth)) << i;
    // Any normal's depth is an upper bound of the true one, and the constructed contact
    // may not be the shallowest: compare from above only where it is larger.
    t.worst_depth = std::max(t.worst_depth, (res.depth - d) / d);
    t.worst_angle = std::max(t.worst_angle, std::acos(std::min(1.0, res.normal.dot(k.normal))));
  }
  return t;
}

}  // namespace

TEST(ContactShallow, WarmStartCostsOneOrTwoCallsAndKeepsTheAnswer) {
  const Tally t = run(Options{}.eps_t, 1e-7);
  const double mean = double(t.calls) / double(t.n);
  EXPECT_LE(mean, 2.2) << "support calls per warm grazing contact";
  EXPECT_EQ(t.not_converged, 0);
  EXPECT_LE(t.worst_depth, 5e-6) << "relative depth error above the constructed depth (eps_t = 0: 1e-5)";
  EXPECT_LE(t.worst_angle, 1e-4) << "rad";
}

TEST(ContactShallow, SeedTestAloneIteratesOnGrazingContacts) {
  // The reason for eps_t: without it the same contacts cost ~17x the calls (22 per
  // contact, measured) for no better depth (its worst error is 1e-5, above the bound met
  // with eps_t).
  const Tally with = run(Options{}.eps_t, 1e-7), without = run(0.0, 1e-7);
  EXPECT_GT(double(without.calls), 3.0 * double(with.calls)) << with.calls << " vs " << without.calls;
}
