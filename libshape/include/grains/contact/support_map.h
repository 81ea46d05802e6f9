// Support maps as the contact solvers see them: a support point AND its derivative
// J = dS/dn (the Hessian of the support function h(n) = n.S(n): symmetric, J n = 0).
// The derivative gives LM an exact Jacobian for the price of one support call, instead of
// the two extra calls (and the step-size trouble) of finite differences.
#pragma once

#include "grains/shape/posed_shape.h"

namespace grains::contact {

// Shape frame, geometric-centre origin. n: any finite direction (need not be unit).
// x is the same point PolySuperellipsoid::support(n) returns (to rounding). J is exact
// where the support map is differentiable; where it is not (a component of n exactly 0 on
// a flat face, e < 1: an infinite derivative), J is that of n with the zero component
// replaced by 1e-10|n|: large and finite, never NaN.
void support_with_jacobian(const PolySuperellipsoid& s, const Vec3& n, Vec3* x, Mat3* J);

// A posed shape as seen from a reference point o (A's mass centre): all contact arithmetic
// is relative, so world positions of 1e6 cost no precision.
struct LocalSupport {
  const PolySuperellipsoid* shape = nullptr;
  Mat3 R = Mat3::Identity();  // shape -> world
  Vec3 offset = Vec3::Zero(); // position - o - R * mass_centre: where the geometric centre is

  LocalSupport() = default;
  LocalSupport(const PosedShape& p, const Vec3& o)
      : shape(p.shape), R(p.rotation), offset((p.position - o) - p.rotation * p.mass_centre) {}

  Vec3 point(const Vec3& n) const { return offset + R * shape->support(R.transpose() * n); }
  Vec3 point(const Vec3& n, Mat3* J) const {
    Mat3 Js;
    const Vec3 p = point_shape_jacobian(n, &Js);
    *J = R * Js * R.transpose();
    return p;
  }
  // The point, with dS/dn in the SHAPE frame (the world one is R Js R^T): what the LM needs,
  // which forms only the tangent block of it.
  Vec3 point_shape_jacobian(const Vec3& n, Mat3* Js) const {
    Vec3 x;
    support_with_jacobian(*shape, R.transpose() * n, &x, Js);
    return offset + R * x;
  }
  Vec3 centre() const { return offset; }
};

// Any unit vector n -> orthonormal t1, t2 with (t1, t2, n) right-handed, continuous except
// on a measure-zero set, no division by zero (Duff et al. 2017, "Building an orthonormal
// basis, revisited"). The LM works in this frame, so c always sits at its equator.
inline void tangent_basis(const Vec3& n, Vec3* t1, Vec3* t2) {
  const double sign = n.z() >= 0 ? 1.0 : -1.0;
  const double a = -1.0 / (sign + n.z());
  const double b = n.x() * n.y() * a;
  *t1 = Vec3(1.0 + sign * n.x() * n.x() * a, sign * b, -sign * n.x());
  *t2 = Vec3(b, sign + n.y() * n.y() * a, -n.y());
}

}  // namespace grains::contact
