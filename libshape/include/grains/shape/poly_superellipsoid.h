// The poly-superellipsoid: eight superellipsoid octants sharing the exponents e1, e2
// (../shared/reference/poly-superellipsoid.md). A value type: 8 numbers, validated once.
//
// Frame: the shape frame has its origin at the geometric centre, where the eight octants
// meet. A point's (or a direction's) octant is chosen by the signs of its components:
// x >= 0 uses rx+, x < 0 uses rx-, and likewise for y and z.
#pragma once

#include <array>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace grains {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Thrown for invalid shape parameters; what() names the parameter and its value.
class ShapeError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Which special case a shape is, so callers can take exact fast paths (sphere-sphere
// contact, ellipsoid support without powers). Ordered from most to least special.
enum class ShapeKind { Sphere, Ellipsoid, PolyEllipsoid, Superellipsoid, PolySuperellipsoid };
const char* to_string(ShapeKind kind);

// Index of each radius in the 6-array, in the order the CLI and library files use.
enum Radius : int { RxPos = 0, RxNeg = 1, RyPos = 2, RyNeg = 3, RzPos = 4, RzNeg = 5 };

class PolySuperellipsoid {
 public:
  // r = {rx+, rx-, ry+, ry-, rz+, rz-}. Throws ShapeError unless every value is finite,
  // every radius > 0 and 0 < e1, e2 < 2.
  PolySuperellipsoid(const std::array<double, 6>& r, double e1, double e2);
  // {rx+, rx-, ry+, ry-, rz+, rz-, e1, e2}.
  static PolySuperellipsoid from_params(const std::array<double, 8>& p);
  // Parses "rx+,rx-,ry+,ry-,rz+,rz-,e1,e2" (commas or spaces). Throws ShapeError.
  static PolySuperellipsoid parse(const std::string& text);
  static PolySuperellipsoid sphere(double radius);
  static PolySuperellipsoid ellipsoid(double rx, double ry, double rz);
  static PolySuperellipsoid superellipsoid(double rx, double ry, double rz, double e1, double e2);

  const std::array<double, 6>& radii() const { return r_; }
  double radius(Radius i) const { return r_[i]; }
  double e1() const { return e1_; }
  double e2() const { return e2_; }
  std::array<double, 8> params() const;
  ShapeKind kind() const { return kind_; }
  // Largest and mean of the six radii (the paper's r-bar for one particle is the mean).
  double max_radius() const { return max_r_; }
  double mean_radius() const { return mean_r_; }
  // The support map's largest power, k = e / (2 - e) for the larger exponent (x ~ n^k near
  // an axis): sizes the reuse of its Taylor expansion (contact).
  double max_power() const { return max_k_; }

  // Octant radii for a point or direction with these signs (>= 0 takes +).
  Vec3 octant_radii(const Vec3& v) const {
    return {v.x() >= 0 ? r_[RxPos] : r_[RxNeg], v.y() >= 0 ? r_[RyPos] : r_[RyNeg],
            v.z() >= 0 ? r_[RzPos] : r_[RzNeg]};
  }

  // Inside-outside function F (< 1 inside, 1 on the surface, > 1 outside), shape frame.
  double inside_outside(const Vec3& p) const;
  // Outward unit normal at (or the gradient direction of F through) a point p != 0.
  Vec3 normal(const Vec3& p) const;
  // Parametric surface point, theta in [0, 2pi), phi in [-pi/2, pi/2].
  Vec3 surface_point(double theta, double phi) const;

  // Support point: the surface point furthest along direction n (any length, components
  // may be zero, tiny (1e-300), huge or -0). Shape frame, geometric-centre origin.
  // A zero direction returns the +z pole. Never NaN, never a wrong octant: a component that
  // is exactly 0 gives exactly 0 (octant + for -0). Outside the contract (n finite): NaN
  // gives the +z pole, infinite components act as the limit direction.
  Vec3 support(const Vec3& n) const;

  bool operator==(const PolySuperellipsoid& o) const {
    return r_ == o.r_ && e1_ == o.e1_ && e2_ == o.e2_;
  }

 private:
  Vec3 support_general(const Vec3& n) const;
  std::array<double, 6> r_;
  double e1_, e2_;
  ShapeKind kind_;
  // Kept, not recomputed: every non-spherical contact reads them (tolerance and reuse
  // scales), twice per pair and step.
  double max_r_, mean_r_, max_k_;
};

}  // namespace grains
