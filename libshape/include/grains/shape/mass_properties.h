// Exact mass properties of a poly-superellipsoid in closed form (beta/gamma functions,
// seed eqs. 10-19), with the FULL inertia tensor: for asymmetric shapes (r+ != r-) the
// products of inertia do not vanish, and the seed's diagonal-only tensor is wrong.
#pragma once

#include "grains/shape/poly_superellipsoid.h"

namespace grains {

struct MassProperties {
  double volume = 0;
  double mass = 0;
  Vec3 mass_centre = Vec3::Zero();       // shape frame, geometric-centre origin
  Mat3 inertia = Mat3::Zero();           // about the mass centre, shape axes
  Vec3 principal_moments = Vec3::Zero(); // ascending
  Mat3 principal_axes = Mat3::Identity();// columns, shape frame, right-handed
};

// Unit-octant moment M(p,q,s) = integral of x^p y^q z^s over the unit superellipsoid octant
// (x, y, z >= 0, radii 1); see the reference document.
double unit_octant_moment(int p, int q, int s, double e1, double e2);

// Raw moments of the solid about the geometric centre: volume, first moments and the
// second-moment matrix  integral of x x^T dV, unit density.
struct RawMoments {
  double volume = 0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
};
RawMoments raw_moments(const PolySuperellipsoid& shape);

// Converts raw moments (unit density) to mass properties with density rho: centre,
// inertia about the centre, eigen-decomposition. Shared by the closed form and the
// quasi-Monte-Carlo integrator.
MassProperties mass_properties_from_moments(const RawMoments& m, double density);

MassProperties mass_properties(const PolySuperellipsoid& shape, double density = 1.0);

}  // namespace grains
