// The seed's section 5.3.3 protocol, reduced (300 pairs per group; the bench runs 10^4):
// random pairs with a known contact, errors of contact point and depth, support calls,
// separated pairs excluded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "grains/contact/contact.h"
#include "grains/contact/validation.h"

using namespace grains;
using namespace grains::contact;
using validation::Group;

namespace {

struct Stats {
  std::vector<double> point_err, depth_err;
  std::vector<int> calls;
  int missed = 0, nan = 0, not_converged = 0;
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * v.size()))];
}

Stats run_contacts(Group g, const Options& opt, int n, std::uint64_t seed) {
  const auto cases = validation::random_cases(g, n, 0.0, 0.01, seed);
  Stats s;
  for (const auto& k : cases) {
    const Result r = collide(k.a(), k.b(), opt);
    if (!(std::isfinite(r.depth) && r.normal.allFinite() && r.point_a.allFinite() && r.point_b.allFinite())) ++s.nan;
    if (!r.touching) ++s.missed;
    if (r.status == Status::NotConverged) ++s.not_converged;
    const double pe = std::max((r.point_a - k.point_a).norm(), (r.point_b - k.point_b).norm()) / k.mean_radius;
    s.point_err.push_back(pe);
    s.depth_err.push_back(std::abs(r.depth - k.depth) / k.depth);
    s.calls.push_back(r.support_calls);
  }
  return s;
}

class ContactValidation : public ::testing::TestWithParam<Group> {};

}  // namespace

TEST_P(ContactValidation, ContactingPairsAccurateNoMissNoNaN) {
  const Stats s = run_contacts(GetParam(), Options{}, 300, 100 + int(GetParam()));
  EXPECT_EQ(s.nan, 0);
  EXPECT_EQ(s.missed, 0);
  EXPECT_EQ(s.not_converged, 0);
  // 99.9 % target: with 300 pairs, at most one above 1e-3 (the bench measures 3 x 10^4).
  const auto above = [](const std::vector<double>& v) { return std::count_if(v.begin(), v.end(), [](double e) { return !(e < 1e-3); }); };
  EXPECT_LE(above(s.point_err), 1) << "p99 point error " << quantile(s.point_err, 0.99);
  EXPECT_LE(above(s.depth_err), 1) << "p99 depth error " << quantile(s.depth_err, 0.99);
  // Cost: the seed's single cold start takes a median of at most 12 support calls; the
  // default also starts again from the axes on pointed shapes (Options::cold_multistart),
  // which about half of these pairs have (an exponent above 1.4).
  auto median_calls = [](std::vector<int> calls) {
    std::sort(calls.begin(), calls.end());
    return calls[calls.size() / 2];
  };
  Options single;
  single.cold_multistart = false;
  const Stats s1 = run_contacts(GetParam(), single, 300, 100 + int(GetParam()));
  EXPECT_EQ(s1.missed, 0);
  EXPECT_LE(median_calls(s1.calls), 12) << "median support calls, single cold start";
  EXPECT_LE(median_calls(s.calls), 250) << "median support calls, cold with multistart";
}

TEST_P(ContactValidation, SeparatedPairsNeverTouch) {
  const auto cases = validation::random_cases(GetParam(), 300, -0.25, -1e-6, 200 + int(GetParam()));
  int touching = 0, zero_iter = 0;
  for (const auto& k : cases) {
    const Result r = collide(k.a(), k.b());
    ASSERT_TRUE(std::isfinite(r.depth));
    touching += r.touching;
    zero_iter += r.iterations == 0;
    if (!r.touching && r.method != Method::None) {
      EXPECT_LE(-r.depth, -k.depth + 1e-9) << "|depth| of a separated pair is a lower bound of the gap";
    }
  }
  EXPECT_EQ(touching, 0);
  EXPECT_GT(zero_iter, 150) << "most separated pairs go at the first evaluation (seed: 66-70 %)";
}

TEST_P(ContactValidation, WarmStartAfterSmallMotion) {
  const auto cases = validation::random_cases(GetParam(), 300, 0.0, 0.01, 300 + int(GetParam()));
  std::mt19937_64 rng(5);
  std::vector<int> calls;
  int missed = 0;
  for (const auto& k : cases) {
    Vec3 warm = Vec3::Zero();
    collide(k.a(), k.b(), Options{}, &warm);
    // A typical DEM step: relative motion 1e-4 of the size, a small rotation of B.
    PosedShape b = k.b();
    b.position += 1e-4 * k.mean_radius * validation::random_unit(rng);
    const Vec3 axis = validation::random_unit(rng);
    b.rotation = Eigen::AngleAxisd(1e-4, axis).toRotationMatrix() * b.rotation;
    const Result cold = collide(k.a(), b, Options{});
    const Result r = collide(k.a(), b, Options{}, &warm);
    calls.push_back(r.support_calls);
    missed += cold.touching != r.touching;
    if (cold.touching && r.touching) {
      EXPECT_NEAR(r.depth, cold.depth, 1e-6 * k.mean_radius);
    }
  }
  std::sort(calls.begin(), calls.end());
  EXPECT_LE(calls[calls.size() / 2], 4) << "median support calls, warm";
  EXPECT_EQ(missed, 0);
}

INSTANTIATE_TEST_SUITE_P(Groups, ContactValidation,
                         ::testing::Values(Group::PolySuperellipsoid, Group::Superellipsoid, Group::Ellipsoid),
                         [](const auto& info) {
                           switch (info.param) {
                             case Group::PolySuperellipsoid: return std::string("PolySuperellipsoid");
                             case Group::Superellipsoid: return std::string("Superellipsoid");
                             default: return std::string("Ellipsoid");
                           }
                         });
