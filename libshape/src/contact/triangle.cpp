// Particle-triangle contact: face, edge and vertex (seed section 5.2 extended to facets).
#include <cmath>

#include "detail.h"

namespace grains::contact {
namespace detail {
void note_not_converged(const char* what, const std::string& replay);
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
                        Vec3* warm_normal) {
  const Vec3& o = a.position;
  TriangleMap map{LocalSupport(a, o), {v0 - o, v1 - o, v2 - o}};
  const Vec3* V = map.V;
  Result r;
  r.method = Method::Facet;
  const double R = bounding_radius(a);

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
  const double scale = R + std::max({(V[1] - V[0]).norm(), (V[2] - V[0]).norm(), (V[2] - V[1]).norm()});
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
      return finish(s, Feature::Face);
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
  // The triangle's contact point: the point of T nearest to pa - h c, and its feature.
  const Vec3 target = s.pa - s.h * s.c;
  int k = 0;
  s.pb = gjk_detail::Simplex::triangle(V[0] - target, V[1] - target, V[2] - target, &k) + target;
  // Feature by geometry, with a tolerance (rounding puts pb a hair inside a face):
  // the face when the normal is the face normal, a vertex when pb sits on one, else an edge.
  Feature f = Feature::Edge;
  const double tol = 1e-7 * scale;
  if (area2 > 0 && std::abs(s.c.dot(nf)) > 1 - 1e-9) f = Feature::Face;
  else if ((s.pb - V[0]).norm() < tol || (s.pb - V[1]).norm() < tol || (s.pb - V[2]).norm() < tol) f = Feature::Vertex;
  (void)k;
  if (s.status == Status::NotConverged) detail::note_not_converged("particle-triangle contact", triangle_json(a, V));
  return finish(s, s.status == Status::Separated ? Feature::None : f);
}

}  // namespace grains::contact
