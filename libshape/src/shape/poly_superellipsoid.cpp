#include "grains/shape/poly_superellipsoid.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace grains {
namespace {

const char* const kParamNames[8] = {"rx+", "rx-", "ry+", "ry-", "rz+", "rz-", "e1", "e2"};

std::string format_value(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

void validate(const std::array<double, 6>& r, double e1, double e2) {
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(r[i]))
      throw ShapeError(std::string("shape parameter ") + kParamNames[i] + " = " + format_value(r[i]) +
                       " is not finite");
    if (!(r[i] > 0))
      throw ShapeError(std::string("shape parameter ") + kParamNames[i] + " = " + format_value(r[i]) +
                       " must be > 0");
  }
  const double e[2] = {e1, e2};
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(e[i]))
      throw ShapeError(std::string("shape parameter ") + kParamNames[6 + i] + " = " + format_value(e[i]) +
                       " is not finite");
    if (!(e[i] > 0 && e[i] < 2))
      throw ShapeError(std::string("shape parameter ") + kParamNames[6 + i] + " = " + format_value(e[i]) +
                       " must lie in (0, 2)");
  }
}

ShapeKind classify(const std::array<double, 6>& r, double e1, double e2) {
  const bool symmetric = r[RxPos] == r[RxNeg] && r[RyPos] == r[RyNeg] && r[RzPos] == r[RzNeg];
  const bool ellipsoidal = e1 == 1.0 && e2 == 1.0;
  if (ellipsoidal) {
    if (!symmetric) return ShapeKind::PolyEllipsoid;
    if (r[RxPos] == r[RyPos] && r[RyPos] == r[RzPos]) return ShapeKind::Sphere;
    return ShapeKind::Ellipsoid;
  }
  return symmetric ? ShapeKind::Superellipsoid : ShapeKind::PolySuperellipsoid;
}

inline double sgn(double v) { return v >= 0 ? 1.0 : -1.0; }

}  // namespace

const char* to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::Sphere: return "sphere";
    case ShapeKind::Ellipsoid: return "ellipsoid";
    case ShapeKind::PolyEllipsoid: return "poly-ellipsoid";
    case ShapeKind::Superellipsoid: return "superellipsoid";
    case ShapeKind::PolySuperellipsoid: return "poly-superellipsoid";
  }
  return "unknown";
}

PolySuperellipsoid::PolySuperellipsoid(const std::array<double, 6>& r, double e1, double e2)
    : r_(r), e1_(e1), e2_(e2) {
  validate(r, e1, e2);
  kind_ = classify(r, e1, e2);
  max_r_ = *std::max_element(r_.begin(), r_.end());
  double sum = 0;
  for (double v : r_) sum += v;
  mean_r_ = sum / 6.0;
  const double e = std::max(e1, e2);
  max_k_ = e / (2.0 - e);
}

PolySuperellipsoid PolySuperellipsoid::from_params(const std::array<double, 8>& p) {
  return PolySuperellipsoid({p[0], p[1], p[2], p[3], p[4], p[5]}, p[6], p[7]);
}

PolySuperellipsoid PolySuperellipsoid::parse(const std::string& text) {
  std::string t = text;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream in(t);
  std::array<double, 8> p{};
  std::string tok;
  int n = 0;
  while (in >> tok) {
    if (n >= 8) throw ShapeError("shape \"" + text + "\" has more than 8 values (rx+,rx-,ry+,ry-,rz+,rz-,e1,e2)");
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    // stod rejects "nan"/"inf" spellings on some libcs; accept them so validation names them.
    if (used != tok.size()) {
      if (tok == "nan" || tok == "NaN") v = std::nan(""), used = tok.size();
      else if (tok == "inf" || tok == "+inf") v = INFINITY, used = tok.size();
      else if (tok == "-inf") v = -INFINITY, used = tok.size();
    }
    if (used != tok.size())
      throw ShapeError(std::string("shape parameter ") + kParamNames[n] + " = \"" + tok + "\" is not a number");
    p[n++] = v;
  }
  if (n != 8)
    throw ShapeError("shape \"" + text + "\" has " + std::to_string(n) +
                     " values; expected 8: rx+,rx-,ry+,ry-,rz+,rz-,e1,e2");
  return from_params(p);
}

PolySuperellipsoid PolySuperellipsoid::sphere(double radius) {
  return PolySuperellipsoid({radius, radius, radius, radius, radius, radius}, 1.0, 1.0);
}
PolySuperellipsoid PolySuperellipsoid::ellipsoid(double rx, double ry, double rz) {
  return PolySuperellipsoid({rx, rx, ry, ry, rz, rz}, 1.0, 1.0);
}
PolySuperellipsoid PolySuperellipsoid::superellipsoid(double rx, double ry, double rz, double e1, double e2) {
  return PolySuperellipsoid({rx, rx, ry, ry, rz, rz}, e1, e2);
}

std::array<double, 8> PolySuperellipsoid::params() const {
  return {r_[0], r_[1], r_[2], r_[3], r_[4], r_[5], e1_, e2_};
}

double PolySuperellipsoid::inside_outside(const Vec3& p) const {
  const Vec3 r = octant_radii(p);
  const double ax = std::abs(p.x()) / r.x(), ay = std::abs(p.y()) / r.y(), az = std::abs(p.z()) / r.z();
  // Scale the in-plane pair by its larger member before the powers so that the large
  // exponents 2/e (e -> 0) neither overflow nor underflow for ordinary points.
  const double m = std::max(ax, ay);
  double g = 0;
  if (m > 0) {
    const double s = std::pow(ax / m, 2.0 / e1_) + std::pow(ay / m, 2.0 / e1_);
    g = std::pow(m, 2.0 / e2_) * std::pow(s, e1_ / e2_);
  }
  return g + std::pow(az, 2.0 / e2_);
}

Vec3 PolySuperellipsoid::normal(const Vec3& p) const {
  const Vec3 r = octant_radii(p);
  double ax = std::abs(p.x()) / r.x(), ay = std::abs(p.y()) / r.y(), az = std::abs(p.z()) / r.z();
  // F is homogeneous (F(t p) = t^(2/e2) F(p)), so the gradient's direction does not change
  // along a ray: scale the largest scaled component to 1 first. Points deep inside or far
  // outside then give the same normal as their radial projection instead of underflowing.
  const double top = std::max({ax, ay, az});
  if (!(top > 0) || !std::isfinite(top)) return Vec3(0, 0, 1);
  ax /= top, ay /= top, az /= top;
  const double m = std::max(ax, ay);
  Vec3 g(0, 0, 0);
  if (m > 0) {
    // dF/dx = (2/e2) G^(e1/e2 - 1) ax^(2/e1 - 1) / rx with G = ax^(2/e1) + ay^(2/e1);
    // written with the in-plane pair scaled by m so neither power overflows.
    const double qx = ax / m, qy = ay / m;
    const double s = std::pow(qx, 2.0 / e1_) + std::pow(qy, 2.0 / e1_);
    const double common = std::pow(m, 2.0 / e2_ - 1.0) * std::pow(s, e1_ / e2_ - 1.0);
    g.x() = common * std::pow(qx, 2.0 / e1_ - 1.0) / r.x();
    g.y() = common * std::pow(qy, 2.0 / e1_ - 1.0) / r.y();
  }
  g.z() = az > 0 ? std::pow(az, 2.0 / e2_ - 1.0) / r.z() : 0.0;
  g.x() *= sgn(p.x());
  g.y() *= sgn(p.y());
  g.z() *= sgn(p.z());
  const double len = g.norm();
  if (!(len > 0) || !std::isfinite(len)) {
    // At the pole (x = y = 0) or an edge where a power blows up: the limit direction.
    if (m == 0) return Vec3(0, 0, sgn(p.z()));
    if (az == 0) {
      Vec3 h(g.x(), g.y(), 0);
      if (h.allFinite() && h.norm() > 0) return h.normalized();
    }
    return p.normalized();
  }
  return g / len;
}

Vec3 PolySuperellipsoid::surface_point(double theta, double phi) const {
  const double ct = std::cos(theta), st = std::sin(theta), cp = std::cos(phi), sp = std::sin(phi);
  const double x = sgn(ct) * std::pow(std::abs(ct), e1_) * std::pow(std::abs(cp), e2_);
  const double y = sgn(st) * std::pow(std::abs(st), e1_) * std::pow(std::abs(cp), e2_);
  const double z = sgn(sp) * std::pow(std::abs(sp), e2_);
  return {x * (x >= 0 ? r_[RxPos] : r_[RxNeg]), y * (y >= 0 ? r_[RyPos] : r_[RyNeg]),
          z * (z >= 0 ? r_[RzPos] : r_[RzNeg])};
}

Vec3 PolySuperellipsoid::support(const Vec3& n_in) const {
  // Remove the direction's scale first: components of 1e-300 or 1e300 then behave like any
  // other, and every ratio formed below lies in [0, 1].
  if (!n_in.allFinite()) [[unlikely]] {
    // Outside the contract (n finite), but never answer NaN: NaN gives the +z pole, infinite
    // components dominate (the direction of the limit).
    if (n_in.hasNaN()) return Vec3(0, 0, r_[RzPos]);
    const Vec3 lim(std::isinf(n_in.x()) ? std::copysign(1.0, n_in.x()) : 0.0,
                   std::isinf(n_in.y()) ? std::copysign(1.0, n_in.y()) : 0.0,
                   std::isinf(n_in.z()) ? std::copysign(1.0, n_in.z()) : 0.0);
    return support(lim);
  }
  const double scale = n_in.cwiseAbs().maxCoeff();
  if (!(scale > 0)) return Vec3(0, 0, r_[RzPos]);
  const Vec3 n = n_in / scale;
  const Vec3 r = octant_radii(n);
  switch (kind_) {
    case ShapeKind::Sphere:
      return r_[0] * n.normalized();
    case ShapeKind::Ellipsoid:
    case ShapeKind::PolyEllipsoid: {
      // x = R^2 n / |R n| per octant: no powers.
      const Vec3 rn = r.cwiseProduct(n);
      return r.cwiseProduct(rn) / rn.norm();
    }
    default:
      return support_general(n);
  }
}

// The support map of seed eq. 9, rewritten with ratios that never exceed 1:
//   level 1 (x-y):  a = rx|nx|, b = ry|ny|, p1 = 2/(2-e1);  with q = min/max of (a, b),
//                   s1 = q^p1 = (v/u)^2 or its inverse, beta1 = 1/(1+s1) for the larger one;
//   level 2 (xy-z): the in-plane pair acts as one magnitude A = max(a,b)(1+s1)^((2-e1)/2)
//                   against c = rz|nz| with p2 = 2/(2-e2), the same construction.
// Each factor beta^(e/2) and (1-beta)^(e/2) is formed as (1+s)^(-e/2) and q^(e/(2-e))(1+s)^(-e/2),
// so tiny components give exact zeros or tiny values (never 0 * inf) and e near 2 cannot
// overflow the large exponent p. A component that is exactly 0 gives exactly 0.
//
// Cost: per level one log, two exp and one log1p instead of the four pow() of the direct
// form: q^p = q * q^(e/(2-e)) reuses the minor factor's power, and
// (1+s)^((2-e)/2) = (1+s) (1+s)^(-e/2) reuses the major one. The results equal the direct
// form's to 1e-15; the A/B timing of both is in bench/shape.md.
namespace {

struct Split {
  double major = 1, minor = 0, grow = 1;  // beta^(e/2), (1-beta)^(e/2), (1+s)^((2-e)/2)
};

// q in [0, 1]: ratio of the smaller to the larger magnitude at one level.
inline Split split(double q, double e) {
  Split out;
  if (q > 0) {
    const double qe = std::exp(e / (2.0 - e) * std::log(q));
    const double s = q * qe;  // q^(2/(2-e))
    out.major = std::exp(-0.5 * e * std::log1p(s));
    out.minor = qe * out.major;
    out.grow = (1.0 + s) * out.major;
  }
  return out;
}

}  // namespace

Vec3 PolySuperellipsoid::support_general(const Vec3& n) const {
  const Vec3 r = octant_radii(n);
  const double a = r.x() * std::abs(n.x()), b = r.y() * std::abs(n.y()), c = r.z() * std::abs(n.z());

  double fx = 0, fy = 0, big = 0;  // fx = beta1^(e1/2), fy = (1-beta1)^(e1/2)
  if (a > 0 || b > 0) {
    const bool x_major = a >= b;
    big = x_major ? a : b;
    const Split s1 = split((x_major ? b : a) / big, e1_);
    fx = x_major ? s1.major : s1.minor;
    fy = x_major ? s1.minor : s1.major;
    big *= s1.grow;  // A
  }
  double gxy = 0, gz = 0;  // gxy = beta2^(e2/2), gz = (1-beta2)^(e2/2)
  if (big > 0 || c > 0) {
    const bool xy_major = big >= c;
    const double top = xy_major ? big : c;
    const Split s2 = split((xy_major ? c : big) / top, e2_);
    gxy = xy_major ? s2.major : s2.minor;
    gz = xy_major ? s2.minor : s2.major;
  }
  return {sgn(n.x()) * r.x() * fx * gxy, sgn(n.y()) * r.y() * fy * gxy, sgn(n.z()) * r.z() * gz};
}

}  // namespace grains
