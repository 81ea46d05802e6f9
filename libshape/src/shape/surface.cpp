#include "grains/shape/surface.h"

#include <array>
#include <cmath>
#include <vector>

#include "shape/unit_superellipsoid.h"

namespace grains {

Vec3 cube_map_point(const PolySuperellipsoid& shape, const Vec3& q) { return detail::cube_map_point(shape, q); }

namespace {

// Tanh-sinh nodes on [0, 1] at step h: x = 1 / (1 + exp(-pi sinh tau)),
// w = dx/dtau = pi cosh(tau) x (1 - x), for tau = j h, |tau| <= tau_max.
// tau_max = 3.5 puts the outermost weights near 1e-21: far below any requested accuracy for
// the bounded integrands used here.
struct Nodes {
  std::vector<double> x, w;
  int half = 0;  // index j runs over -half..half, stored at j + half
};

Nodes tanh_sinh_nodes(int level) {
  constexpr double tau_max = 3.5;
  const double h = std::ldexp(1.0, -level);
  Nodes n;
  n.half = static_cast<int>(std::ceil(tau_max / h));
  n.x.resize(2 * n.half + 1);
  n.w.resize(2 * n.half + 1);
  for (int j = -n.half; j <= n.half; ++j) {
    const double tau = j * h;
    const double e = std::exp(-M_PI * std::sinh(tau));
    const double x = 1.0 / (1.0 + e);
    const double one_minus_x = e / (1.0 + e);
    n.x[j + n.half] = x;
    n.w[j + n.half] = M_PI * std::cosh(tau) * x * one_minus_x;
  }
  return n;
}

}  // namespace

SurfaceArea surface_area_estimate(const PolySuperellipsoid& shape, const SurfaceAreaOptions& opt) {
  const detail::UnitSuperellipsoid unit{shape.e1(), shape.e2()};
  const double e2 = shape.e2();
  // Work with radii scaled by the largest one so (r r)^2 cannot overflow for extreme radii.
  const double rmax = shape.max_radius();
  const auto& r = shape.radii();
  // Octant weights (r_y r_z, r_x r_z, r_x r_y) for the eight sign patterns.
  std::array<Vec3, 8> wts;
  for (int o = 0; o < 8; ++o) {
    const double a = r[RxPos + (o & 1)] / rmax, b = r[RyPos + ((o >> 1) & 1)] / rmax,
                 c = r[RzPos + ((o >> 2) & 1)] / rmax;
    wts[o] = Vec3(b * c, a * c, a * b);
  }
  // Integrand summed over the 24 (octant, face) patches at face coordinates (s, t):
  // the x-face q = (1, s, t) gives the y-face q = (s, 1, t) too, because F1 is symmetric in
  // x and y (swap the gradient's x and y components); the z-face q = (s, t, 1) is separate.
  auto integrand = [&](double s, double t) {
    Vec3 g;
    double f = unit.value_gradient(Vec3(1.0, s, t), g);
    double fac = 0.5 * e2 * std::pow(f, -e2 - 1.0);
    double sum = 0;
    for (const Vec3& w : wts) {
      sum += fac * std::sqrt(std::pow(w.x() * g.x(), 2) + std::pow(w.y() * g.y(), 2) + std::pow(w.z() * g.z(), 2));
      sum += fac * std::sqrt(std::pow(w.x() * g.y(), 2) + std::pow(w.y() * g.x(), 2) + std::pow(w.z() * g.z(), 2));
    }
    f = unit.value_gradient(Vec3(s, t, 1.0), g);
    fac = 0.5 * e2 * std::pow(f, -e2 - 1.0);
    for (const Vec3& w : wts)
      sum += fac * std::sqrt(std::pow(w.x() * g.x(), 2) + std::pow(w.y() * g.y(), 2) + std::pow(w.z() * g.z(), 2));
    return sum;
  };

  SurfaceArea out;
  constexpr int first_level = 2, min_levels = 3;
  double sum = 0, previous = 0;
  for (int level = first_level; level <= std::max(opt.max_level, first_level); ++level) {
    const Nodes n = tanh_sinh_nodes(level);
    const bool nested = level > first_level;
    // Nodes with an even index (relative to the centre) existed at the previous level.
    for (int i = -n.half; i <= n.half; ++i) {
      for (int j = -n.half; j <= n.half; ++j) {
        if (nested && (i % 2 == 0) && (j % 2 == 0)) continue;
        sum += n.w[i + n.half] * n.w[j + n.half] * integrand(n.x[i + n.half], n.x[j + n.half]);
        out.evaluations += 2;
      }
    }
    const double h = std::ldexp(1.0, -level);
    const double estimate = h * h * sum;
    out.level = level;
    if (level > first_level) {
      out.error_estimate = std::abs(estimate - previous);
      out.area = estimate;
      out.converged = out.error_estimate <= opt.rel_tol * std::abs(estimate);
      if (out.converged && level >= first_level + min_levels - 1) break;
    }
    previous = estimate;
    out.area = estimate;
  }
  out.area *= rmax * rmax;
  out.error_estimate *= rmax * rmax;
  return out;
}

double surface_area(const PolySuperellipsoid& shape) { return surface_area_estimate(shape).area; }

}  // namespace grains
