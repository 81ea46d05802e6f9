// The bed's free surface and void ratio (grains/dem/bed.h).
#include "grains/dem/bed.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "grains/dem/world.h"

namespace grains::dem {

BedMeasure bed_measure(const World& w) {
  BedMeasure b;
  Vec3 lo = w.domain_lo, hi = w.domain_hi;
  if (w.box) {
    lo = w.box->lo(w.walls());
    hi = w.box->hi(w.walls());
  }
  b.floor = b.surface = lo.z();
  // Over every rank's own grains: exact sums, column tops as maxima.
  const std::size_t n = w.owned();
  const std::int64_t grains = w.total(static_cast<std::int64_t>(n));
  if (grains == 0 || !((hi - lo).minCoeff() > 0)) return b;
  ExactSum diameters;
  for (std::size_t k = 0; k < n; ++k) diameters.add(2 * w.shape_of(k).equivalent_radius());
  const double mean_d = w.total(diameters) / static_cast<double>(grains);
  const double width = 2 * mean_d;
  const int nx = std::max(1, static_cast<int>((hi.x() - lo.x()) / width));
  const int ny = std::max(1, static_cast<int>((hi.y() - lo.y()) / width));
  std::vector<double> top(static_cast<std::size_t>(nx) * ny, lo.z());
  const Vec3 up = Vec3::UnitZ();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& x = w.particles().x[k];
    const int i = std::clamp(static_cast<int>(std::floor((x.x() - lo.x()) / (hi.x() - lo.x()) * nx)), 0, nx - 1);
    const int j = std::clamp(static_cast<int>(std::floor((x.y() - lo.y()) / (hi.y() - lo.y()) * ny)), 0, ny - 1);
    double& t = top[static_cast<std::size_t>(j) * nx + i];
    t = std::max(t, w.posed(k).support(up).z());
  }
  w.max_over_ranks(top.data(), static_cast<int>(top.size()));
  std::sort(top.begin(), top.end());
  const std::size_t m = top.size();
  b.surface = m % 2 ? top[m / 2] : 0.5 * (top[m / 2 - 1] + top[m / 2]);
  b.columns = static_cast<int>(m);
  ExactSum solid_sum;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = w.shape_of(k).equivalent_radius();
    const double t = std::clamp((b.surface - w.particles().x[k].z()) / r, -1.0, 1.0);
    // The volume of a sphere's cap below a plane at height t r above its centre, as a fraction.
    solid_sum.add(w.shape_of(k).volume() * (1 + t) * (1 + t) * (2 - t) / 4);
  }
  const double solid = w.total(solid_sum);
  const double bed = (hi.x() - lo.x()) * (hi.y() - lo.y()) * (b.surface - b.floor);
  b.void_ratio = solid > 0 && bed > 0 ? bed / solid - 1 : 0;
  return b;
}

}  // namespace grains::dem
