// A shape placed in the world: mass-centre position plus a unit quaternion that turns
// shape axes into world axes (seed eq. 22). Holds a pointer to a shared shape, so many
// particles share one PolySuperellipsoid.
#pragma once

#include <Eigen/Geometry>

#include "grains/shape/poly_superellipsoid.h"

namespace grains {

using Quat = Eigen::Quaterniond;

struct PosedShape {
  const PolySuperellipsoid* shape = nullptr;
  Vec3 mass_centre = Vec3::Zero();  // of the shape, in the shape frame (geometric-centre origin)
  Vec3 position = Vec3::Zero();     // of the mass centre, world frame
  Mat3 rotation = Mat3::Identity(); // shape frame -> world frame

  PosedShape() = default;
  PosedShape(const PolySuperellipsoid& s, const Vec3& centre_in_shape, const Vec3& pos, const Quat& q)
      : shape(&s), mass_centre(centre_in_shape), position(pos), rotation(q.normalized().toRotationMatrix()) {}
  // From a rotation already formed (a DEM's per-particle cache): R must be orthonormal.
  PosedShape(const PolySuperellipsoid& s, const Vec3& centre_in_shape, const Vec3& pos, const Mat3& R)
      : shape(&s), mass_centre(centre_in_shape), position(pos), rotation(R) {}

  // World support point along world direction n (any length): s + R (S(R^T n) - xc).
  Vec3 support(const Vec3& n) const {
    return position + rotation * (shape->support(rotation.transpose() * n) - mass_centre);
  }
  // Support relative to the mass centre (world axes): what contact code uses to stay
  // precise far from the origin.
  Vec3 support_local(const Vec3& n) const {
    return rotation * (shape->support(rotation.transpose() * n) - mass_centre);
  }
  Vec3 to_shape(const Vec3& world) const { return rotation.transpose() * (world - position) + mass_centre; }
  Vec3 to_world(const Vec3& p_shape) const { return position + rotation * (p_shape - mass_centre); }
};

}  // namespace grains
