// True point-to-surface distance (docs/fit.md, "Report"): the closest surface point x* to p
// satisfies p - x* parallel to the normal n(x*). We minimise |X(u) - p|^2 over the unit
// direction u of the radial chart X(u) = d_s(u) u (2 unknowns, Levenberg-Marquardt in the
// tangent plane of u, central-difference Jacobian). At the result two numbers bracket the
// true distance: |X - p| (a real surface point: an upper bound) and |n . (p - X)| (the
// distance to the supporting plane at X: a lower bound outside, an upper bound inside); they
// agree exactly when p - X is parallel to n, so their gap is the reported accuracy.
#include <algorithm>
#include <cmath>

#include "grains/fit/fit.h"
#include "residual.h"

namespace grains::fit {
namespace {

void tangent_basis(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 a = std::abs(n.x()) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  t1 = n.cross(a).normalized();
  t2 = n.cross(t1);
}

// Levenberg-Marquardt for min over unit u of |X(u) - p|^2, X a chart of the surface by unit
// vectors; starts at u, returns the best u (and x = X(u), f = |x - p|^2).
template <class Chart>
void minimise_on_chart(const Chart& X, const Vec3& p, double size, Vec3& u, Vec3& x, double& f) {
  x = X(u);
  f = (x - p).squaredNorm();
  double lambda = 1e-3;
  const double h = 1e-7;
  for (int it = 0; it < 100; ++it) {
    Vec3 t1, t2;
    tangent_basis(u, t1, t2);
    const Vec3 j1 = (X((u + h * t1).normalized()) - X((u - h * t1).normalized())) / (2 * h);
    const Vec3 j2 = (X((u + h * t2).normalized()) - X((u - h * t2).normalized())) / (2 * h);
    const Vec3 r = x - p;
    const double a11 = j1.dot(j1), a12 = j1.dot(j2), a22 = j2.dot(j2);
    const double g1 = j1.dot(r), g2 = j2.dot(r);
    // Stationary: no residual component along the surface.
    if (std::abs(g1) + std::abs(g2) < 1e-16 * size * size) break;
    bool improved = false, done = false;
    for (int tries = 0; tries < 40 && !improved; ++tries) {
      const double b11 = a11 + lambda * (a11 + 1e-12 * size * size), b22 = a22 + lambda * (a22 + 1e-12 * size * size);
      const double det = b11 * b22 - a12 * a12;
      double d1 = -(b22 * g1 - a12 * g2) / det, d2 = -(b11 * g2 - a12 * g1) / det;
      // The tangent-plane chart is only good locally: cap the step.
      const double step = std::hypot(d1, d2);
      if (step > 0.3) d1 *= 0.3 / step, d2 *= 0.3 / step;
      const Vec3 u_new = (u + d1 * t1 + d2 * t2).normalized();
      const Vec3 x_new = X(u_new);
      const double f_new = (x_new - p).squaredNorm();
      if (f_new < f) {
        improved = true;
        done = std::hypot(d1, d2) < 1e-14;
        u = u_new, x = x_new, f = f_new;
        lambda = std::max(lambda * 0.2, 1e-15);
      } else {
        lambda *= 8;
      }
    }
    if (!improved || done) break;
  }
}

}  // namespace

double surface_distance(const PolySuperellipsoid& shape, const Vec3& p, double* accuracy) {
  const double size = shape.max_radius();
  const double F = shape.inside_outside(p);
  const double s[8] = {shape.radius(RxPos), shape.radius(RxNeg), shape.radius(RyPos), shape.radius(RyNeg),
                       shape.radius(RzPos), shape.radius(RzNeg), shape.e1(), shape.e2()};
  // Two charts of the surface by unit vectors, each well conditioned where the other is not:
  // the radial chart X(u) = d_s(u) u is Lipschitz everywhere but only C1 where the surface's
  // curvature is unbounded (the poles and rims of shapes with e > 1); the support map S(n) is
  // smooth there but its derivative blows up on the flat faces of shapes with e < 1. Minimise
  // in the radial chart, polish in the support chart, keep the closer surface point.
  auto radial = [&](const Vec3& u) { return Vec3(detail::ray_surface_distance(s, u.data()) * u); };
  auto support = [&](const Vec3& n) { return shape.support(n); };
  const double len = p.norm();
  Vec3 u = len > 1e-300 ? Vec3(p / len) : Vec3(0, 0, 1);  // start: the radial projection
  Vec3 x;
  double f;
  minimise_on_chart(radial, p, size, u, x, f);
  if (F < 1.0) {
    // Inside, |X(u) - p| has one local minimum per nearby face (near an edge of a box-like
    // grain, two): also start from the axis directions towards p and keep the best.
    for (int k = 0; k < 3; ++k) {
      Vec3 uk = Vec3::Zero();
      uk[k] = p[k] >= 0 ? 1.0 : -1.0;
      Vec3 xk;
      double fk;
      minimise_on_chart(radial, p, size, uk, xk, fk);
      if (fk < f) u = uk, x = xk, f = fk;
    }
  }
  Vec3 n = shape.normal(x), x2;
  double f2;
  minimise_on_chart(support, p, size, n, x2, f2);
  if (f2 < f) x = x2, f = f2, u = x2.normalized();
  n = shape.normal(x);
  // Where both charts are badly conditioned (rims of e near 2 meeting faces of e near 0),
  // LM can stall short of the minimum; the gap between the two bounds says so. Then a
  // compass search in the radial chart, which needs only that the function be continuous.
  if (std::abs(std::sqrt(f) - std::abs(n.dot(p - x))) > 1e-9 * size) {
    u = x.normalized();
    double delta = 1e-2;
    int evals = 0;
    while (delta > 1e-14 && evals < 4000) {
      Vec3 t1, t2;
      tangent_basis(u, t1, t2);
      bool moved = false;
      for (int k = 0; k < 8 && !moved; ++k) {
        const double a = k * M_PI / 4;
        const Vec3 u_new = (u + delta * (std::cos(a) * t1 + std::sin(a) * t2)).normalized();
        const Vec3 x_new = radial(u_new);
        const double f_new = (x_new - p).squaredNorm();
        ++evals;
        if (f_new < f) u = u_new, x = x_new, f = f_new, moved = true;
      }
      delta *= moved ? 1.5 : 0.5;
    }
    n = shape.normal(x);
  }
  const double upper = std::sqrt(f);
  const double plane = std::abs(n.dot(p - x));
  if (accuracy) *accuracy = std::abs(upper - plane);
  // Inside, both numbers are upper bounds: take the smaller.
  if (F < 1.0) return -std::min(upper, plane);
  return upper;
}

DistanceStats distance_stats(const PolySuperellipsoid& shape, const Vec3& centre, const Quat& q,
                             std::span<const Vec3> points) {
  DistanceStats st;
  if (points.empty()) return st;
  const Mat3 Rt = q.normalized().toRotationMatrix().transpose();
  double sum = 0;
  for (const Vec3& p : points) {
    double acc = 0;
    const double d = std::abs(surface_distance(shape, Rt * (p - centre), &acc));
    sum += d * d;
    st.max = std::max(st.max, d);
    st.accuracy = std::max(st.accuracy, acc);
  }
  st.rms = std::sqrt(sum / static_cast<double>(points.size()));
  return st;
}

std::array<double, 3> euler_zyx_deg(const Quat& q) {
  const Mat3 R = q.normalized().toRotationMatrix();
  const double deg = 180.0 / M_PI;
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double yaw, roll;
  if (std::abs(R(2, 0)) < 1.0 - 1e-12) {
    yaw = std::atan2(R(1, 0), R(0, 0));
    roll = std::atan2(R(2, 1), R(2, 2));
  } else {  // gimbal lock: only yaw - roll (or yaw + roll) is defined; put it all in yaw
    yaw = std::atan2(-R(0, 1), R(1, 1));
    roll = 0;
  }
  return {yaw * deg, pitch * deg, roll * deg};
}

double mesh_volume(std::span<const Vec3> v, std::span<const std::array<int, 3>> tris) {
  double six_v = 0;
  for (const auto& t : tris) six_v += v[t[0]].dot(v[t[1]].cross(v[t[2]]));
  return six_v / 6.0;
}

}  // namespace grains::fit
