// Contiguous, cost-balanced thread ranges for the contact loops.
//
// Why contiguous: pairs are sorted by their first particle and particles by space, so a
// contiguous range keeps most of a thread's particles its own; the integration loops
// (schedule(static)) write those particles on the same core. An interleaved schedule
// (dynamic or static with small chunks) made each core fetch the other's particle and pair
// cache lines every step: on a settled poly packing the two threads' contact loops then took
// more CPU in all than one thread, and schedule(dynamic, 64) ran slower than one plain
// static split (measured in bench/dem.md).
// Why balanced: a pair that touches costs tens of times one whose bounding spheres are apart
// or whose gap is proven, and touching pairs crowd where the packing is dense (the bottom
// of a settled box), so equal counts leave one thread with much more work.
#pragma once

#include <cstddef>
#include <vector>

#include <omp.h>

namespace grains::dem {

// A neighbour pair's cost in the contact loop, in units of a pair whose bounding spheres are
// apart (or whose gap is proven): a touching non-spherical pair's solve costs ~30 of them,
// two touching spheres ~3. The thread split below weighs pairs so, and so does the domain
// decomposition's partition (dem/domain.cpp).
inline double pair_cost(bool touching, bool both_spheres) { return touching ? (both_spheres ? 3.0 : 30.0) : 1.0; }

// Splits [0, n) into omp_get_max_threads() contiguous ranges of about equal total cost,
// cost(k) >= 0 (a cheap estimate from last step's state): bounds gets the parts + 1 ends.
// Allocates only when the thread count grows.
template <class Cost>
void split_by_cost(std::ptrdiff_t n, Cost cost, std::vector<std::ptrdiff_t>* bounds) {
  const int parts = omp_get_max_threads();
  bounds->resize(static_cast<std::size_t>(parts) + 1);
  double total = 0;
  for (std::ptrdiff_t k = 0; k < n; ++k) total += cost(k);
  (*bounds)[0] = 0;
  std::ptrdiff_t k = 0;
  double acc = 0;
  for (int t = 1; t < parts; ++t) {
    const double target = total * t / parts;
    while (k < n && acc + cost(k) <= target) acc += cost(k++);
    (*bounds)[static_cast<std::size_t>(t)] = k;
  }
  (*bounds)[static_cast<std::size_t>(parts)] = n;
}

// Thread t's range of a team of `team` threads. A team of another size than the split was
// made for (omp may give fewer threads) gets equal counts.
inline void thread_range(const std::vector<std::ptrdiff_t>& bounds, std::ptrdiff_t n, int t, int team,
                         std::ptrdiff_t* begin, std::ptrdiff_t* end) {
  if (team + 1 == static_cast<int>(bounds.size())) {
    *begin = bounds[static_cast<std::size_t>(t)];
    *end = bounds[static_cast<std::size_t>(t) + 1];
  } else {
    *begin = n * t / team;
    *end = n * (t + 1) / team;
  }
}

}  // namespace grains::dem
