#include "grains/fit/sample.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "grains/shape/mass_properties.h"
#include "residual.h"

namespace grains::fit {

std::vector<Vec3> sample_surface(const PolySuperellipsoid& shape, const Vec3& centre, const Eigen::Quaterniond& q,
                                 const SampleOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Mat3 R = q.normalized().toRotationMatrix();
  const double s[8] = {shape.radius(RxPos), shape.radius(RxNeg), shape.radius(RyPos), shape.radius(RyNeg),
                       shape.radius(RzPos), shape.radius(RzNeg), shape.e1(), shape.e2()};
  const double r_eq = std::cbrt(3.0 * mass_properties(shape).volume / (4.0 * M_PI));
  const Vec3 view_shape = R.transpose() * o.view.normalized();
  const std::size_t n_out = static_cast<std::size_t>(std::round(o.outliers * static_cast<double>(o.n)));
  const std::size_t n_surf = o.n - std::min(n_out, o.n);

  auto candidate = [&](Vec3& x, double& w) {
    Vec3 u(gauss(rng), gauss(rng), gauss(rng));
    u.normalize();
    const double d = detail::ray_surface_distance(s, u.data());
    x = d * u;
    const double c = std::max(shape.normal(x).dot(u), 1e-3);
    w = d * d / c;
  };
  // The acceptance bound: the largest weight of a pilot batch, with a margin.
  double w_max = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3 x;
    double w;
    candidate(x, w);
    w_max = std::max(w_max, w);
  }
  w_max *= 1.2;
  // The kept side: points with x . view >= the (missing)-quantile of the support extent.
  const double h_lo = -shape.support(-view_shape).dot(-view_shape);
  const double h_hi = shape.support(view_shape).dot(view_shape);
  const double cut = h_lo + o.missing * (h_hi - h_lo);

  std::vector<Vec3> pts;
  pts.reserve(o.n);
  while (pts.size() < n_surf) {
    Vec3 x;
    double w;
    candidate(x, w);
    if (uni(rng) * w_max > w) continue;
    if (o.missing > 0 && x.dot(view_shape) < cut) continue;
    Vec3 p = centre + R * x;
    if (o.noise > 0) p += o.noise * r_eq * Vec3(gauss(rng), gauss(rng), gauss(rng));
    pts.push_back(p);
  }
  if (n_out > 0) {
    Vec3 lo = pts.empty() ? centre : pts[0], hi = lo;
    for (const Vec3& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Vec3 mid = 0.5 * (lo + hi), half = 0.75 * (hi - lo);
    for (std::size_t i = 0; i < n_out; ++i) {
      const Vec3 p = mid + Vec3((2 * uni(rng) - 1) * half.x(), (2 * uni(rng) - 1) * half.y(), (2 * uni(rng) - 1) * half.z());
      // Insert at random positions so that a stride subsample sees them too.
      pts.insert(pts.begin() + static_cast<std::ptrdiff_t>(uni(rng) * static_cast<double>(pts.size())), p);
    }
  }
  return pts;
}

}  // namespace grains::fit
