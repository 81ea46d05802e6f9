// Internals shared by the contact sources: the pair's Minkowski-difference support map,
// the LM solver on the contact direction and the eroded-GJK driver. Header-only templates
// so the particle-particle and particle-vertex problems share one solver.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "grains/contact/contact.h"
#include "grains/contact/gjk.h"
#include "grains/contact/support_map.h"

namespace grains::contact::detail {

// A side's support derivative as the LM needs it: only its tangent-plane block T^T J T
// (part of the depth's 2x2 Hessian), never the world 3x3 J = R Js R^T itself. With
// a = R^T t1, b = R^T t2 the block is [a b]^T Js [a b]: two 3-vector rotations instead of
// the two 3x3 products per side and evaluation that forming R Js R^T took (the block then
// reduced them to 2x2). Symmetric by construction (Js is, up to rounding).
struct SideJacobian {
  const Mat3* R = nullptr;  // shape -> world
  Mat3 Js = Mat3::Zero();   // dS/dn in the shape frame, at the evaluated n (its length included)
  [[gnu::always_inline]] Eigen::Matrix2d block(const Vec3& t1, const Vec3& t2) const {
    const Vec3 a = R->transpose() * t1, b = R->transpose() * t2;
    const Vec3 Ja = Js * a, Jb = Js * b;
    const double off = 0.5 * (a.dot(Jb) + b.dot(Ja));
    Eigen::Matrix2d H;
    H << a.dot(Ja), off, off, b.dot(Jb);
    return H;
  }
};

// When a shape's cached support evaluation may stand in for an exact one (Options::reuse_tol).
// The plain test: every component of the unit local direction u within a relative `window` of
// the cached direction u0's; the expansion's error is below coef x rho^2 (rho: the largest
// relative change of a component). Near a flat face (u0 with components of 1e-3 and less:
// grains resting face to face or on a wall, most of the failed tests in a settled
// packing) that test fails at nearly every step although those components carry almost
// nothing of the depth. The face test (shapes whose exponents are both <= 1 or both >= 1:
// cap_scale > 0) passes
// them too: every relative change at most rho_cap = 0.1 / (1 + k), the depth's error bound
// weighted by each component's share s_i = u0_i x0_i / (u0 . x0) of the depth,
// kFaceDepth x coef x sum s_i rho_i^2, within the same budget, and the point's own error
// bound, kFacePoint x max rho_i |x0_i|, within point_tol (face_point_tol below); for shapes
// with one exponent below 1 and the other above (`across`) that bound does not hold, and
// kFacePointAcross x max(max rho_i |x0_i|, rho x the largest off-axis |x0_i|) is used.
// The constants bound, with margin, the largest error ratios that bench/reuse_faces.cpp
// measures over face-near directions (components down to 1e-14) of shapes with both
// exponents below 1, both above, and across 1.
struct ReuseWindow {
  double coef = 0;       // support_reuse_coefficient of the shape
  double budget = 0;     // the error either test may leave (<= 0: never reuse); window = sqrt(budget / coef)
  double cap_scale = 0;  // face test: 1 / rho_cap, rho_cap its largest relative change (0: no face test)
  double point_tol = 0;  // face test: largest error of the point
  bool across = false;   // one exponent below 1, the other above: the point's wider bound
};
inline constexpr double kFaceDepth = 4, kFacePoint = 5, kFacePointAcross = 10;

// The point at u from the Taylor expansion at the cached evaluation when `w` allows it (false
// otherwise: nothing written), with *err its error bound on the depth. The point is
// x0 + J0 du - 1/2 (du^T J0 du) u0: first order in du, plus the one second-order term the
// derivative fixes: along u0, u0 . S''[du, du] = -du^T J du (differentiate u^T J(u) = 0).
// Without it the depth u . S along the reused points had twice the true curvature, so a
// Newton step on them gained nothing in depth and LM's decrease test rejected it until its
// damping had shrunk the step: 7-9 evaluations per contact instead of 2 in a shearing
// poly-superellipsoid specimen. With it the depth is right to second order and the error
// left (the tangential part of the second-order term) is no larger.
[[gnu::always_inline]] inline bool taylor_support(const SupportCache::Side& side, const Vec3& u, const ReuseWindow& w,
                                                   Vec3* x, double* err) {
  if (!(w.budget > 0) || !(side.u.squaredNorm() > 0)) return false;
  const Vec3 du = u - side.u;
  double rho[3], rmax = 0;
  for (int i = 0; i < 3; ++i) {
    rho[i] = du[i] != 0 ? std::abs(du[i]) / std::abs(side.u[i]) : 0.0;  // inf where u0_i = 0 and u_i is not
    rmax = std::max(rmax, rho[i]);
  }
  double e = w.coef * rmax * rmax;
  if (!(e <= w.budget)) {  // outside the plain window: the face test
    if (!(w.cap_scale > 0) || !(rmax * w.cap_scale <= 1)) return false;
    const double h0 = side.u.dot(side.x);
    if (!(h0 > 0)) return false;
    double share = 0, point = 0, off = 0;
    int dom = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(side.u[i]) > std::abs(side.u[dom])) dom = i;
    for (int i = 0; i < 3; ++i) {
      share += std::max(side.u[i] * side.x[i], 0.0) * rho[i] * rho[i];
      point = std::max(point, rho[i] * std::abs(side.x[i]));
      if (i != dom) off = std::max(off, std::abs(side.x[i]));
    }
    e = kFaceDepth * w.coef * share / h0;
    // Across e = 1 a component below support_with_jacobian's floor can take its derivative
    // from the other small one's level: bound by the largest change times the largest
    // off-axis coordinate as well.
    const double p = w.across ? kFacePointAcross * std::max(point, rmax * off) : kFacePoint * point;
    if (!(e <= w.budget) || !(p <= w.point_tol)) return false;
  }
  const Vec3 Jdu = side.J * du;
  *x = side.x + Jdu - (0.5 * du.dot(Jdu)) * side.u;
  *err = e;
  return true;
}

// Error coefficient of a shape's support reuse, as a length: the first-order Taylor
// expansion of the support map at a unit direction u0, used at u with every component
// within a relative rho of u0's, is off by at most coef x rho^2. The measured ratio max
// error / (rho^2 x mean radius) over random directions and radii (bench/contact.md) grows
// steeply as an exponent nears 2, and 0.5 (1 + k)^2 with k = e / (2 - e) (the map's
// largest power) bounds it at every e; the largest radius instead of the mean adds margin
// for elongated shapes.
inline double support_reuse_coefficient(const PolySuperellipsoid& s) {
  const double k1 = 1.0 + s.max_power();
  return 0.5 * k1 * k1 * s.max_radius();
}

// The reuse limits of a shape for a contact whose last depth allowed `budget` of error
// (half of reuse_tol x that depth; 0: none), the face test's point error within point_tol.
// Inline, without a division or square root: it runs for both shapes of every touching pair
// each step (as a call it showed in the profile of a shearing poly-superellipsoid step).
inline ReuseWindow reuse_window(const PolySuperellipsoid& s, double budget, double point_tol) {
  ReuseWindow w;
  if (!(budget > 0)) return w;
  w.coef = support_reuse_coefficient(s);
  w.budget = budget;
  // The face test: relative changes up to 0.1 / (1 + k), well within the expansion's reach
  // for the map's largest power k. With one exponent below 1 and the other above the point's
  // plain face bound does not hold (bench/reuse_faces.cpp): those shapes take the wider one.
  const double e1 = s.e1(), e2 = s.e2();
  w.cap_scale = 10 * (1 + s.max_power());
  w.across = (e1 < 1 && e2 > 1) || (e1 > 1 && e2 < 1);
  w.point_tol = point_tol;
  return w;
}
// The face test's point tolerance: half of what LM's stop test already accepts as the two
// support points' tangential mismatch (Options::eps_t x size), per shape: a reused point
// leaves the contact point no less precise than the detector's own answer.
inline double face_point_tol(const PolySuperellipsoid& s, const Options& opt) { return 0.5 * opt.eps_t * s.max_radius(); }

// One shape's support, with reuse from its SupportCache::Side (Options::reuse_tol) when it
// has one: within its limits (taylor_support) the point comes from the expansion and the
// derivative is J0; outside it the evaluation is exact and becomes the new cache entry;
// without a side it is always exact and nothing is kept.
struct CachedSide {
  LocalSupport s;
  SupportCache::Side* side = nullptr;  // null: always exact, nothing kept
  ReuseWindow limits{};                // budget 0: always exact (but still kept)
  double last_err = 0;                 // error bound of the last evaluation (0: exact)
  bool last_reused = false;
  Vec3 point(const Vec3& n) const { return s.point(n); }
  // Js: dS/dn in the shape frame (the world one is R Js R^T; SideJacobian).
  Vec3 point(const Vec3& n, Mat3* Js) {
    last_err = 0;
    last_reused = false;
    if (!side) return s.point_shape_jacobian(n, Js);
    const Vec3 m = s.R.transpose() * n;
    const double len2 = m.squaredNorm();
    if (!(len2 > 0)) return s.point_shape_jacobian(n, Js);
    Vec3 x;
    const double inv_len = 1.0 / std::sqrt(len2);
    const Vec3 u = m * inv_len;
    double err;
    if (taylor_support(*side, u, limits, &x, &err)) {
      *Js = side->J * inv_len;  // dS/dn is homogeneous of degree -1 in n
      last_err = err;
      last_reused = true;
    } else {
      support_with_jacobian(*s.shape, u, &x, Js);
      side->u = u, side->x = x, side->J = *Js;
      *Js *= inv_len;
    }
    return s.offset + s.R * x;
  }
};

// Particle A against particle B, relative to A's mass centre:  S_C(c) = S_A(c) - S_B(-c)
// (d/dc of -S_B(-c) is +J_B(-c)). With sides on its CachedSides it reuses support points,
// tracks the largest error bound of any evaluation made (the caller re-solves exactly when
// that bound is too large for the depth found) and counts the points reused; without, it
// is the exact map.
struct PairMap {
  CachedSide A, B;
  int calls = 0, reused = 0;
  double max_err = 0;  // largest error bound of |S_C| over the evaluations made
  struct Jacobian {      // J_C = R_A Js_A R_A^T + R_B Js_B R_B^T
    SideJacobian a, b;
    Eigen::Matrix2d block(const Vec3& t1, const Vec3& t2) const { return a.block(t1, t2) + b.block(t1, t2); }
  };
  Vec3 eval(const Vec3& c, Vec3* pa, Vec3* pb) {
    ++calls;
    *pa = A.point(c);
    *pb = B.point(-c);
    return *pa - *pb;
  }
  Vec3 eval(const Vec3& c, Vec3* pa, Vec3* pb, Jacobian* J) {
    ++calls;
    *pa = A.point(c, &J->a.Js);
    *pb = B.point(-c, &J->b.Js);
    J->a.R = &A.s.R;
    J->b.R = &B.s.R;
    reused += int(A.last_reused) + int(B.last_reused);
    max_err = std::max(max_err, A.last_err + B.last_err);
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
  using Jacobian = SideJacobian;
  Vec3 eval(const Vec3& c, Vec3* pa, Vec3* pb, Jacobian* J) {
    ++calls;
    *pa = A.point_shape_jacobian(c, &J->Js);
    J->R = &A.R;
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
  // LM: smallest eigenvalue of the depth's Hessian on the sphere at the solution (a length:
  // the smallest curvature radius of C there, less the depth). Small = a sharp ridge of C,
  // where other local minima may lie close by.
  double curvature = INFINITY;
};

inline Vec3 rotate_on_sphere(const Vec3& c, const Vec3& step) {
  const double t = step.norm();
  if (!(t > 0)) return c;
  return (std::cos(t) * c + (std::sin(t) / t) * step).normalized();
}

// Smallest eigenvalue of a symmetric 2x2 matrix, and its unit eigenvector (min_eigenvector:
// the LM needs it only to step off a saddle, so the common iteration skips its sqrt and
// division).
inline double min_eigenvalue(const Eigen::Matrix2d& H) {
  const double a = H(0, 0), b = 0.5 * (H(0, 1) + H(1, 0)), d = H(1, 1);
  // sqrt, not hypot (a libm call per LM iteration): the entries are lengths (curvature
  // radii), whose squares neither overflow nor underflow at any physical scale.
  const double h = 0.5 * (a - d);
  return 0.5 * (a + d) - std::sqrt(h * h + b * b);
}
inline Eigen::Vector2d min_eigenvector(const Eigen::Matrix2d& H, double lo) {
  const double a = H(0, 0), b = 0.5 * (H(0, 1) + H(1, 0)), d = H(1, 1);
  // (H - lo I) v = 0: take the better-conditioned row.
  Eigen::Vector2d v = std::abs(a - lo) + std::abs(b) >= std::abs(d - lo) + std::abs(b) ? Eigen::Vector2d(-b, a - lo)
                                                                                   : Eigen::Vector2d(d - lo, -b);
  const double n = v.norm();
  return n > 0 ? Eigen::Vector2d(v / n) : Eigen::Vector2d(1, 0);
}

// Levenberg-Marquardt over the contact direction c on the unit sphere, minimising the
// depth h(c) = c.S_C(c), the support function of the Minkowski difference C = A - B: its
// minimum over c IS the penetration depth (the distance from the origin to the boundary
// of C), its stationary points are exactly the common normals (gradient T^T S_C: d x c = 0,
// seed eq. 29), and any c with h(c) < 0 is a separating axis (seed eq. 32). Minimising
// |S_C| instead (the seed's eq. 31) also stops at common normals, but for sharp shapes and
// deep overlaps it can settle on one that is not the shallowest; h cannot.
//   Tangent frame of the current c (c at the frame's equator: no pole singularity).
//   Gradient  g = T^T S_C,  Hessian  H = T^T J_C T - h I  (J_C from the analytic support
//   derivative; the map's Jacobian gives its tangent block): Newton's step converges
//   quadratically; where H is not positive definite (far from the minimum) the step is
//   shifted to a descent step and capped at 0.5 rad.
template <class Map>
Solution lm_solve(Map& map, Vec3 c, const Options& opt, int max_iterations, double scale) {
  Solution out;
  Vec3 pa, pb;
  typename Map::Jacobian J;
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
  double mu = 0;  // LM damping, in units of the curvature scale
  const double tiny = 1e-13 * scale;
  constexpr double kMaxStep = 0.5;  // rad: a trust region for the first, far-off steps
  Vec3 t1, t2;
  tangent_basis(c, &t1, &t2);
  Eigen::Vector2d rt(t1.dot(S), t2.dot(S));
  int escapes = 0;
  for (int it = 0; it < max_iterations;) {
    Eigen::Matrix<double, 3, 2> T;
    T.col(0) = t1;
    T.col(1) = t2;
    Eigen::Matrix2d H = J.block(t1, t2);
    const double curv = std::max(H.trace(), 1e-9 * scale);  // ~ sum of curvature radii
    H -= h * Eigen::Matrix2d::Identity();
    const double lo = min_eigenvalue(H);
    const double floor = 1e-6 * curv;
    const double shift = lo < floor ? floor - lo : 0.0;
    const Eigen::Matrix2d A = H + Eigen::Matrix2d::Identity() * (shift + mu * curv);
    const double det = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
    Eigen::Vector2d step(-(A(1, 1) * rt(0) - A(0, 1) * rt(1)) / det, -(A(0, 0) * rt(1) - A(1, 0) * rt(0)) / det);
    if (!step.allFinite()) step = -rt / curv;
    // The common-normal test (seed eq. 33) relative to |S_C|, or relative to the pair's
    // size (Options::eps_t: |S_C| is the overlap, which vanishes at touch). In squares
    // (h >= 0 here): the converged iteration, most of a settled packing's, then takes no
    // square root at all; the step's length is needed only to move.
    const double rtn2 = rt.squaredNorm(), rt_tol = std::max(tiny, opt.eps_t * scale);
    const bool parallel = h * h >= (1.0 - opt.eps_l) * (1.0 - opt.eps_l) * S.squaredNorm() || rtn2 <= rt_tol * rt_tol;
    const bool small_step = step.squaredNorm() < opt.eps_m * opt.eps_m;
#ifdef GRAINS_CONTACT_TRACE
    std::fprintf(stderr, "lm it %d h %.12g |rt| %.3g lo %.3g curv %.3g shift %.3g mu %.3g len %.3g par %d\n", it, h, rt.norm(), lo, curv, shift, mu, step.norm(), int(parallel));
#endif
    double len;
    if (parallel && small_step) {
      // A common normal. A minimum of the depth unless the Hessian is clearly indefinite
      // (a saddle or maximum, e.g. a symmetric start): then step off along the descent
      // direction of negative curvature and go on.
      if (lo >= -1e-6 * curv || escapes >= 2) {
        out.curvature = lo;
        return finish(Status::Converged);
      }
      ++escapes;
      step = 0.05 * min_eigenvector(H, lo);
      len = 0.05;
    } else {
      len = step.norm();
    }
    const Vec3 move = T * (len > kMaxStep ? Eigen::Vector2d(step * (kMaxStep / len)) : step);
    const Vec3 c2 = rotate_on_sphere(c, move);
    Vec3 pa2, pb2;
    typename Map::Jacobian J2;
    const Vec3 S2 = map.eval(c2, &pa2, &pb2, &J2);
    const double h2 = c2.dot(S2);
    ++it;
    ++out.iterations;
    if (h2 < out.best_h) out.best_h = h2, out.best_c = c2;
    if (h2 < 0) {
      c = c2, pa = pa2, pb = pb2, h = h2;
      return finish(Status::Separated);
    }
    Vec3 u1, u2;
    tangent_basis(c2, &u1, &u2);
    const Eigen::Vector2d rt2(u1.dot(S2), u2.dot(S2));
    // Below ~1e-7 rad the decrease of h drowns in rounding; then a smaller gradient (the
    // common-normal condition itself) is the better test.
    if (h2 < h || (len < 1e-7 && rt2.squaredNorm() < rt.squaredNorm())) {
      c = c2, pa = pa2, pb = pb2, h = h2, S = S2, J = J2, t1 = u1, t2 = u2, rt = rt2;
      mu = mu < 1e-6 ? 0 : mu / 8;
    } else {
      mu = std::max(4 * mu, 1e-3);
    }
  }
  return finish(Status::NotConverged);
}

// Second starts for the shallowest common normal: LM from `extra` directions and from six
// directions 0.6 rad around s.c; keeps the shallowest converged answer (or the first
// separating axis). Returns the number of LM runs made.
template <class Map>
int second_starts(Map& map, Solution* s, const Options& opt, double scale, const Vec3* extra, int n_extra) {
  Vec3 t1, t2;
  tangent_basis(s->c, &t1, &t2);
  const Vec3 c1 = s->c;
  int runs = 0;
  for (int k = 0; k < 6 + n_extra; ++k) {
    Vec3 start;
    if (k < 6) {
      const double ang = k * M_PI / 3;
      start = rotate_on_sphere(c1, 0.6 * (std::cos(ang) * t1 + std::sin(ang) * t2));
    } else {
      start = extra[k - 6];
    }
    const Solution t = lm_solve(map, start, opt, opt.max_iterations, scale);
    ++runs;
    s->iterations += t.iterations;
    if (t.status == Status::Separated || (t.status == Status::Converged && t.h < s->h)) {
      const int it = s->iterations;
      *s = t;
      s->iterations = it;
      if (t.status == Status::Separated) break;
    }
  }
  return runs;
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
