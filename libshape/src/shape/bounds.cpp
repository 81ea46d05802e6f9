#include "grains/shape/bounds.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

namespace grains {

Aabb aabb(const PolySuperellipsoid& shape, const Mat3& rotation, const Vec3& origin) {
  Aabb box;
  const Vec3 ro = rotation * origin;
  for (int i = 0; i < 3; ++i) {
    // Row i of R is R^T e_i: the shape-frame direction whose support is extreme along world i.
    const Vec3 d = rotation.row(i).transpose();
    box.max[i] = rotation.row(i).dot(shape.support(d)) - ro[i];
    box.min[i] = rotation.row(i).dot(shape.support(-d)) - ro[i];
  }
  return box;
}

Aabb aabb(const PosedShape& posed) {
  Aabb box = aabb(*posed.shape, posed.rotation, posed.mass_centre);
  box.min += posed.position;
  box.max += posed.position;
  return box;
}

namespace {

// Cube-map direction: face f in 0..5 (axis f/2, sign + for even f), face coordinates
// (s, t) in [-1, 1]^2.
Vec3 face_direction(int f, double s, double t) {
  const int axis = f / 2;
  const double sign = (f % 2 == 0) ? 1.0 : -1.0;
  Vec3 d;
  d[axis] = sign;
  d[(axis + 1) % 3] = s;
  d[(axis + 2) % 3] = t;
  return d.normalized();
}

struct Cell {
  double ub;        // upper bound of R for the directions in this cell
  double s, t, h;   // centre and half-size in face coordinates
  int face;
  bool operator<(const Cell& o) const { return ub < o.ub; }
};

}  // namespace

BoundingRadius bounding_radius_bounds(const PolySuperellipsoid& shape, const Vec3& c,
                                      const BoundingRadiusOptions& opt) {
  BoundingRadius out;
  constexpr double margin = 1.0 + 1e-12;  // covers rounding in S(u), the dot products and cos g
  if (shape.kind() == ShapeKind::Sphere && !c.isZero(0.0)) {
    // Sphere about any point: R = r + |c| exactly. Branch and bound cannot prune a sphere
    // about a point a rounding error (1e-17) off its centre: every direction is nearly a
    // maximiser, so it would exhaust the budget and return a looser bound.
    const double r = shape.radius(RxPos), cn = c.norm();
    out.lower = r + cn;
    out.upper = out.lower * margin;
    out.farthest = -(r / cn) * c;
    return out;
  }
  if (c.isZero(0.0) && (shape.kind() == ShapeKind::Sphere || shape.kind() == ShapeKind::Ellipsoid)) {
    // Centred sphere or ellipsoid: the farthest points are the ends of the longest axis.
    int axis = 0;
    const auto& r = shape.radii();
    for (int a = 1; a < 3; ++a)
      if (r[2 * a] > r[2 * axis]) axis = a;
    out.lower = r[2 * axis];
    out.upper = out.lower * margin;
    out.farthest = Vec3::Zero();
    out.farthest[axis] = out.lower;
    out.evaluations = 0;
    return out;
  }

  auto eval = [&](int face, double s, double t, double h) -> Cell {
    const Vec3 u = face_direction(face, s, t);
    const Vec3 x = shape.support(u);
    ++out.evaluations;
    const double dist = (x - c).norm();
    if (dist > out.lower) {
      out.lower = dist;
      out.farthest = x;
    }
    double cos_g = 1.0;
    for (int k = 0; k < 4; ++k) {
      const Vec3 corner = face_direction(face, s + (k & 1 ? h : -h), t + (k & 2 ? h : -h));
      cos_g = std::min(cos_g, u.dot(corner));
    }
    const double hc = u.dot(x - c);
    // cos_g > 0 always (cells span at most 1/8 of a face, far under 90 degrees).
    return {hc / cos_g, s, t, h, face};
  };

  std::priority_queue<Cell> queue;
  constexpr int n0 = 16;  // initial cells per face edge: covering radius ~ 0.05 rad
  const double h0 = 1.0 / n0;
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i < n0; ++i)
      for (int j = 0; j < n0; ++j) queue.push(eval(f, -1.0 + (2 * i + 1) * h0, -1.0 + (2 * j + 1) * h0, h0));

  // Branch and bound: the largest cell bound is an upper bound of R at every moment.
  while (!queue.empty()) {
    const Cell top = queue.top();
    if (top.ub <= out.lower * (1.0 + opt.rel_tol) || out.evaluations + 4 > opt.max_evaluations) break;
    queue.pop();
    const double h = 0.5 * top.h;
    for (int k = 0; k < 4; ++k) {
      const Cell child = eval(top.face, top.s + (k & 1 ? h : -h), top.t + (k & 2 ? h : -h), h);
      // A cell whose bound is below an attained distance cannot hold the maximiser.
      if (child.ub > out.lower) queue.push(child);
    }
  }
  const double ub = queue.empty() ? out.lower : std::max(queue.top().ub, out.lower);
  out.upper = ub * margin;
  return out;
}

double bounding_radius(const PolySuperellipsoid& shape, const Vec3& centre) {
  return bounding_radius_bounds(shape, centre).upper;
}

}  // namespace grains
