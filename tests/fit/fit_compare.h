// Comparing a fitted pose + shape to the truth up to the parametrisation's symmetries: a
// poly-superellipsoid is unchanged by flipping an axis (r+ <-> r-) and by swapping x and y
// (rx <-> ry), so the fitted frame equals the true one up to a signed permutation that keeps z.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "grains/fit/fit.h"

namespace fit_test {

using grains::Mat3;
using grains::PolySuperellipsoid;
using grains::Vec3;

struct Comparison {
  double max_radius_rel = 1e9;  // max over the 6 radii of |r_fit - r_true| / r_true
  double max_radius_size = 1e9; // max over the 6 radii of |r_fit - r_true| / largest true radius
  double e1_err = 1e9, e2_err = 1e9;
  double centre_err = 1e9;      // |c_fit - c_true| / r_mean
  double angle_deg = 1e9;       // rotation left after the symmetry
  std::string describe() const {
    return "radii rel err " + std::to_string(max_radius_rel) + " (" + std::to_string(max_radius_size) + " of size)" + ", e1 err " + std::to_string(e1_err) + ", e2 err " +
           std::to_string(e2_err) + ", centre err " + std::to_string(centre_err) + ", angle " +
           std::to_string(angle_deg) + " deg";
  }
};

inline Comparison compare(const PolySuperellipsoid& truth, const Vec3& c_true, const Eigen::Quaterniond& q_true,
                          const grains::fit::FitResult& fit, bool allow_z_swap = false) {
  const Mat3 Rt = q_true.toRotationMatrix(), Rf = fit.orientation.toRotationMatrix();
  const Mat3 M = Rt.transpose() * Rf;  // fit axes in true axes
  Comparison best;
  const int perms[6][3] = {{0, 1, 2}, {1, 0, 2}, {0, 2, 1}, {2, 1, 0}, {1, 2, 0}, {2, 0, 1}};
  for (const auto& pm : perms) {
    const bool keeps_z = pm[2] == 2;
    if (!keeps_z && !allow_z_swap) continue;
    for (int signs = 0; signs < 8; ++signs) {
      Mat3 P = Mat3::Zero();  // fit axis j -> true axis pm[j] with sign
      for (int j = 0; j < 3; ++j) P(pm[j], j) = (signs >> j & 1) ? -1.0 : 1.0;
      const double c = std::clamp(((P.transpose() * M).trace() - 1.0) / 2.0, -1.0, 1.0);
      const double ang = std::acos(c) * 180.0 / M_PI;
      if (ang > 45) continue;
      Comparison cmp;
      cmp.angle_deg = ang;
      double worst = 0, worst_size = 0;
      for (int j = 0; j < 3; ++j) {
        const int i = pm[j];
        const bool flip = signs >> j & 1;
        const double fp = fit.shape.radius(static_cast<grains::Radius>(2 * j));
        const double fm = fit.shape.radius(static_cast<grains::Radius>(2 * j + 1));
        const double tp = truth.radius(static_cast<grains::Radius>(2 * i));
        const double tm = truth.radius(static_cast<grains::Radius>(2 * i + 1));
        const double a = flip ? fm : fp, b = flip ? fp : fm;
        worst = std::max({worst, std::abs(a - tp) / tp, std::abs(b - tm) / tm});
        worst_size = std::max({worst_size, std::abs(a - tp) / truth.max_radius(), std::abs(b - tm) / truth.max_radius()});
      }
      cmp.max_radius_rel = worst;
      cmp.max_radius_size = worst_size;
      cmp.e1_err = std::abs(fit.shape.e1() - truth.e1());
      cmp.e2_err = std::abs(fit.shape.e2() - truth.e2());
      cmp.centre_err = (fit.centre - c_true).norm() / truth.mean_radius();
      if (cmp.max_radius_rel < best.max_radius_rel) best = cmp;
    }
  }
  return best;
}

}  // namespace fit_test
