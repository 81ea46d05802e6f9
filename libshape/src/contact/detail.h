// Internals shared by the contact sources: the pair's Minkowski-difference support map,
// the LM solver on the contact direction and the eroded-GJK driver. Header-only templates
// so the particle-particle and particle-vertex problems share one solver.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "grains/contact/contact.h"
#include "grains/contact/gjk.h"
#include "grains/contact/support_map.h"

namespace grains::contact::detail {

// Particle A against particle B, relative to A's mass centre:  S_C(c) = S_A(c) - S_B(-c).
struct PairMap {
  LocalSupport A, B;
  int calls = 0;
  Vec3 eval(const Vec3& c, Vec3* pa, Vec3* pb) {
    ++calls;
    *pa = A.point(c);
    *pb = B.point(-c);
    return *pa - *pb;
  }
  Vec3 eval(const Vec3& c, Vec3* pa, Vec3* pb, Mat3* J) {
    ++calls;
    Mat3 JA, JB;
    *pa = A.point(c, &JA);
    *pb = B.point(-c, &JB);
    *J = JA + JB;  // d/dc of -S_B(-c) is +J_B(-c)
    return *pa - *pb;
  }
};

// Particle A against a fixed point q (a triangle's vertex): S_C(c) = S_A(c) - q.
struct PointMap {
  LocalSupport A;
  Vec3 q;
  int calls = 0;
  Vec3 eval(const Vec3& c, Vec3* pa, Vec3* pb) {
    ++calls;
    *pa = A.point(c);
    *pb = q;
    return *pa - q;
  }
  Vec3 eval(const Vec3& c, Vec3* pa, Vec3* pb, Mat3* J) {
    ++calls;
    *pa = A.point(c, J);
    *pb = q;
    return *pa - q;
  }
};

struct Solution {
  Status status = Status::NotConverged;
  Vec3 c = Vec3::UnitZ();
  Vec3 pa = Vec3::Zero(), pb = Vec3::Zero();
  double h = 0;  // c . S_C(c): the depth (upper bound on the true depth for any c)
  int iterations = 0;
  // The evaluated direction with the smallest h (every h is an upper bound of the depth).
  double best_h = INFINITY;
  Vec3 best_c = Vec3::UnitZ();
};

inline Vec3 rotate_on_sphere(const Vec3& c, const Vec3& step) {
  const double t = step.norm();
  if (!(t > 0)) return c;
  return (std::cos(t) * c + (std::sin(t) / t) * step).normalized();
}

// LM over the contact direction: minimise phi = |S_C(c)|^2 on the unit sphere, in the
// tangent frame of the current c (c at the frame's equator: no pole). Residual S_C, its
// Jacobian J_C [t1 t2] from the analytic support derivative. Hessian = Gauss-Newton plus
// the residual term -h M (M = T^T J_C T): with it a Newton step solves the common-normal
// condition T^T S_C = 0 to second order, so convergence is quadratic, not linear at the
// ratio depth/curvature radius. Stops "separated" at the first c with c.S_C(c) < 0.
template <class Map>
Solution lm_solve(Map& map, Vec3 c, const Options& opt, int max_iterations, double scale) {
  Solution out;
  Vec3 pa, pb;
  Mat3 J;
  Vec3 S = map.eval(c, &pa, &pb, &J);
  double h = c.dot(S);
  auto finish = [&](Status st) {
    out.status = st;
    out.c = c;
    out.pa = pa;
    out.pb = pb;
    out.h = h;
    return out;
  };
  out.best_h = h;
  out.best_c = c;
  if (h < 0) return finish(Status::Separated);
  double phi = S.squaredNorm();
  double lambda = 0;
  const double tiny = 1e-13 * scale;
  constexpr double kMaxStep = 0.5;  // rad: a trust region for the first, far-off steps
  Vec3 t1, t2;
  for (int it = 0; it < max_iterations;) {
    tangent_basis(c, &t1, &t2);
    Eigen::Matrix<double, 3, 2> T;
    T.col(0) = t1;
    T.col(1) = t2;
    const Eigen::Matrix<double, 3, 2> Jr = J * T;
    const Eigen::Vector2d g = Jr.transpose() * S;
    Eigen::Matrix2d M = T.transpose() * J * T;
    M = 0.5 * (M + M.transpose()).eval();
    const Eigen::Matrix2d GN = Jr.transpose() * Jr;
    Eigen::Matrix2d H = GN - h * M;
    const Eigen::Vector2d rt = T.transpose() * S;
    const double snorm = S.norm();
    const bool parallel = std::abs(h) >= (1.0 - opt.eps_l) * snorm || rt.norm() <= tiny;
    // Newton step with the least damping that keeps the model convex.
    const double hscale = std::max(GN.trace(), 1e-300);
    Eigen::Vector2d step;
    for (;;) {
      const Eigen::Matrix2d A = H + Eigen::Matrix2d::Identity() * (lambda * hscale);
      const double det = A.determinant();
      if (A(0, 0) > 0 && det > 1e-30 * hscale * hscale) {
        step = -(Eigen::Matrix2d() << A(1, 1), -A(0, 1), -A(1, 0), A(0, 0)).finished() * g / det;
        break;
      }
      lambda = std::max(4 * lambda, 1e-6);
      if (lambda > 1e12) { step.setZero(); break; }
    }
    const double len = step.norm();
    if (parallel && len < opt.eps_m) return finish(Status::Converged);
    if (!(len > 0) || !step.allFinite()) return finish(Status::NotConverged);  // stuck: no descent
    const Vec3 move = T * (len > kMaxStep ? step * (kMaxStep / len) : step);
    const Vec3 c2 = rotate_on_sphere(c, move);
    Vec3 pa2, pb2;
    Mat3 J2;
    const Vec3 S2 = map.eval(c2, &pa2, &pb2, &J2);
    const double h2 = c2.dot(S2);
    ++it;
    ++out.iterations;
    if (h2 < out.best_h) out.best_h = h2, out.best_c = c2;
    if (h2 < 0) {
      c = c2, pa = pa2, pb = pb2, h = h2;
      return finish(Status::Separated);
    }
    const double phi2 = S2.squaredNorm();
    // Below ~1e-8 rad the decrease of phi drowns in rounding; then a smaller tangential
    // residual (the common-normal condition itself) is the better test.
    Vec3 u1, u2;
    tangent_basis(c2, &u1, &u2);
    const double rt2 = std::hypot(u1.dot(S2), u2.dot(S2));
    if (phi2 < phi || (len < 1e-6 && rt2 < rt.norm())) {
      c = c2, pa = pa2, pb = pb2, h = h2, S = S2, J = J2, phi = phi2;
      lambda = lambda < 1e-6 ? 0 : lambda / 8;
    } else {
      lambda = std::max(4 * lambda, 1e-4);
    }
  }
  return finish(Status::NotConverged);
}

// Eroded Minkowski difference: S_C(d) - delta d (d unit). Notes any separating axis seen.
template <class Map>
struct ErodedMap {
  Map* map;
  double delta;
  mutable bool separated = false;
  mutable Vec3 sep_c = Vec3::Zero();
  Vec3 operator()(const Vec3& dir) const {
    const Vec3 c = dir.normalized();
    Vec3 pa, pb;
    const Vec3 S = map->eval(c, &pa, &pb);
    if (c.dot(S) < 0 && !separated) separated = true, sep_c = c;
    return S - delta * c;
  }
};

// GJK on the pair's Minkowski difference eroded by delta (seed eqs. 34-36), delta chosen
// from an upper bound of the depth so the eroded cores are (almost always) apart. When
// they still overlap the erosion grows (counted). The final normal is re-evaluated on the
// true shapes, so the returned points and depth are exact at that normal.
template <class Map>
Solution gjk_solve(Map& map, Vec3 c, double h_upper, const Options& opt, double scale, int* grown) {
  Solution out;
  double delta = 1.25 * std::max(h_upper, 0.0) + 1e-3 * scale;
  Vec3 pa, pb;
  for (int attempt = 0; attempt < 6; ++attempt) {
    ErodedMap<Map> em{&map, delta};
    const GjkResult g = gjk_distance(em, c, opt.eps_c, opt.max_gjk_iterations, scale);
    out.iterations += g.iterations;
    if (g.overlap) {
      ++*grown;
      delta *= 4;
      continue;
    }
    const double vn = g.v.norm();
    const Vec3 c2 = vn > 0 ? Vec3(-g.v / vn) : c;
    const Vec3 S = map.eval(c2, &pa, &pb);
    const double h = c2.dot(S);
    out.c = c2, out.pa = pa, out.pb = pb, out.h = h;
    out.best_h = h, out.best_c = c2;
    if (h < 0 || em.separated) {
      out.status = Status::Separated;
      if (em.separated && !(h < 0)) {  // report the separating axis the search met
        out.c = em.sep_c;
        const Vec3 S3 = map.eval(out.c, &out.pa, &out.pb);
        out.h = out.c.dot(S3);
      }
      return out;
    }
    // An erosion far beyond the depth found loses accuracy where the shape is more curved
    // than delta; redo once, close to it, from the normal found.
    if (delta > 2.5 * h + 2e-3 * scale && attempt == 0) {
      c = c2;
      delta = 1.25 * h + 1e-3 * scale;
      continue;
    }
    out.status = g.converged ? Status::Converged : Status::NotConverged;
    return out;
  }
  const Vec3 S = map.eval(c, &pa, &pb);
  out.c = c, out.pa = pa, out.pb = pb, out.h = c.dot(S);
  out.best_h = out.h, out.best_c = c;
  out.status = out.h < 0 ? Status::Separated : Status::NotConverged;
  return out;
}

}  // namespace grains::contact::detail
