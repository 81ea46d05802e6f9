// Private to the fit module: the per-point residual, templated so that Ceres Jets (Ceres
// autodiff and the Ipopt gradient/Hessian) and plain doubles (reports) share one code path.
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <ceres/rotation.h>

#include "grains/fit/fit.h"

namespace grains::fit::detail {

// Distance from the shape's centre to its surface along the unit direction u (shape frame):
// the surface point along the ray is d_s u with F(d_s u) = 1, and F is homogeneous of degree
// 2/e2, so d_s = F(u)^(-e2/2). Evaluating F on a unit vector keeps every power of order one
// (no overflow for far outliers, no 0 * inf at the centre).
template <class T>
T ray_surface_distance(const T* s, const T u[3]) {
  using std::abs;
  using std::pow;
  const T& e1 = s[6];
  const T& e2 = s[7];
  const T rx = u[0] >= 0.0 ? s[0] : s[1];
  const T ry = u[1] >= 0.0 ? s[2] : s[3];
  const T rz = u[2] >= 0.0 ? s[4] : s[5];
  const T ax = abs(u[0]) / rx, ay = abs(u[1]) / ry, az = abs(u[2]) / rz;
  // Scale the in-plane pair by its larger member: the ratio is <= 1, so the large exponent
  // 2/e1 (e1 -> 0.1) cannot overflow, and the sum lies in [1, 2] (a safe base for e1/e2).
  T F = pow(az, 2.0 / e2);
  const bool x_major = ax >= ay;
  const T m = x_major ? ax : ay;
  if (m > 0.0) {
    const T q = (x_major ? ay : ax) / m;
    const T sum = 1.0 + pow(q, 2.0 / e1);
    F += pow(m, 2.0 / e2) * pow(sum, e1 / e2);
  }
  return pow(F, -0.5 * e2);
}

// Cosine of the angle between the unit direction u (shape frame) and the surface normal at
// the surface point d_s(u) u. The normal is along grad F there, and grad F is homogeneous, so
// its direction is that of grad F(u): computed on u with the same scaling as above (every
// power of order one; the common factor 2/e2 dropped). For a convex shape it lies in (0, 1].
template <class T>
T ray_normal_cosine(const T* s, const T u[3]) {
  using std::abs;
  using std::pow;
  using std::sqrt;
  const T& e1 = s[6];
  const T& e2 = s[7];
  const T rx = u[0] >= 0.0 ? s[0] : s[1];
  const T ry = u[1] >= 0.0 ? s[2] : s[3];
  const T rz = u[2] >= 0.0 ? s[4] : s[5];
  const T ax = abs(u[0]) / rx, ay = abs(u[1]) / ry, az = abs(u[2]) / rz;
  // Magnitudes |dF/du_i| (the signs follow u_i, so g . u = sum |g_i| |u_i|).
  T gx(0.0), gy(0.0), gz(0.0);
  if (az > 0.0) gz = pow(az, 2.0 / e2 - 1.0) / rz;
  const bool x_major = ax >= ay;
  const T m = x_major ? ax : ay;
  if (m > 0.0) {
    const T q = (x_major ? ay : ax) / m;
    const T common = pow(m, 2.0 / e2 - 1.0) * pow(1.0 + pow(q, 2.0 / e1), e1 / e2 - 1.0);
    const T g_major = common, g_minor = q > 0.0 ? T(common * pow(q, 2.0 / e1 - 1.0)) : T(0.0);
    gx = (x_major ? g_major : g_minor) / rx;
    gy = (x_major ? g_minor : g_major) / ry;
  }
  const T dot = gx * abs(u[0]) + gy * abs(u[1]) + gz * abs(u[2]);
  return dot / sqrt(gx * gx + gy * gy + gz * gz);
}

// Residual of one point p (fit frame) for shape s[8], centre c[3], rotation quaternion
// q[4] = (w, x, y, z) taking shape axes to the fit frame.
//   radial:          |l| - d_s(l/|l|)            (the radial Euclidean distance)
//   inside-outside:  F(l)^e2 - 1 = (|l|/d_s)^2 - 1  (the paper's algebraic residual)
//   distance:        (|l| - d_s) cos(u, n)   (first-order true distance: the distance to
//                    the tangent plane at the ray's surface point; = (G - 1) / |grad G|
//                    for G = F^(e2/2), homogeneous of degree 1)
// with l = R^T (p - c) the point in the shape frame.
template <class T>
T point_residual(const T* s, const T* c, const T* q, const double* p, Objective objective) {
  using std::sqrt;
  const T d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
  const T qinv[4] = {q[0], -q[1], -q[2], -q[3]};
  T l[3];
  ceres::QuaternionRotatePoint(qinv, d, l);  // normalises q itself: scale-free
  const T r2 = l[0] * l[0] + l[1] * l[1] + l[2] * l[2];
  T u[3];
  T len;
  if (r2 > 1e-24) {
    len = sqrt(r2);
    for (int i = 0; i < 3; ++i) u[i] = l[i] / len;
  } else {
    // A point at the centre: any direction gives a valid (if arbitrary) residual.
    len = T(0.0);
    u[0] = T(0.0), u[1] = T(0.0), u[2] = T(1.0);
  }
  const T ds = ray_surface_distance(s, u);
  if (objective == Objective::Radial) return len - ds;
  if (objective == Objective::Distance) return (len - ds) * ray_normal_cosine(s, u);
  const T ratio = len / ds;
  return ratio * ratio - 1.0;
}

// Robust loss rho(s) of a squared residual s and its derivative, as Ceres defines them.
struct LossFn {
  Loss kind = Loss::None;
  double a = 1;  // scale
  double rho(double s) const {
    const double a2 = a * a;
    switch (kind) {
      case Loss::None: return s;
      case Loss::Huber: return s <= a2 ? s : 2.0 * a * std::sqrt(s) - a2;
      case Loss::Cauchy: return a2 * std::log1p(s / a2);
    }
    return s;
  }
  double drho(double s) const {
    const double a2 = a * a;
    switch (kind) {
      case Loss::None: return 1.0;
      case Loss::Huber: return s <= a2 ? 1.0 : a / std::sqrt(s);
      case Loss::Cauchy: return 1.0 / (1.0 + s / a2);
    }
    return 1.0;
  }
};

// The problem both solvers see: points already centred, scaled and rotated into the start
// frame, so the start is centre 0, identity rotation.
struct Problem {
  std::span<const Vec3> points;
  // If not empty (one per point): residual = offsets[i] + the objective's residual. The
  // exact-distance stage (fit.cpp) puts each point's closest surface point in `points` and
  // its signed true distance here: to first order in the parameters that is the true
  // distance (the envelope theorem), so the solvers minimise the true distance.
  std::span<const double> offsets;
  Objective objective = Objective::Radial;
  LossFn loss;
  std::array<double, 8> lower{}, upper{};
  int max_iterations = 200;
  double tolerance = 1e-10;
  int threads = 1;
};

struct Params {
  std::array<double, 8> shape{};
  std::array<double, 3> centre{0, 0, 0};
  std::array<double, 4> quat{1, 0, 0, 0};  // w, x, y, z
};

struct SolveOutcome {
  Params params;
  std::string status;
  bool converged = false;
  int iterations = 0;
  double cost = 0;  // mean rho(r^2) over the points
};

SolveOutcome solve_ceres(const Problem& problem, const Params& start);
SolveOutcome solve_ipopt(const Problem& problem, const Params& start);

// Residual i of the problem (offset included).
template <class T>
T problem_residual(const Problem& pr, std::size_t i, const T* s, const T* c, const T* q) {
  const T r = point_residual(s, c, q, pr.points[i].data(), pr.objective);
  return pr.offsets.empty() ? r : T(r + pr.offsets[i]);
}

// Mean rho(r^2) at the given parameters (plain doubles).
double mean_cost(const Problem& problem, const Params& x);

}  // namespace grains::fit::detail
