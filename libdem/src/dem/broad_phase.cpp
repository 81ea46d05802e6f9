// Broad phase: a neighbour list of bounding-sphere pairs closer than the Verlet skin, kept
// between steps and rebuilt only when the largest displacement (plus radius growth) since
// the last build could have let a pair through. Two builders (cell grid, sweep and prune)
// for the measurement in bench/dem.md; contact state is carried over by merging the sorted
// old and new lists.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include <omp.h>

#include "grains/dem/world.h"
#include "dem/domain.h"

namespace grains::dem {

namespace {
inline std::uint64_t key(std::uint32_t i, std::uint32_t j) {
  return (static_cast<std::uint64_t>(i) << 32) | j;
}
// A pair's place in the list: by its lower and higher local index, whichever grain is i.
// The list is kept in this order (memory order: neighbours in space stay neighbours in the
// contact loop), while each pair's roles follow the grains' ids (World::orient).
inline std::uint64_t slot_key(std::uint32_t i, std::uint32_t j) { return i < j ? key(i, j) : key(j, i); }
}  // namespace

bool World::need_rebuild(const MotionBound& m) const {
  // m: the largest displacement and radius growth since the last build, taken by the drift.
  if (!m.valid) return true;
  return 2 * (std::sqrt(m.d2) + m.grow) > skin_;
}

void World::build_grid_pairs(std::vector<std::uint32_t>& oi, std::vector<std::uint32_t>& oj) const {
  const std::size_t n = p.size();
  if (n < 2) return;
  Vec3 lo = p.x[0], hi = p.x[0];
  double rmax = 0;
  for (std::size_t k = 0; k < n; ++k) {
    lo = lo.cwiseMin(p.x[k]);
    hi = hi.cwiseMax(p.x[k]);
    rmax = std::max(rmax, p.radius[k]);
  }
  // Any candidate pair lies in neighbouring cells when the cell is at least the largest
  // possible interaction distance.
  double cell = 2 * rmax + skin_;
  std::array<long, 3> dims{};
  for (;;) {
    long total = 1;
    for (int a = 0; a < 3; ++a) {
      dims[a] = std::max(1L, static_cast<long>(std::floor((hi[a] - lo[a]) / cell)) + 1);
      total *= dims[a];
    }
    if (total <= static_cast<long>(4 * n + 64)) break;
    cell *= 1.5;
  }
  const long ncell = dims[0] * dims[1] * dims[2];
  std::vector<std::uint32_t> start(ncell + 1, 0), items(n), cell_of(n);
  for (std::size_t k = 0; k < n; ++k) {
    long c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::min(dims[a] - 1, static_cast<long>((p.x[k][a] - lo[a]) / cell));
    cell_of[k] = static_cast<std::uint32_t>((c[2] * dims[1] + c[1]) * dims[0] + c[0]);
    ++start[cell_of[k] + 1];
  }
  for (long c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) items[fill[cell_of[k]]++] = static_cast<std::uint32_t>(k);
  }
  // The candidates of each particle (j > i, sorted by j), in contiguous ranges of i per
  // thread, joined in thread order: the same list as one thread's, in the same order. The
  // search was a tenth of a consolidating 5000-sphere step and serial, the largest part of
  // two threads' step that did not scale (bench/dem.md, "Two threads").
  // Everything the search reads by value or raw pointer: captured by reference, the
  // compiler reloaded dims and the vectors' data after every push_back (17 % slower).
  auto search = [dims, skin = skin_, pos = p.x.data(), rad = p.radius.data(), start = start.data(), items = items.data(),
                 cell_of = cell_of.data()](std::size_t i0, std::size_t i1, std::vector<std::uint32_t>& li,
                                           std::vector<std::uint32_t>& lj) {
    std::vector<std::uint32_t> js;
    for (std::size_t i = i0; i < i1; ++i) {
      const long c = cell_of[i];
      const long cx = c % dims[0], cy = (c / dims[0]) % dims[1], cz = c / (dims[0] * dims[1]);
      js.clear();
      for (long z = std::max(0L, cz - 1); z <= std::min(dims[2] - 1, cz + 1); ++z)
        for (long y = std::max(0L, cy - 1); y <= std::min(dims[1] - 1, cy + 1); ++y)
          for (long x = std::max(0L, cx - 1); x <= std::min(dims[0] - 1, cx + 1); ++x) {
            const long cc = (z * dims[1] + y) * dims[0] + x;
            for (std::uint32_t e = start[cc]; e < start[cc + 1]; ++e) {
              const std::uint32_t j = items[e];
              if (j <= i) continue;
              const double r = rad[i] + rad[j] + skin;
              if ((pos[j] - pos[i]).squaredNorm() < r * r) js.push_back(j);
            }
          }
      std::sort(js.begin(), js.end());
      for (std::uint32_t j : js) {
        li.push_back(static_cast<std::uint32_t>(i));
        lj.push_back(j);
      }
    }
  };
  const int parts = static_cast<std::ptrdiff_t>(n) > par_min() ? omp_get_max_threads() : 1;
  if (parts == 1) {
    search(0, n, oi, oj);
    return;
  }
  std::vector<std::vector<std::uint32_t>> part_i(static_cast<std::size_t>(parts)), part_j(part_i.size());
#pragma omp parallel num_threads(parts)
  {
    const int t = omp_get_thread_num(), team = omp_get_num_threads();
    // A smaller team than asked for: its threads take the ranges of the missing ones too.
    for (int r = t; r < parts; r += team) {
      const auto ru = static_cast<std::size_t>(r), pu = static_cast<std::size_t>(parts);
      part_i[ru].reserve(oi.capacity() / pu + 16);
      part_j[ru].reserve(oi.capacity() / pu + 16);
      search(n * ru / pu, n * (ru + 1) / pu, part_i[ru], part_j[ru]);
    }
  }
  for (std::size_t r = 0; r < part_i.size(); ++r) {
    oi.insert(oi.end(), part_i[r].begin(), part_i[r].end());
    oj.insert(oj.end(), part_j[r].begin(), part_j[r].end());
  }
}

void World::build_sap_pairs(std::vector<std::uint32_t>& oi, std::vector<std::uint32_t>& oj) const {
  const std::size_t n = p.size();
  if (n < 2) return;
  // Sweep along the axis of largest spread.
  Vec3 lo = p.x[0], hi = p.x[0];
  for (std::size_t k = 0; k < n; ++k) {
    lo = lo.cwiseMin(p.x[k]);
    hi = hi.cwiseMax(p.x[k]);
  }
  int ax = 0;
  (hi - lo).maxCoeff(&ax);
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  const double h = 0.5 * skin_;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const double la = p.x[a][ax] - p.radius[a], lb = p.x[b][ax] - p.radius[b];
    return la < lb || (la == lb && a < b);
  });
  std::vector<std::uint64_t> found;
  for (std::size_t s = 0; s < n; ++s) {
    const std::uint32_t i = order[s];
    const double top = p.x[i][ax] + p.radius[i] + h;
    for (std::size_t u = s + 1; u < n; ++u) {
      const std::uint32_t j = order[u];
      if (p.x[j][ax] - p.radius[j] - h > top) break;
      const double r = p.radius[i] + p.radius[j] + skin_;
      if ((p.x[j] - p.x[i]).squaredNorm() < r * r) found.push_back(key(std::min(i, j), std::max(i, j)));
    }
  }
  std::sort(found.begin(), found.end());
  for (std::uint64_t k : found) {
    oi.push_back(static_cast<std::uint32_t>(k >> 32));
    oj.push_back(static_cast<std::uint32_t>(k & 0xffffffffu));
  }
}

std::vector<std::uint64_t> World::spatial_keys(const std::vector<Vec3>& x, const std::vector<double>& radius,
                                               std::size_t n) const {
  std::vector<std::uint64_t> keys(n);
  if (n == 0) return keys;
  Vec3 lo = x[0];
  double rmax = 0;
  for (std::size_t k = 0; k < n; ++k) {
    lo = lo.cwiseMin(x[k]);
    rmax = std::max(rmax, radius[k]);
  }
  const double cell = std::max(2 * rmax + skin_, 1e-300);
  for (std::size_t k = 0; k < n; ++k) {
    // Cells in z-y-x order: neighbours in memory are neighbours in space (along x at least).
    const auto c = ((x[k] - lo) / cell).cast<long>();
    keys[k] = (static_cast<std::uint64_t>(c.z()) << 42) | (static_cast<std::uint64_t>(c.y()) << 21) |
              static_cast<std::uint64_t>(c.x());
  }
  return keys;
}

void World::spatial_sort() {
  const std::size_t n = p.size();
  if (n < 2) return;
  const std::vector<std::uint64_t> keys = spatial_keys(p.x.vector(), p.radius.vector(), n);
  std::vector<std::uint32_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0u);
  std::stable_sort(perm.begin(), perm.end(), [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
  bool identity = true;
  for (std::size_t k = 0; k < n && identity; ++k) identity = perm[k] == k;
  if (identity) return;
  std::vector<std::uint32_t> inv(n);
  for (std::size_t k = 0; k < n; ++k) inv[perm[k]] = static_cast<std::uint32_t>(k);
  p.permute(perm);
  auto permute_vec = [&](std::vector<Vec3>& col) {
    std::vector<Vec3> out(col.size());
    for (std::size_t k = 0; k < n; ++k) out[k] = col[perm[k]];
    col.swap(out);
  };
  permute_vec(x_at_build_);
  {
    std::vector<double> out(n);
    for (std::size_t k = 0; k < n; ++k) out[k] = radius_at_build_[perm[k]];
    radius_at_build_.swap(out);
  }
  // Per-(wall, particle) plane contact state.
  const std::size_t nw = walls_.size();
  plane_contacts_.for_each_column([&](const ColumnInfo&, auto& col) {
    if (col.empty()) return;
    auto out = col;
    for (std::size_t w = 0; w < nw; ++w)
      for (std::size_t k = 0; k < n; ++k) out[w * n + k] = col[w * n + perm[k]];
    col.swap(out);
  });
  // Pair state: renumber (the roles stay with the grains' ids), re-sort by slot.
  const std::size_t np = pairs_.size();
  std::vector<std::uint64_t> keys2(np);
  std::vector<std::uint32_t> order(np);
  for (std::size_t k = 0; k < np; ++k) {
    pairs_.i[k] = inv[pairs_.i[k]];
    pairs_.j[k] = inv[pairs_.j[k]];
    keys2[k] = slot_key(pairs_.i[k], pairs_.j[k]);
    order[k] = static_cast<std::uint32_t>(k);
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return keys2[a] < keys2[b]; });
  PairStore sorted;
  sorted.resize(np, !pairs_.spring.empty(), !pairs_.cache.empty(), !pairs_.carry.empty());
  for (std::size_t k = 0; k < np; ++k) {
    const std::uint32_t o = order[k];
    sorted.i[k] = pairs_.i[o]; sorted.j[k] = pairs_.j[o];
    sorted.copy_state(k, pairs_, o);
  }
  pairs_ = std::move(sorted);
  permute_mesh_contacts(perm);
  for (Effect* e : active_effects) e->permute(perm);
}

void World::rebuild_neighbours() {
  if (dd_) {
    dd_->rebuild(*this);  // migration, ghosts, then the list (domain.cpp)
    return;
  }
  if (x_at_build_.size() == p.size() && opt.sort_every > 0 && ++rebuilds_since_sort_ >= opt.sort_every) {
    rebuilds_since_sort_ = 0;
    ++stats.sorts;  // on the schedule, whether or not it moves a grain (as a decomposed run counts)
    spatial_sort();
  }
  std::vector<std::uint32_t> ni, nj;
  ni.reserve(pairs_.size() + 16);
  nj.reserve(pairs_.size() + 16);
  if (opt.broad_phase == BroadPhaseKind::Grid) build_grid_pairs(ni, nj);
  else build_sap_pairs(ni, nj);
  const bool fric = materials.any_friction;
  PairStore next;
  next.resize(ni.size(), fric, uses_support_cache(), uses_carry());
  next.i = std::move(ni);
  next.j = std::move(nj);
  // Each pair's roles by the grains' ids (World::orient), then the state of pairs that stay
  // candidates carried over (both lists in slot order).
  for (std::size_t k = 0; k < next.size(); ++k)
    if (p.id[next.i[k]] > p.id[next.j[k]]) std::swap(next.i[k], next.j[k]);
  std::size_t o = 0;
  const std::size_t no = pairs_.size();
  for (std::size_t k = 0; k < next.size(); ++k) {
    const std::uint64_t kk = slot_key(next.i[k], next.j[k]);
    while (o < no && slot_key(pairs_.i[o], pairs_.j[o]) < kk) ++o;
    if (o < no && slot_key(pairs_.i[o], pairs_.j[o]) == kk) next.copy_state(k, pairs_, o);
  }
  pairs_ = std::move(next);
  index_pairs();
  x_at_build_ = p.x.vector();
  radius_at_build_ = p.radius.vector();
  ++stats.rebuilds;
}

void World::index_pairs() {
  // Per-particle list of its pairs, by the other grain's id: the reduction sums each grain's
  // contacts in this order, which is the same whatever the grains' places in memory (the
  // spatial sort, the thread split, the ranks of a decomposed run).
  const std::size_t n = p.size();
  off_.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    ++off_[pairs_.i[k] + 1];
    ++off_[pairs_.j[k] + 1];
  }
  for (std::size_t k = 0; k < n; ++k) off_[k + 1] += off_[k];
  ref_.resize(2 * pairs_.size());
  std::vector<std::uint32_t> fill(off_.begin(), off_.end() - 1);
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    ref_[fill[pairs_.i[k]]++] = static_cast<std::uint32_t>(2 * k);
    ref_[fill[pairs_.j[k]]++] = static_cast<std::uint32_t>(2 * k + 1);
  }
  auto partner_id = [&](std::uint32_t r) {
    const std::uint32_t c = r >> 1;
    return p.id[(r & 1u) ? pairs_.i[c] : pairs_.j[c]];
  };
  for (std::size_t k = 0; k < n; ++k)
    std::sort(ref_.begin() + off_[k], ref_.begin() + off_[k + 1],
              [&](std::uint32_t a, std::uint32_t b) { return partner_id(a) < partner_id(b); });
}

}  // namespace grains::dem
