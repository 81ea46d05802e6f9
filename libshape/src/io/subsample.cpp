// Voxel-grid subsampling of big clouds (docs/fit.md, "Big clouds"): one point per occupied
// cell of a cubic grid, so that the subsample is spread evenly over the surface whatever the
// scanner's density. PCL's VoxelGrid keeps the cell's centroid instead, which is not a
// scanned point and lies inside a curved surface.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "grains/io/scan.h"

namespace grains::io {
namespace {

struct Cells {
  Vec3 lo;
  double edge;
  std::uint64_t key(const Vec3& p) const {
    const Vec3 t = (p - lo) / edge;
    const auto c = [&](int k) { return static_cast<std::uint64_t>(std::max(0.0, std::floor(t[k]))) & 0x1FFFFF; };
    return c(0) | (c(1) << 21) | (c(2) << 42);
  }
};

std::size_t occupied(std::span<const Vec3> pts, const Cells& g) {
  std::unordered_map<std::uint64_t, char> seen;
  seen.reserve(pts.size() / 4 + 16);
  for (const Vec3& p : pts) seen.emplace(g.key(p), 0);
  return seen.size();
}

}  // namespace

std::vector<std::size_t> voxel_grid_subsample(std::span<const Vec3> pts, std::size_t target, double* spread) {
  std::vector<std::size_t> out;
  if (spread) *spread = 0;
  if (target == 0 || pts.size() <= target) {
    out.resize(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) out[i] = i;
    return out;
  }
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec3 ext = (hi - lo).cwiseMax(1e-12 * (hi - lo).maxCoeff());
  // A surface of extents a, b, c has an area of the order of 2 (ab + bc + ca); a cell of edge h
  // holds about h^2 of it. Then the edge is corrected by the count it gives (cells cut the
  // surface obliquely, a cloud may be a partial surface) until within 20 % of the target.
  const double area = 2.0 * (ext.x() * ext.y() + ext.y() * ext.z() + ext.z() * ext.x());
  Cells g{lo, std::sqrt(area / static_cast<double>(target))};
  // 2^21 cells per axis at most.
  g.edge = std::max(g.edge, ext.maxCoeff() / 2.0e6);
  for (int pass = 0; pass < 6; ++pass) {
    const double n = static_cast<double>(occupied(pts, g));
    const double ratio = n / static_cast<double>(target);
    if (ratio > 0.8 && ratio < 1.25) break;
    g.edge *= std::clamp(std::sqrt(ratio), 0.5, 2.0);
  }
  // Per cell one point drawn by a hash of its index, blind to where in the cell it lies: the
  // point nearest the cell's centre (or the centroid) would favour points whose noise moves
  // them towards the centre, widening the subsample's scatter about the surface (measured:
  // twice the noise on a noisy cloud) and pulling the fit.
  auto draw = [](std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  std::unordered_map<std::uint64_t, std::pair<std::uint64_t, std::size_t>> best;
  best.reserve(2 * target);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::uint64_t r = draw(i);
    auto [it, fresh] = best.try_emplace(g.key(pts[i]), r, i);
    if (!fresh && r < it->second.first) it->second = {r, i};
  }
  out.reserve(best.size());
  for (const auto& [k, v] : best) out.push_back(v.second);
  if (spread) {
    // The farthest any point lies from the point kept for its cell.
    double far2 = 0;
    for (const Vec3& p : pts) far2 = std::max(far2, (p - pts[best.find(g.key(p))->second.second]).squaredNorm());
    *spread = std::sqrt(far2);
  }
  std::sort(out.begin(), out.end());  // input order: deterministic, whatever the hash order
  return out;
}

}  // namespace grains::io
