// An independent reference for the true distance: a dense sampling of the posed surface,
// made without the fit module (F from the shape's own inside_outside, its homogeneity for
// the radial surface point, and the shape's support map), brute-force nearest sample, then a
// grid zoom in the radial chart around it. It gives a real surface point for every query,
// so its distance is an upper bound on the true one, tight to the zoom's last step.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "grains/shape/poly_superellipsoid.h"

namespace fit_test {

class DenseSurface {
 public:
  // n: grid cells per cube face edge (6 n^2 radial samples plus as many support samples).
  explicit DenseSurface(const grains::PolySuperellipsoid& s, int n = 120) : s_(s), n_(n) {
    for (int f = 0; f < 6; ++f)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const grains::Vec3 u = dir(f, -1 + (2 * i + 1.0) / n, -1 + (2 * j + 1.0) / n);
          pts_.push_back(radial(u));
          pts_.push_back(s.support(u));
        }
    // The angle parametrisation too: dense where both charts above are sparse (the rims of
    // thin octants, the edges of blocky ones, a radius near the floor).
    for (int i = 0; i <= 2 * n; ++i)
      for (int j = 0; j < 4 * n; ++j) {
        const double eta = -M_PI / 2 + M_PI * i / (2.0 * n), om = -M_PI + 2 * M_PI * j / (4.0 * n);
        apts_.push_back(angle(eta, om));
        apar_.emplace_back(eta, om);
      }
  }

  // Distance from p (shape frame) to the sampled surface, refined by a grid zoom.
  double distance(const grains::Vec3& p) const {
    double best = std::numeric_limits<double>::infinity();
    grains::Vec3 bx = pts_[0];
    for (const auto& x : pts_) {
      const double d2 = (x - p).squaredNorm();
      if (d2 < best) best = d2, bx = x;
    }
    grains::Vec3 u = bx.normalized();
    double step = 2.0 / n_;  // about one cell, in tangent units
    for (int level = 0; level < 5; ++level) {
      const grains::Vec3 a = std::abs(u.x()) < 0.6 ? grains::Vec3(1, 0, 0) : grains::Vec3(0, 1, 0);
      const grains::Vec3 t1 = u.cross(a).normalized(), t2 = u.cross(t1);
      grains::Vec3 ub = u;
      for (int i = -5; i <= 5; ++i)
        for (int j = -5; j <= 5; ++j) {
          const grains::Vec3 v = (u + step * (0.3 * i * t1 + 0.3 * j * t2)).normalized();
          const double d2 = (radial(v) - p).squaredNorm();
          if (d2 < best) best = d2, ub = v;
        }
      u = ub;
      step *= 0.25;
    }
    // Zoom in the angle chart from its nearest sample.
    double abest = std::numeric_limits<double>::infinity();
    std::size_t ka = 0;
    for (std::size_t k = 0; k < apts_.size(); ++k) {
      const double d2 = (apts_[k] - p).squaredNorm();
      if (d2 < abest) abest = d2, ka = k;
    }
    auto [eta, om] = apar_[ka];
    double astep = M_PI / (2.0 * n_);
    for (int level = 0; level < 8; ++level) {
      double be = eta, bo = om;
      for (int i = -5; i <= 5; ++i)
        for (int j = -5; j <= 5; ++j) {
          const double e = std::clamp(eta + 0.3 * i * astep, -M_PI / 2, M_PI / 2), o = om + 0.3 * j * astep;
          const double d2 = (angle(e, o) - p).squaredNorm();
          if (d2 < abest) abest = d2, be = e, bo = o;
        }
      eta = be, om = bo;
      astep *= 0.25;
    }
    return std::sqrt(std::min(best, abest));
  }

 private:
  static grains::Vec3 dir(int face, double a, double b) {
    const int ax = face / 2;
    grains::Vec3 v;
    v[ax] = face % 2 ? -1.0 : 1.0;
    v[(ax + 1) % 3] = a;
    v[(ax + 2) % 3] = b;
    return v.normalized();
  }
  // F is homogeneous of degree 2/e2: the surface point on the ray u is F(u)^(-e2/2) u.
  grains::Vec3 radial(const grains::Vec3& u) const { return std::pow(s_.inside_outside(u), -0.5 * s_.e2()) * u; }

  // x = r sgn(c_eta c_om) |c_eta|^e2 |c_om|^e1, y likewise with s_om, z = r sgn(s_eta) |s_eta|^e2,
  // each with the radius of its octant: F = 1 exactly.
  grains::Vec3 angle(double eta, double om) const {
    auto sp = [](double v, double e) { return std::copysign(std::pow(std::abs(v), e), v); };
    const double ce = sp(std::cos(eta), s_.e2());
    grains::Vec3 x(ce * sp(std::cos(om), s_.e1()), ce * sp(std::sin(om), s_.e1()), sp(std::sin(eta), s_.e2()));
    const auto& r = s_.radii();
    for (int k = 0; k < 3; ++k) x[k] *= x[k] >= 0 ? r[2 * k] : r[2 * k + 1];
    return x;
  }

  grains::PolySuperellipsoid s_;
  int n_;
  std::vector<grains::Vec3> pts_;
  std::vector<grains::Vec3> apts_;
  std::vector<std::pair<double, double>> apar_;
};

}  // namespace fit_test

#include <gtest/gtest.h>

#include <random>

#include "grains/fit/fit.h"

namespace fit_test {

// The fit's reported true distances against the dense reference: on every point of a seeded
// random subset and on the report's farthest point (whose distance is the reported max), the reported distance is never
// farther than the dense sampling's (a real surface point), and the subset's RMS and the
// max agree within rms_tol and max_tol (relative). `points` in the fit's input frame.
inline void expect_true_distances(const grains::fit::FitResult& f, const std::vector<grains::Vec3>& points,
                                  const grains::Vec3& offset = grains::Vec3::Zero(), double rms_tol = 0.02,
                                  double max_tol = 0.05, std::size_t subset = 200) {
  using grains::Vec3;
  const grains::fit::SurfaceDistance dist(f.shape);
  const DenseSurface dense(f.shape);
  const grains::Mat3 Rt = f.orientation.toRotationMatrix().transpose();
  const Vec3 c = f.centre - offset;
  const std::size_t arg = f.report.max_distance_index;
  ASSERT_LT(arg, points.size());
  // The report's farthest point is at the reported max (same shape, pose and points).
  const double mx = std::abs(dist(Rt * (points[arg] - c)));
  EXPECT_NEAR(f.report.max_distance, mx, 1e-6 * mx);
  std::mt19937_64 rng(17);
  std::vector<std::size_t> pick{arg};
  for (std::size_t k = 0; k < std::min(subset, points.size()); ++k) pick.push_back(rng() % points.size());
  const double size = f.shape.max_radius();
  double s_rep = 0, s_dense = 0, worst_over = 0;
  for (std::size_t k = 0; k < pick.size(); ++k) {
    const std::size_t i = pick[k];
    const Vec3 l = Rt * (points[i] - c);
    const double d = std::abs(dist(l)), ref = dense.distance(l);
    worst_over = std::max(worst_over, (d - ref) / size);
    if (k == 0) {
      EXPECT_NEAR(mx, ref, max_tol * ref) << "max: reported " << mx << ", dense sampling " << ref;
      continue;
    }
    s_rep += d * d, s_dense += ref * ref;
  }
  EXPECT_LT(worst_over, 1e-6) << "a reported distance exceeds a sampled surface point's";
  const double m = static_cast<double>(pick.size() - 1);
  const double r_rep = std::sqrt(s_rep / m), r_dense = std::sqrt(s_dense / m);
  EXPECT_NEAR(r_rep, r_dense, rms_tol * r_dense) << "RMS: reported " << r_rep << ", dense sampling " << r_dense;
}

}  // namespace fit_test
