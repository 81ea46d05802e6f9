// True point-to-surface distance (docs/fit.md, "Report"): the closest surface point x* to p
// satisfies p - x* parallel to the normal n(x*). We minimise |X(u) - p|^2 over the unit
// direction u of the radial chart X(u) = d_s(u) u (2 unknowns, Levenberg-Marquardt in the
// tangent plane of u, central-difference Jacobian). At the result two numbers bracket the
// true distance: |X - p| (a real surface point: an upper bound) and |n . (p - X)| (the
// distance to the supporting plane at X: a lower bound outside, an upper bound inside); they
// agree exactly when p - X is parallel to n, so their gap is the reported accuracy.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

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
        // |x - p| is stationary: a step of 1e-9 (rad) changes it by ~1e-18 of the size.
        done = std::hypot(d1, d2) < 1e-9;
        u = u_new, x = x_new, f = f_new;
        lambda = std::max(lambda * 0.2, 1e-15);
      } else {
        lambda *= 8;
      }
    }
    if (!improved || done) break;
  }
}

// Outward unit normal at the surface point d_s(u) u of the ray along the unit vector u: the
// direction of grad F(u) (grad F is homogeneous), with the same scaling as
// ray_surface_distance (every power of order one).
Vec3 ray_normal(const double* s, const Vec3& u) {
  const double e1 = s[6], e2 = s[7];
  const double rx = u[0] >= 0.0 ? s[0] : s[1];
  const double ry = u[1] >= 0.0 ? s[2] : s[3];
  const double rz = u[2] >= 0.0 ? s[4] : s[5];
  const double ax = std::abs(u[0]) / rx, ay = std::abs(u[1]) / ry, az = std::abs(u[2]) / rz;
  double gx = 0, gy = 0, gz = 0;
  if (az > 0) gz = std::pow(az, 2.0 / e2 - 1.0) / rz;
  const bool x_major = ax >= ay;
  const double m = x_major ? ax : ay;
  if (m > 0) {
    const double q = (x_major ? ay : ax) / m;
    const double common = std::pow(m, 2.0 / e2 - 1.0) * std::pow(1.0 + std::pow(q, 2.0 / e1), e1 / e2 - 1.0);
    const double g_major = common, g_minor = q > 0 ? common * std::pow(q, 2.0 / e1 - 1.0) : 0.0;
    gx = (x_major ? g_major : g_minor) / rx;
    gy = (x_major ? g_minor : g_major) / ry;
  }
  const Vec3 g(std::copysign(gx, u[0]), std::copysign(gy, u[1]), std::copysign(gz, u[2]));
  const double n = g.norm();
  return n > 0 && std::isfinite(n) ? Vec3(g / n) : u;
}

// The cheap projection that serves most points of a big cloud: from the ray point of u, move
// to the ray point of the foot of p on the tangent plane, until p - x lies along the normal
// (the bracket's two bounds meet). Converges fast where the point is closer to the surface
// than the surface's radius of curvature (most scan points); returns false where it does not
// (sharp rims, deep inside), and the caller falls back to the full local search.
// `upper` = |p - x| (a real surface point), `plane` = n . (p - x) (signed, the supporting
// plane at x).
bool project_fast(const double* s, const Vec3& p, double size, Vec3 u, Vec3& x, double& upper, double& plane) {
  const double tol = 1e-12 * size;
  for (int it = 0; it < 20; ++it) {
    x = detail::ray_surface_distance(s, u.data()) * u;
    const Vec3 n = ray_normal(s, u);
    const Vec3 r = p - x;
    upper = r.norm();
    plane = n.dot(r);
    if (!std::isfinite(upper) || !std::isfinite(plane)) return false;
    if (upper - std::abs(plane) <= tol) return true;
    const Vec3 foot = p - plane * n;
    const double fn = foot.norm();
    if (!(fn > 1e-12 * size)) return false;
    u = foot / fn;
  }
  return false;
}

// Local search from the surface point in direction u0: the closest surface point of the
// basin p falls in there. Returns the signed distance, `acc` the bracket's gap, `xs` the
// surface point.
double refine(const PolySuperellipsoid& shape, const double* s, const Vec3& p, const Vec3& u0, double& acc, Vec3& xs) {
  const double size = shape.max_radius();
  const double F = shape.inside_outside(p);
  // Two charts of the surface by unit vectors, each well conditioned where the other is not:
  // the radial chart X(u) = d_s(u) u is Lipschitz everywhere but only C1 where the surface's
  // curvature is unbounded (the poles and rims of shapes with e > 1); the support map S(n) is
  // smooth there but its derivative blows up on the flat faces of shapes with e < 1. Minimise
  // in the radial chart, polish in the support chart, keep the closer surface point.
  auto radial = [&](const Vec3& u) { return Vec3(detail::ray_surface_distance(s, u.data()) * u); };
  auto support = [&](const Vec3& n) { return shape.support(n); };
  Vec3 u = u0, x;
  double f;
  minimise_on_chart(radial, p, size, u, x, f);
  Vec3 n = shape.normal(x);
  // Stationary already (p - x along the normal): the support chart has nothing to add.
  if (std::abs(std::sqrt(f) - std::abs(n.dot(p - x))) > 1e-9 * size) {
    Vec3 x2;
    double f2;
    minimise_on_chart(support, p, size, n, x2, f2);
    if (f2 < f) x = x2, f = f2, u = x2.normalized();
    n = shape.normal(x);
  }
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
  xs = x;
  const double upper = std::sqrt(f);
  const double plane = std::abs(n.dot(p - x));
  acc = std::abs(upper - plane);
  // Inside, both numbers are upper bounds: take the smaller.
  if (F < 1.0) return -std::min(upper, plane);
  return upper;
}

// A static 3-d tree over the surface samples: nearest sample, and all samples in a ball.
struct KdTree {
  struct Node {
    int lo, hi;  // index range in `idx`
    int dim = -1;  // -1: leaf
    double split = 0;
    int left = -1, right = -1;
  };
  std::span<const Vec3> pts;
  std::vector<int> idx;
  std::vector<Node> nodes;

  void build(std::span<const Vec3> p) {
    pts = p;
    idx.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) idx[i] = static_cast<int>(i);
    nodes.clear();
    nodes.reserve(2 * p.size() / 8 + 2);
    make(0, static_cast<int>(p.size()));
  }
  int make(int lo, int hi) {
    const int id = static_cast<int>(nodes.size());
    nodes.push_back({lo, hi});
    if (hi - lo <= 8) return id;
    Vec3 a = pts[idx[lo]], b = a;
    for (int i = lo; i < hi; ++i) a = a.cwiseMin(pts[idx[i]]), b = b.cwiseMax(pts[idx[i]]);
    int dim;
    (b - a).maxCoeff(&dim);
    const int mid = (lo + hi) / 2;
    std::nth_element(idx.begin() + lo, idx.begin() + mid, idx.begin() + hi,
                     [&](int i, int j) { return pts[i][dim] < pts[j][dim]; });
    const double split = pts[idx[mid]][dim];
    const int l = make(lo, mid), r = make(mid, hi);
    nodes[id].dim = dim, nodes[id].split = split, nodes[id].left = l, nodes[id].right = r;
    return id;
  }
  void nearest(int id, const Vec3& p, int& best, double& best_d2) const {
    const Node& nd = nodes[id];
    if (nd.dim < 0) {
      for (int i = nd.lo; i < nd.hi; ++i) {
        const double d2 = (pts[idx[i]] - p).squaredNorm();
        if (d2 < best_d2) best_d2 = d2, best = idx[i];
      }
      return;
    }
    const double t = p[nd.dim] - nd.split;
    nearest(t < 0 ? nd.left : nd.right, p, best, best_d2);
    if (t * t < best_d2) nearest(t < 0 ? nd.right : nd.left, p, best, best_d2);
  }
  template <class Fn>
  void ball(int id, const Vec3& p, double r2, const Fn& fn) const {
    const Node& nd = nodes[id];
    if (nd.dim < 0) {
      for (int i = nd.lo; i < nd.hi; ++i) {
        const double d2 = (pts[idx[i]] - p).squaredNorm();
        if (d2 <= r2) fn(idx[i], d2);
      }
      return;
    }
    const double t = p[nd.dim] - nd.split;
    ball(t < 0 ? nd.left : nd.right, p, r2, fn);
    if (t * t <= r2) ball(t < 0 ? nd.right : nd.left, p, r2, fn);
  }
};

}  // namespace

struct SurfaceDistance::Impl {
  PolySuperellipsoid shape;
  double s[8];
  double h = 0;  // every surface point lies within h/2 of a sample (up to the cells' bulge)
  std::vector<Vec3> pts, dirs;
  KdTree tree;
  explicit Impl(const PolySuperellipsoid& sh) : shape(sh) {}
};

SurfaceDistance::SurfaceDistance(const PolySuperellipsoid& shape, double spacing)
{
  auto built = std::make_shared<Impl>(shape);
  Impl& m = *built;
  const auto& r = shape.radii();
  const double sv[8] = {r[0], r[1], r[2], r[3], r[4], r[5], shape.e1(), shape.e2()};
  std::copy(sv, sv + 8, m.s);
  m.h = spacing * shape.max_radius();
  auto X = [&](const Vec3& u) { return Vec3(detail::ray_surface_distance(m.s, u.data()) * u); };
  // The radial chart on the six faces of a cube (tangent-warped, so the directions spread
  // evenly), each face cell split into four while one of its corners lies farther than h/2
  // from its centre: where the surface is oblique to the ray (a flat grain's rim, the ends
  // of a needle, a box's edges) the cells shrink until the surface spacing is h.
  auto dir = [](int face, double a, double b) {
    const int ax = face / 2;
    Vec3 v;
    v[ax] = face % 2 ? -1.0 : 1.0;
    v[(ax + 1) % 3] = std::tan(a * M_PI / 4);
    v[(ax + 2) % 3] = std::tan(b * M_PI / 4);
    return Vec3(v.normalized());
  };
  const int max_depth = 12;
  struct Cell {
    int face;
    double a0, a1, b0, b1;
    int depth;
  };
  std::vector<Cell> stack;
  const int n0 = 8;
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i < n0; ++i)
      for (int j = 0; j < n0; ++j)
        stack.push_back({f, -1 + 2.0 * i / n0, -1 + 2.0 * (i + 1) / n0, -1 + 2.0 * j / n0, -1 + 2.0 * (j + 1) / n0, 0});
  while (!stack.empty()) {
    const Cell c = stack.back();
    stack.pop_back();
    const double am = 0.5 * (c.a0 + c.a1), bm = 0.5 * (c.b0 + c.b1);
    const Vec3 uc = dir(c.face, am, bm), xc = X(uc);
    double far = 0;
    for (double a : {c.a0, c.a1})
      for (double b : {c.b0, c.b1}) far = std::max(far, (X(dir(c.face, a, b)) - xc).norm());
    if (far > 0.5 * m.h && c.depth < max_depth) {
      stack.push_back({c.face, c.a0, am, c.b0, bm, c.depth + 1});
      stack.push_back({c.face, am, c.a1, c.b0, bm, c.depth + 1});
      stack.push_back({c.face, c.a0, am, bm, c.b1, c.depth + 1});
      stack.push_back({c.face, am, c.a1, bm, c.b1, c.depth + 1});
    } else {
      m.pts.push_back(xc);
      m.dirs.push_back(uc);
    }
  }
  m.tree.build(m.pts);
  impl_ = std::move(built);
}

std::size_t SurfaceDistance::samples() const { return impl_->pts.size(); }
double SurfaceDistance::spacing() const { return impl_->h; }

double SurfaceDistance::operator()(const Vec3& p, double* accuracy, Vec3* closest) const {
  const Impl& m = *impl_;
  const double size = m.shape.max_radius();
  // The ray through p decides inside/outside (F(p) < 1 exactly when |p| < d_s(p/|p|)).
  const double len = p.norm();
  const Vec3 u0 = len > 1e-12 * size ? Vec3(p / len) : Vec3(0, 0, 1);
  const bool inside = len < detail::ray_surface_distance(m.s, u0.data());
  // A local search from direction u: the cheap projection, or the full one where it fails.
  auto local = [&](const Vec3& u, double& a, Vec3& x) {
    double upper, plane;
    if (project_fast(m.s, p, size, u, x, upper, plane)) {
      a = std::abs(upper - std::abs(plane));
      return inside ? -std::min(upper, std::abs(plane)) : upper;
    }
    return refine(m.shape, m.s, p, u, a, x);
  };
  double acc = 0;
  Vec3 x;
  // Outside the (convex) shape |x - p| has one local minimum on the surface, and the
  // supporting plane at any surface point is a lower bound: a converged projection from the
  // ray is the answer, bracketed by [n . (p - x), |p - x|].
  if (!inside) {
    double upper, plane;
    if (project_fast(m.s, p, size, u0, x, upper, plane) && plane >= 0) {
      if (accuracy) *accuracy = upper - plane;
      if (closest) *closest = x;
      return upper;
    }
  }
  // Bracket globally: the closest surface point x* has a sample within h/2, so that sample
  // lies within d* + h/2 of p, and d* <= the distance of any refined surface point. Refine
  // from the nearest sample. Outside the (convex) shape that is the answer. Inside there is
  // one local minimum per nearby face (the far face of a thin slab, the wall beside a flat
  // top): refine also from every sample in the ball of radius (best + h) that is not within
  // h/2 of a start or a surface point already reached, at most kMaxStarts in all.
  constexpr int kMaxStarts = 8;
  int j0 = 0;
  double d2 = std::numeric_limits<double>::infinity();
  m.tree.nearest(0, p, j0, d2);
  double best = local(m.dirs[j0], acc, x);
  // A point on the surface to rounding: no other surface point can be closer than 0 by more
  // than this distance itself, which is its accuracy.
  if (best < 0 && -best <= 1e-9 * size) {
    if (accuracy) *accuracy = std::max(acc, -best);
    if (closest) *closest = x;
    return best;
  }
  if (best < 0) {
    std::vector<Vec3> reached{x, m.pts[j0]};
    std::vector<std::pair<double, int>> cand;
    const double reach = std::abs(best) + m.h;
    m.tree.ball(0, p, reach * reach, [&](int j, double dd) { cand.emplace_back(dd, j); });
    std::sort(cand.begin(), cand.end());
    int starts = 1;
    const double excl2 = 0.25 * m.h * m.h;
    for (const auto& [dd, j] : cand) {
      if (starts >= kMaxStarts) break;
      if (std::sqrt(dd) > std::abs(best) + m.h) break;
      bool near = false;
      for (const Vec3& y : reached) near |= (m.pts[j] - y).squaredNorm() < excl2;
      if (near) continue;
      double a = 0;
      Vec3 xj;
      const double dj = local(m.dirs[j], a, xj);
      ++starts;
      reached.push_back(m.pts[j]);
      reached.push_back(xj);
      if (std::abs(dj) < std::abs(best)) best = dj, acc = a, x = xj;
    }
  }
  if (accuracy) *accuracy = acc;
  if (closest) *closest = x;
  return best;
}

double surface_distance(const PolySuperellipsoid& shape, const Vec3& p, double* accuracy) {
  return SurfaceDistance(shape)(p, accuracy);
}

DistanceStats distance_stats(const PolySuperellipsoid& shape, const Vec3& centre, const Quat& q,
                             std::span<const Vec3> points, std::vector<double>* each) {
  DistanceStats st;
  if (each) each->assign(points.size(), 0.0);
  if (points.empty()) return st;
  const SurfaceDistance dist(shape);
  const Mat3 Rt = q.normalized().toRotationMatrix().transpose();
  double sum = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    double acc = 0;
    const double d = std::abs(dist(Rt * (points[i] - centre), &acc));
    sum += d * d;
    if (each) (*each)[i] = d;
    if (d > st.max) st.max = d, st.argmax = i;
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
