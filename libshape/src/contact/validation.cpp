#include "grains/contact/validation.h"

#include <cmath>

#include "grains/shape/mass_properties.h"

namespace grains::contact::validation {

const char* to_string(Group g) {
  switch (g) {
    case Group::PolySuperellipsoid: return "poly-superellipsoid";
    case Group::Superellipsoid: return "superellipsoid";
    case Group::Ellipsoid: return "ellipsoid";
  }
  return "unknown";
}

ShapeRanges ShapeRanges::of(Group g) {
  ShapeRanges r;
  if (g != Group::PolySuperellipsoid) r.ecc_lo = r.ecc_hi = 0.5;
  if (g == Group::Ellipsoid) r.e_lo = r.e_hi = 1.0;
  return r;
}

PolySuperellipsoid random_shape(const ShapeRanges& r, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo == hi ? lo : lo + (hi - lo) * U(rng); };
  std::array<double, 6> radii{};
  for (int axis = 0; axis < 3; ++axis) {
    const double l = in(r.l_lo, r.l_hi), e = in(r.ecc_lo, r.ecc_hi);
    radii[2 * axis] = l * e;
    radii[2 * axis + 1] = l * (1 - e);
  }
  const double e1 = in(r.e_lo, r.e_hi), e2 = in(r.e_lo, r.e_hi);
  return PolySuperellipsoid(radii, e1, e2);
}

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  for (;;) {
    const Vec3 v(N(rng), N(rng), N(rng));
    const double n = v.norm();
    if (n > 1e-6) return v / n;
  }
}

Case make_case(const PolySuperellipsoid& sa, const PolySuperellipsoid& sb, const Vec3& c_in, double depth,
               const Quat& q_b, const Vec3& offset, const Quat& q_a) {
  const Vec3 c = c_in.normalized();
  Case k{sa, sb, mass_properties(sa).mass_centre, mass_properties(sb).mass_centre, offset, Vec3::Zero(),
         q_a.normalized(), q_b.normalized(), c, Vec3::Zero(), Vec3::Zero(), depth, 0};
  const PosedShape a = k.a();
  k.point_a = a.support(c);
  k.point_b = k.point_a - depth * c;
  const Mat3 Rb = k.q_b.toRotationMatrix();
  k.position_b = k.point_b - Rb * (sb.support(Rb.transpose() * (-c)) - k.centre_b);
  double s = 0;
  for (double r : sa.radii()) s += r;
  for (double r : sb.radii()) s += r;
  k.mean_radius = s / 12.0;
  return k;
}

std::vector<Case> random_cases(Group g, int n, double d_lo, double d_hi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> D(d_lo, d_hi);
  const ShapeRanges r = ShapeRanges::of(g);
  std::vector<Case> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    const PolySuperellipsoid sa = random_shape(r, rng), sb = random_shape(r, rng);
    const Vec3 c = random_unit(rng);
    const Quat qb = random_rotation(rng);
    out.push_back(make_case(sa, sb, c, D(rng), qb));
  }
  return out;
}

}  // namespace grains::contact::validation
