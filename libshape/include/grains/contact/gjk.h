// GJK distance (Gilbert, Johnson, Keerthi 1988) on any convex set given by its support map.
// Templated on the support-map type (Jolt style) so the same code runs on the eroded
// Minkowski difference of two particles, a particle and a triangle, or a test polytope;
// the support call inlines and nothing is allocated.
//
//   Support: callable  Vec3 operator()(const Vec3& dir) const  returning a point of the
//            convex set C furthest along dir (dir need not be unit).
//
// Finds v, the point of C closest to the origin, or reports that C holds the origin.
// Stop (seed eq. 34): |v|^2 - v.w < eps_c |v|^2, w = support(-v): the gap between the
// upper bound |v| and the lower bound v.w/|v| of the distance is below eps_c |v|.
#pragma once

#include <cmath>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::contact {

struct GjkResult {
  bool overlap = false;    // the origin lies in C (within rounding)
  bool converged = false;  // eq. 34 met (or no further progress possible)
  Vec3 v = Vec3::Zero();   // closest point of C to the origin
  int iterations = 0;
  int support_calls = 0;
};

namespace gjk_detail {

// Closest point of a simplex to the origin; shrinks the simplex to the smallest face that
// holds it (Ericson, Real-Time Collision Detection, 5.1.2 / 5.1.5 / 5.1.6, with p = 0).
struct Simplex {
  Vec3 w[4];
  int n = 0;

  static Vec3 segment(const Vec3& a, const Vec3& b, int* keep) {
    const Vec3 ab = b - a;
    const double den = ab.squaredNorm();
    const double t = den > 0 ? -a.dot(ab) / den : 0.0;
    if (t <= 0) { *keep = 1; return a; }
    if (t >= 1) { *keep = 2; return b; }
    *keep = 3;
    return a + t * ab;
  }

  // keep: bit mask of the vertices (a=1, b=2, c=4) of the face holding the closest point.
  static Vec3 triangle(const Vec3& a, const Vec3& b, const Vec3& c, int* keep) {
    const Vec3 ab = b - a, ac = c - a;
    const double d1 = -ab.dot(a), d2 = -ac.dot(a);
    if (d1 <= 0 && d2 <= 0) { *keep = 1; return a; }
    const double d3 = -ab.dot(b), d4 = -ac.dot(b);
    if (d3 >= 0 && d4 <= d3) { *keep = 2; return b; }
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) { *keep = 3; return a + (d1 / (d1 - d3)) * ab; }
    const double d5 = -ab.dot(c), d6 = -ac.dot(c);
    if (d6 >= 0 && d5 <= d6) { *keep = 4; return c; }
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) { *keep = 5; return a + (d2 / (d2 - d6)) * ac; }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
      *keep = 6;
      return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    }
    const double sum = va + vb + vc;
    if (!(sum > 0)) {  // degenerate (collinear) triangle: the best of its edges
      int k1, k2, k3;
      const Vec3 p1 = segment(a, b, &k1), p2 = segment(a, c, &k2), p3 = segment(b, c, &k3);
      const int m1 = k1, m2 = (k2 & 1) | ((k2 & 2) << 1), m3 = (k3 << 1);
      const double q1 = p1.squaredNorm(), q2 = p2.squaredNorm(), q3 = p3.squaredNorm();
      if (q1 <= q2 && q1 <= q3) { *keep = m1; return p1; }
      if (q2 <= q3) { *keep = m2; return p2; }
      *keep = m3;
      return p3;
    }
    *keep = 7;
    return a + ab * (vb / sum) + ac * (vc / sum);
  }

  // Updates v; returns false when the origin is inside the tetrahedron (overlap).
  bool closest(Vec3* v) {
    int keep = 0;
    if (n == 1) { *v = w[0]; return true; }
    if (n == 2) {
      *v = segment(w[0], w[1], &keep);
      reduce(keep);
      return true;
    }
    if (n == 3) {
      *v = triangle(w[0], w[1], w[2], &keep);
      reduce(keep);
      return true;
    }
    // Tetrahedron: the closest point lies on a face whose plane separates the origin from
    // the opposite vertex; none such means the origin is inside.
    static constexpr int face[4][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}};
    const double vol = (w[1] - w[0]).cross(w[2] - w[0]).dot(w[3] - w[0]);
    const double scale = (w[1] - w[0]).norm() * (w[2] - w[0]).norm() * (w[3] - w[0]).norm();
    const bool flat = !(std::abs(vol) > 1e-12 * scale);
    double best = INFINITY;
    int best_keep = 0;
    bool any = false;
    for (const auto& f : face) {
      const Vec3 &a = w[f[0]], &b = w[f[1]], &c = w[f[2]], &d = w[f[3]];
      const Vec3 nrm = (b - a).cross(c - a);
      const double so = -a.dot(nrm), sd = (d - a).dot(nrm);
      if (!flat && !(so * sd < 0)) continue;
      any = true;
      int k = 0;
      const Vec3 p = triangle(a, b, c, &k);
      const double q = p.squaredNorm();
      if (q < best) {
        best = q;
        *v = p;
        best_keep = ((k & 1) ? 1 << f[0] : 0) | ((k & 2) ? 1 << f[1] : 0) | ((k & 4) ? 1 << f[2] : 0);
      }
    }
    if (!any) return false;
    reduce(best_keep);
    return true;
  }

  void reduce(int keep) {
    int m = 0;
    for (int i = 0; i < n; ++i)
      if (keep & (1 << i)) w[m++] = w[i];
    n = m;
  }
};

}  // namespace gjk_detail

// dir0: first search direction (a warm-started normal: the first point is support(dir0)).
// scale: the size of the sets, for the absolute "touching the origin" tolerance.
template <class Support>
GjkResult gjk_distance(const Support& support, const Vec3& dir0, double eps_c, int max_iterations, double scale) {
  GjkResult out;
  gjk_detail::Simplex s;
  Vec3 v = support(dir0);
  ++out.support_calls;
  s.w[0] = v;
  s.n = 1;
  const double tiny = 1e-14 * scale;
  double vv = v.squaredNorm();
  for (int it = 0; it < max_iterations; ++it) {
    ++out.iterations;
    if (vv <= tiny * tiny) {
      out.overlap = true;
      out.v = v;
      return out;
    }
    const Vec3 w = support(-v);
    ++out.support_calls;
    if (vv - v.dot(w) <= eps_c * vv) {
      out.converged = true;
      break;
    }
    bool repeat = false;
    for (int i = 0; i < s.n; ++i) repeat = repeat || (s.w[i] - w).squaredNorm() <= tiny * tiny;
    if (repeat) {  // no new support point: v is as good as this arithmetic gets
      out.converged = true;
      break;
    }
    s.w[s.n++] = w;
    Vec3 nv;
    if (!s.closest(&nv)) {
      out.overlap = true;
      out.v = Vec3::Zero();
      return out;
    }
    const double nvv = nv.squaredNorm();
    if (!(nvv < vv)) {  // no progress (rounding): keep the best point
      out.converged = true;
      break;
    }
    v = nv;
    vv = nvv;
  }
  out.v = v;
  return out;
}

}  // namespace grains::contact
