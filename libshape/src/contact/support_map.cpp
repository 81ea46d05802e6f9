#include "grains/contact/support_map.h"

#include <cmath>

namespace grains::contact {
namespace {

inline double sgn(double v) { return v >= 0 ? 1.0 : -1.0; }

// The seed's eq. 9 in the ratio form of PolySuperellipsoid::support_general, keeping the
// intermediate beta1 = cos^2(theta), beta2 = cos^2(phi) (and their complements, formed
// without cancellation) that the derivative needs.
struct General {
  Vec3 x;
  double b1, b1c, b2, b2c;  // beta1, 1 - beta1, beta2, 1 - beta2
};

// One level of the ratio form: q in [0, 1] (smaller over larger magnitude), s = q^(2/(2-e)).
// major = (1+s)^(-e/2), minor = q^(e/(2-e)) major, grow = (1+s)^((2-e)/2), hi = 1/(1+s),
// lo = s/(1+s). As in PolySuperellipsoid::support_general: one log, two exp and one log1p
// (q^(2/(2-e)) = q q^(e/(2-e)) reuses the minor factor's power) instead of three pow();
// the support call is the non-spherical contact's inner loop.
struct Level {
  double major = 1, minor = 0, grow = 1, hi = 1, lo = 0;
};
inline Level level(double q, double e) {
  Level L;
  if (q > 0) {
    const double qe = std::exp(e / (2.0 - e) * std::log(q));
    const double sq = q * qe;
    L.major = std::exp(-0.5 * e * std::log1p(sq));
    L.minor = qe * L.major;
    L.grow = (1.0 + sq) * L.major;
    L.hi = 1.0 / (1.0 + sq);
    L.lo = sq * L.hi;
  }
  return L;
}

General general_support(const PolySuperellipsoid& s, const Vec3& n) {
  const Vec3 r = s.octant_radii(n);
  const double e1 = s.e1(), e2 = s.e2();
  const double a = r.x() * std::abs(n.x()), b = r.y() * std::abs(n.y()), c = r.z() * std::abs(n.z());
  General g{};
  double fx = 0, fy = 0, big = 0;
  g.b1 = 1, g.b1c = 0;
  if (a > 0 || b > 0) {
    const bool x_major = a >= b;
    big = x_major ? a : b;
    const Level L = level((x_major ? b : a) / big, e1);
    fx = x_major ? L.major : L.minor;
    fy = x_major ? L.minor : L.major;
    big *= L.grow;  // (a^p1 + b^p1)^(1/p1)
    g.b1 = x_major ? L.hi : L.lo;
    g.b1c = x_major ? L.lo : L.hi;
  }
  double gxy = 0, gz = 0;
  g.b2 = 0, g.b2c = 1;
  if (big > 0 || c > 0) {
    const bool xy_major = big >= c;
    const double top = xy_major ? big : c;
    const Level L = level((xy_major ? c : big) / top, e2);
    gxy = xy_major ? L.major : L.minor;
    gz = xy_major ? L.minor : L.major;
    g.b2 = xy_major ? L.hi : L.lo;
    g.b2c = xy_major ? L.lo : L.hi;
  }
  g.x = {sgn(n.x()) * r.x() * fx * gxy, sgn(n.y()) * r.y() * fy * gxy, sgn(n.z()) * r.z() * gz};
  return g;
}

// dS/dn by the chain rule through the logarithms of eq. 9:
//   d ln x = k1 (1-b1) L1 + k2 (1-b2) L2,  d ln y = -k1 b1 L1 + k2 (1-b2) L2,
//   d ln z = -k2 b2 L2,  with  L1 = dnx/nx - dny/ny,  L2 = b1 dnx/nx + (1-b1) dny/ny - dnz/nz,
//   k = e / (2 - e).  Needs every component of n nonzero.
// `scale` multiplies the whole matrix (the caller's 1 / |n_in|_max). The nine quotients
// by components of n are products with their three reciprocals: divisions were a large
// part of this function's cost.
Mat3 general_jacobian(const PolySuperellipsoid& s, const General& g, const Vec3& n, double scale) {
  const double k1 = s.e1() / (2.0 - s.e1()), k2 = s.e2() / (2.0 - s.e2());
  const double u = k2 * g.b2c;
  const double ix = scale / n.x(), iy = scale / n.y(), iz = scale / n.z();
  const double sx = g.x.x(), sy = g.x.y(), sz = g.x.z();
  const double rx = sx * ix, ry = sy * iy, rz = sz * iz;  // >= 0
  Mat3 J;
  J(0, 0) = rx * (k1 * g.b1c + u * g.b1);
  J(0, 1) = (sx * iy) * g.b1c * (u - k1);
  J(0, 2) = -(sx * iz) * u;
  J(1, 0) = (sy * ix) * g.b1 * (u - k1);
  J(1, 1) = ry * (k1 * g.b1 + u * g.b1c);
  J(1, 2) = -(sy * iz) * u;
  J(2, 0) = -(sz * ix) * k2 * g.b2 * g.b1;
  J(2, 1) = -(sz * iy) * k2 * g.b2 * g.b1c;
  J(2, 2) = rz * k2 * g.b2;
  return J;
}

}  // namespace

void support_with_jacobian(const PolySuperellipsoid& s, const Vec3& n_in, Vec3* x, Mat3* J) {
  const double scale = n_in.cwiseAbs().maxCoeff();
  if (!(scale > 0)) {
    *x = Vec3(0, 0, s.radius(RzPos));
    *J = Mat3::Zero();
    return;
  }
  const Vec3 n = n_in / scale;
  switch (s.kind()) {
    case ShapeKind::Sphere: {
      const double len = n.norm();
      const Vec3 u = n / len;
      *x = s.radius(RxPos) * u;
      *J = (s.radius(RxPos) / (len * scale)) * (Mat3::Identity() - u * u.transpose());
      return;
    }
    case ShapeKind::Ellipsoid:
    case ShapeKind::PolyEllipsoid: {
      // x = R^2 n / |R n|,  J = (R^2 - x x^T) / |R n|: no powers.
      const Vec3 r = s.octant_radii(n);
      const Vec3 rn = r.cwiseProduct(n);
      const double m = rn.norm();
      *x = r.cwiseProduct(rn) / m;
      Mat3 R2 = Mat3::Zero();
      R2.diagonal() = r.cwiseProduct(r);
      *J = (R2 - (*x) * x->transpose()) / (m * scale);
      return;
    }
    default:
      break;
  }
  const General g = general_support(s, n);
  *x = g.x;
  // A zero component (an axis-aligned direction, common for face contacts) makes the
  // derivative 0/0; it is taken at the component nudged to 1e-10 (n has max |n_i| = 1).
  constexpr double kFloor = 1e-10;
  const double inv_scale = 1.0 / scale;
  if (std::abs(n.x()) >= kFloor && std::abs(n.y()) >= kFloor && std::abs(n.z()) >= kFloor) {
    *J = general_jacobian(s, g, n, inv_scale);
    return;
  }
  Vec3 m = n;
  for (int i = 0; i < 3; ++i)
    if (std::abs(m[i]) < kFloor) m[i] = m[i] >= 0 ? kFloor : -kFloor;
  const General gm = general_support(s, m);
  *J = general_jacobian(s, gm, m, inv_scale);
}

}  // namespace grains::contact
