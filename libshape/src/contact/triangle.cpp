// Particle-triangle contact: face, edge and vertex (seed section 5.2 extended to facets).
#include <algorithm>
#include <cmath>

#include "detail.h"

namespace grains::contact {
namespace detail {
bool count_not_converged();
void log_not_converged(const char* what, const std::string& replay);
}

namespace {

// Particle A against the triangle T (vertices relative to A's mass centre):
// S_C(c) = S_A(c) - S_T(-c), S_T(-c) the vertex furthest along -c.
struct TriangleMap {
  LocalSupport A;
  Vec3 V[3];
  int calls = 0;
  Vec3 vertex(const Vec3& dir) const {
    const double d0 = V[0].dot(dir), d1 = V[1].dot(dir), d2 = V[2].dot(dir);
    return d0 >= d1 ? (d0 >= d2 ? V[0] : V[2]) : (d1 >= d2 ? V[1] : V[2]);
  }
  Vec3 eval(const Vec3& c, Vec3* pa, Vec3* pb) {
    ++calls;
    *pa = A.point(c);
    *pb = vertex(-c);
    return *pa - *pb;
  }
};

std::string triangle_json(const PosedShape& a, const Vec3* rel) {
  const Vec3 v[3] = {rel[0] + a.position, rel[1] + a.position, rel[2] + a.position};
  std::string s = pair_json(a, a);
  s = s.substr(0, s.find(", \"b\": "));
  char buf[400];
  std::snprintf(buf, sizeof buf,
                ", \"triangle\": [[%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g]]}", v[0].x(),
                v[0].y(), v[0].z(), v[1].x(), v[1].y(), v[1].z(), v[2].x(), v[2].y(), v[2].z());
  return s + buf;
}

}  // namespace

Result collide_triangle(const PosedShape& a, const Vec3& v0, const Vec3& v1, const Vec3& v2, const Options& opt,
                        Vec3* warm_normal, const Bound* bound_a) {
  const Vec3& o = a.position;
  TriangleMap map{LocalSupport(a, o), {v0 - o, v1 - o, v2 - o}};
  const Vec3* V = map.V;
  Result r;
  r.method = Method::Facet;
  const double R = bound_a ? bound_a->radius : bound(a).radius;  // exact: the prefilter's radius

  // Prefilter: the triangle's closest point to the mass centre beyond the bounding ball.
  int keep = 0;
  const Vec3 near = gjk_detail::Simplex::triangle(V[0], V[1], V[2], &keep);
  const double near_d = near.norm();
  if (near_d > R) {
    r.method = Method::None;
    r.depth = -(near_d - R);
    r.normal = near / near_d;
    r.point_a = o + R * r.normal;
    r.point_b = o + near;
    return r;
  }

  Vec3 nf = (V[1] - V[0]).cross(V[2] - V[0]);
  const double area2 = nf.norm();
  // A length scale for tolerances (the O(1) radius, as before the prefilter became exact).
  const double scale = cheap_bounding_radius(a) + std::max({(V[1] - V[0]).norm(), (V[2] - V[0]).norm(), (V[2] - V[1]).norm()});
  auto finish = [&](const detail::Solution& s, Feature f) {
    r.status = s.status;
    r.depth = s.h;
    r.touching = s.status != Status::Separated && s.h >= 0;
    r.normal = s.c;
    r.point_a = o + s.pa;
    r.point_b = o + s.pb;
    r.iterations = s.iterations;
    r.support_calls = map.calls;
    r.feature = f;
    if (warm_normal) *warm_normal = s.c;
    return r;
  };

  detail::Solution face;
  bool have_face = false;
  if (area2 > 1e-14 * scale * scale) {
    nf /= area2;
    if (V[0].dot(nf) > 0) nf = -nf;  // two-sided: nf points to the mass centre's side
    // Face (seed eq. 24): the deepest point of A below the triangle's plane; if its
    // projection falls inside the triangle, the face normal is the common normal.
    detail::Solution s;
    s.c = -nf;
    Vec3 pb;
    const Vec3 S = map.eval(s.c, &s.pa, &pb);
    (void)S;
    s.h = nf.dot(V[0] - s.pa);
    s.pb = s.pa + s.h * nf;
    if (s.h < 0) {
      s.status = Status::Separated;
      return finish(s, Feature::Face);
    }
    // Barycentric inside test of the projection (in-plane, orientation-free).
    const Vec3 q = s.pb;
    const Vec3 e0 = V[1] - V[0], e1 = V[2] - V[0], w = q - V[0];
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = w.dot(e0), d21 = w.dot(e1);
    const double den = d00 * d11 - d01 * d01;
    const double bv = (d11 * d20 - d01 * d21) / den, bw = (d00 * d21 - d01 * d20) / den;
    if (bv >= 0 && bw >= 0 && bv + bw <= 1) {
      s.status = Status::Converged;
      // The face normal is a common normal; the shallowest one unless the overlap reaches
      // an edge: with q farther from every edge than the depth (and the depth small against
      // the particle) no sideways escape can be shorter.
      const double bu = 1 - bv - bw;
      const double edge_dist = std::min({bu * area2 / (V[2] - V[1]).norm(), bv * area2 / (V[2] - V[0]).norm(),
                                         bw * area2 / (V[1] - V[0]).norm()});
      if (edge_dist > 2 * s.h + 1e-9 * scale && s.h < 0.05 * a.shape->mean_radius()) return finish(s, Feature::Face);
      face = s;
      have_face = true;
    }
  }

  // Edge or vertex: GJK on the particle eroded against the triangle, started from the
  // cached normal or the direction to the triangle's nearest point.
  Vec3 c0 = near_d > 0 ? Vec3(near / near_d) : Vec3(-nf);
  if (warm_normal && warm_normal->allFinite() && warm_normal->squaredNorm() > 0.25) c0 = warm_normal->normalized();
  Vec3 pa, pb;
  const Vec3 S0 = map.eval(c0, &pa, &pb);
  const double h0 = c0.dot(S0);
  detail::Solution s;
  if (h0 < 0) {
    s.status = Status::Separated, s.c = c0, s.pa = pa, s.pb = pb, s.h = h0;
    return finish(s, Feature::None);
  }
  int grown = 0;
  s = detail::gjk_solve(map, c0, h0, opt, scale, &grown);
  if (grown) counters().erosion_grown.fetch_add(grown, std::memory_order_relaxed);
  if (s.status == Status::Separated) return finish(s, Feature::None);
  // GJK found the feature (globally: particle minus triangle is convex); its answer is good
  // to eps_c. Polish it on that feature, where the problem is smooth: a vertex is a point
  // (LM on the particle against it), an edge a line (Newton on the great circle of normals
  // perpendicular to it). The polished normal is kept only if it is not deeper.
  const Vec3 target = s.pa - s.h * s.c;
  int k = 0;
  const Vec3 near_pt = gjk_detail::Simplex::triangle(V[0] - target, V[1] - target, V[2] - target, &k) + target;
  int ends[2] = {-1, -1}, m = 0;
  for (int i = 0; i < 3; ++i)
    if (k & (1 << i)) ends[m < 2 ? m : 1] = i, ++m;
  if (m == 3) {  // GJK ended inside the face: the edge nearest to its point
    double best = INFINITY;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      const Vec3 e = V[j] - V[i];
      const double t = std::clamp((near_pt - V[i]).dot(e) / e.squaredNorm(), 0.0, 1.0);
      const double d = (V[i] + t * e - near_pt).norm();
      if (d < best) best = d, ends[0] = i, ends[1] = j;
    }
    m = 2;
  }
  auto exact_h = [&](const Vec3& c, Vec3* pa_out) {
    *pa_out = map.A.point(c);
    ++map.calls;
    return c.dot(*pa_out - map.vertex(-c));
  };
  detail::Solution best = s;
  Feature f = m == 1 ? Feature::Vertex : Feature::Edge;
  bool polished = false;
  auto offer = [&](const Vec3& c, const Vec3& pa, double h, const Vec3& pb, Feature feat) {
    if (h <= best.h + 1e-12 * scale) {
      best.c = c, best.pa = pa, best.h = h, best.pb = pb;
      f = feat;
      polished = true;
    }
  };
  // Edge (i, j): minimise h over the normals perpendicular to it, c(theta) on a great
  // circle, by Newton with the analytic support derivative. Returns the edge parameter t of
  // the contact point (outside [0, 1]: the contact is at a vertex instead).
  auto edge_solve = [&](int i, int j, const Vec3& c_start) {
    const Vec3 P = V[i], E = V[j] - V[i];
    const double elen = E.norm();
    const Vec3 ehat = E / elen;
    Vec3 u = c_start - c_start.dot(ehat) * ehat;
    if (!(u.norm() > 1e-12)) return 0.5;
    u.normalize();
    const Vec3 w = ehat.cross(u);
    double theta = 0;
    for (int it = 0; it < 30; ++it) {
      const Vec3 c = std::cos(theta) * u + std::sin(theta) * w, dc = -std::sin(theta) * u + std::cos(theta) * w;
      Mat3 J;
      const Vec3 pa = map.A.point(c, &J);
      ++map.calls;
      ++best.iterations;
      const double fval = c.dot(pa - P), g = (pa - P).dot(dc), H = dc.dot(J * dc) - fval;
      double step = H > 1e-9 * scale ? -g / H : (g > 0 ? -0.1 : 0.1);
      step = std::clamp(step, -0.5, 0.5);
      theta += step;
      if (std::abs(step) < opt.eps_m) {
        const Vec3 cf = std::cos(theta) * u + std::sin(theta) * w;
        Vec3 paf;
        const double h = exact_h(cf, &paf);
        const double t = (paf - P).dot(ehat) / elen;
        if (t >= 0 && t <= 1) offer(cf, paf, h, paf - h * cf, Feature::Edge);
        else if (h < 0) offer(cf, paf, h, paf - h * cf, Feature::None);  // a separating axis all the same
        return t;
      }
    }
    return 0.5;
  };
  auto vertex_solve = [&](int i, const Vec3& c_start) {
    detail::PointMap pm{map.A, V[i]};
    detail::Solution t = detail::lm_solve(pm, c_start, opt, opt.max_iterations, scale);
    // On a sharp ridge of the particle other local minima lie close by (see collide()).
    if (t.status == Status::Converged && t.curvature < 0.05 * a.shape->mean_radius()) {
      counters().second_starts.fetch_add(1, std::memory_order_relaxed);
      detail::second_starts(pm, &t, opt, scale, nullptr, 0);
    }
    map.calls += pm.calls;
    best.iterations += t.iterations;
    if (t.status == Status::Converged || t.status == Status::Separated) {
      Vec3 pa;
      const double h = exact_h(t.c, &pa);
      offer(t.c, pa, h, V[i], Feature::Vertex);
    }
  };
  if (m == 2) {
    const double t = edge_solve(ends[0], ends[1], s.c);
    if (t < 0 || t > 1) vertex_solve(t < 0 ? ends[0] : ends[1], s.c);
  } else if (m == 1) {
    // A vertex: its normal cone borders those of its two edges, where the minimum may sit.
    vertex_solve(ends[0], s.c);
    edge_solve(ends[0], (ends[0] + 1) % 3, s.c);
    edge_solve(ends[0], (ends[0] + 2) % 3, s.c);
  }
  // A deep overlap (erosion far beyond the particle's curvature: GJK's answer is only an
  // upper bound): try every edge and vertex, each from the direction towards it.
  if (best.h > 0.05 * a.shape->mean_radius()) {
    counters().second_starts.fetch_add(1, std::memory_order_relaxed);
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      const Vec3 e = V[j] - V[i];
      const Vec3 foot = V[i] + std::clamp(-V[i].dot(e) / e.squaredNorm(), 0.0, 1.0) * e;
      if (foot.norm() > 1e-12 * scale) edge_solve(i, j, foot.normalized());
      if (V[i].norm() > 1e-12 * scale) vertex_solve(i, V[i].normalized());
    }
  }
  if (!polished) best.pb = near_pt;
  s = best;
  if (have_face && face.h <= s.h) return finish(face, Feature::Face);
  if (s.h < 0) s.status = Status::Separated;
  if (s.status == Status::NotConverged && detail::count_not_converged())
    detail::log_not_converged("particle-triangle contact (replay line has \"triangle\" instead of \"b\")",
                              triangle_json(a, V));
  return finish(s, s.status == Status::Separated ? Feature::None : f);
}

}  // namespace grains::contact
