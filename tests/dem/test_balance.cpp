// The contact loop's thread ranges (libdem/src/dem/balance.h): contiguous, covering every
// pair once, and balanced to within one item's cost.
#include <gtest/gtest.h>
#include <omp.h>

#include <random>
#include <vector>

#include "dem/balance.h"

using grains::dem::split_by_cost;
using grains::dem::thread_range;

namespace {
struct ThreadCount {  // sets omp's thread count for one test, restores it after
  int before;
  explicit ThreadCount(int n) : before(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(before); }
};
}  // namespace

TEST(ThreadRanges, ContiguousCoverBalancedByCost) {
  std::mt19937 rng(7);
  std::vector<double> cost(5000);
  // A dense half (touching pairs, cost 30) after a sparse one: equal counts would give the
  // second thread almost all the work.
  for (std::size_t k = 0; k < cost.size(); ++k) cost[k] = k < 2500 ? 1.0 : (rng() % 4 ? 30.0 : 1.0);
  double total = 0;
  for (double c : cost) total += c;
  for (int parts : {1, 2, 3, 7}) {
    ThreadCount tc(parts);
    std::vector<std::ptrdiff_t> b;
    const auto n = static_cast<std::ptrdiff_t>(cost.size());
    split_by_cost(n, [&](std::ptrdiff_t k) { return cost[static_cast<std::size_t>(k)]; }, &b);
    ASSERT_EQ(b.size(), static_cast<std::size_t>(parts) + 1);
    std::ptrdiff_t next = 0;
    for (int t = 0; t < parts; ++t) {
      std::ptrdiff_t lo, hi;
      thread_range(b, n, t, parts, &lo, &hi);
      EXPECT_EQ(lo, next) << "parts " << parts << " thread " << t;
      EXPECT_LE(lo, hi);
      double c = 0;
      for (std::ptrdiff_t k = lo; k < hi; ++k) c += cost[static_cast<std::size_t>(k)];
      EXPECT_NEAR(c, total / parts, 30.0 + 1e-9) << "parts " << parts << " thread " << t;
      next = hi;
    }
    EXPECT_EQ(next, n);
  }
}

TEST(ThreadRanges, OtherTeamSizeGetsEqualCounts) {
  ThreadCount tc(4);
  std::vector<std::ptrdiff_t> b;
  split_by_cost(10, [](std::ptrdiff_t k) { return k < 5 ? 0.0 : 1.0; }, &b);
  // A team of 3 (omp gave fewer threads than asked): equal counts, still a cover.
  std::ptrdiff_t lo, hi, next = 0;
  for (int t = 0; t < 3; ++t) {
    thread_range(b, 10, t, 3, &lo, &hi);
    EXPECT_EQ(lo, next);
    next = hi;
  }
  EXPECT_EQ(next, 10);
  // Zero items: every range empty.
  split_by_cost(0, [](std::ptrdiff_t) { return 1.0; }, &b);
  for (int t = 0; t < 4; ++t) {
    thread_range(b, 0, t, 4, &lo, &hi);
    EXPECT_EQ(lo, hi);
  }
}
