#include "grains/shape/mass_properties.h"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace grains {
namespace {

// log B(x, y) via lgamma: stable for the small arguments that e -> 0 produces.
double log_beta(double x, double y) { return std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y); }

}  // namespace

double unit_octant_moment(int p, int q, int s, double e1, double e2) {
  // M(p,q,s) = (e1/2)^2 (e2/2) G(e1(p+1)/2) G(e1(q+1)/2) / G(e1(p+q+2)/2 + 1)
  //            * B(e2(s+1)/2, e2(p+q+2)/2 + 1)
  const double a = 0.5 * e1 * (p + 1), b = 0.5 * e1 * (q + 1), c = 0.5 * e1 * (p + q + 2) + 1.0;
  const double lg = std::lgamma(a) + std::lgamma(b) - std::lgamma(c) +
                    log_beta(0.5 * e2 * (s + 1), 0.5 * e2 * (p + q + 2) + 1.0);
  return 0.25 * e1 * e1 * 0.5 * e2 * std::exp(lg);
}

RawMoments raw_moments(const PolySuperellipsoid& shape) {
  const double e1 = shape.e1(), e2 = shape.e2();
  const double m000 = unit_octant_moment(0, 0, 0, e1, e2);
  const double m100 = unit_octant_moment(1, 0, 0, e1, e2);  // = M(0,1,0) by symmetry of the octant
  const double m001 = unit_octant_moment(0, 0, 1, e1, e2);
  const double m200 = unit_octant_moment(2, 0, 0, e1, e2);  // = M(0,2,0)
  const double m002 = unit_octant_moment(0, 0, 2, e1, e2);
  const double m110 = unit_octant_moment(1, 1, 0, e1, e2);
  const double m101 = unit_octant_moment(1, 0, 1, e1, e2);  // = M(0,1,1)

  const auto& r = shape.radii();
  RawMoments out;
  for (int ix = 0; ix < 2; ++ix)
    for (int iy = 0; iy < 2; ++iy)
      for (int iz = 0; iz < 2; ++iz) {
        const double a = r[RxPos + ix], b = r[RyPos + iy], c = r[RzPos + iz];
        const double sx = ix ? -1.0 : 1.0, sy = iy ? -1.0 : 1.0, sz = iz ? -1.0 : 1.0;
        const double abc = a * b * c;
        out.volume += abc * m000;
        out.first += abc * Vec3(a * sx * m100, b * sy * m100, c * sz * m001);
        out.second(0, 0) += abc * a * a * m200;
        out.second(1, 1) += abc * b * b * m200;
        out.second(2, 2) += abc * c * c * m002;
        out.second(0, 1) += abc * a * b * sx * sy * m110;
        out.second(0, 2) += abc * a * c * sx * sz * m101;
        out.second(1, 2) += abc * b * c * sy * sz * m101;
      }
  out.second(1, 0) = out.second(0, 1);
  out.second(2, 0) = out.second(0, 2);
  out.second(2, 1) = out.second(1, 2);
  return out;
}

MassProperties mass_properties_from_moments(const RawMoments& m, double density) {
  MassProperties p;
  p.volume = m.volume;
  p.mass = density * m.volume;
  p.mass_centre = m.first / m.volume;
  // Second moment about the mass centre, then I = tr(C) 1 - C (C = integral of x x^T dm).
  const Mat3 c = density * (m.second - m.volume * p.mass_centre * p.mass_centre.transpose());
  p.inertia = c.trace() * Mat3::Identity() - c;
  p.inertia = 0.5 * (p.inertia + p.inertia.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Mat3> eig(p.inertia);
  p.principal_moments = eig.eigenvalues();
  p.principal_axes = eig.eigenvectors();
  if (p.principal_axes.determinant() < 0) p.principal_axes.col(2) *= -1.0;
  return p;
}

MassProperties mass_properties(const PolySuperellipsoid& shape, double density) {
  return mass_properties_from_moments(raw_moments(shape), density);
}

}  // namespace grains
