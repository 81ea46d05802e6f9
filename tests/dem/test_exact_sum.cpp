// ExactSum: the sum that makes loads and measurements independent of the grains' order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "grains/dem/exact_sum.h"

using grains::dem::ExactSum;

namespace {
double sum_of(const std::vector<double>& v) {
  ExactSum s;
  for (double x : v) s.add(x);
  return s.value();
}
}  // namespace

TEST(ExactSum, CancellationIsExact) {
  EXPECT_EQ(sum_of({1e16, 1.0, -1e16}), 1.0);  // a plain sum gives 0
  EXPECT_EQ(sum_of({1e300, 1e-300, -1e300}), 1e-300);
  EXPECT_EQ(sum_of({0.1, 0.2, -0.3}), 0.1 + 0.2 - 0.3 == 0 ? 0.0 : sum_of({0.2, -0.3, 0.1}));
  EXPECT_EQ(sum_of({}), 0.0);
  EXPECT_EQ(sum_of({-2.5}), -2.5);
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(sum_of({tiny, tiny, tiny}), 3 * tiny);
  const double big = std::numeric_limits<double>::max();
  EXPECT_EQ(sum_of({big, -big, big}), big);
}

TEST(ExactSum, IntegersAndHalvesAreExact) {
  // Every partial sum of these is a multiple of 2^-20 below 2^40: exactly representable, so
  // the value must equal the plain sum in any order.
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<long long> u(-(1LL << 30), 1LL << 30);
  std::vector<double> v;
  double plain = 0;
  for (int k = 0; k < 1000; ++k) {
    v.push_back(std::ldexp(static_cast<double>(u(rng)), -20));
    plain += v.back();
  }
  EXPECT_EQ(sum_of(v), plain);
}

TEST(ExactSum, OrderDoesNotChangeTheBits) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> m(-1, 1);
  std::uniform_int_distribution<int> e(-60, 60);
  std::vector<double> v;
  for (int k = 0; k < 5000; ++k) v.push_back(std::ldexp(m(rng), e(rng)));
  const double a = sum_of(v);
  long double ref = 0;  // a close reference: the sorted long-double sum
  {
    std::vector<double> s = v;
    std::sort(s.begin(), s.end(), [](double x, double y) { return std::abs(x) < std::abs(y); });
    for (double x : s) ref += x;
  }
  EXPECT_NEAR(a, static_cast<double>(ref), 1e-15 * std::abs(a) + 1e-300);
  for (int t = 0; t < 5; ++t) {
    std::shuffle(v.begin(), v.end(), rng);
    EXPECT_EQ(sum_of(v), a);
  }
  // Split in parts added on their own (threads, ranks), then merged: the same bits.
  ExactSum p1, p2, p3;
  for (std::size_t k = 0; k < v.size(); ++k) (k % 3 == 0 ? p1 : k % 3 == 1 ? p2 : p3).add(v[k]);
  p2.merge(p3);
  p1.merge(p2);
  EXPECT_EQ(p1.value(), a);
}

TEST(ExactSum, NonFiniteTermsGiveWhatAPlainSumGives) {
  EXPECT_EQ(sum_of({1.0, INFINITY, 2.0}), INFINITY);
  EXPECT_EQ(sum_of({-INFINITY, 2.0}), -INFINITY);
  EXPECT_TRUE(std::isnan(sum_of({INFINITY, -INFINITY})));
  EXPECT_TRUE(std::isnan(sum_of({1.0, NAN})));
}
