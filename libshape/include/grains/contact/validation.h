// Random pairs with a known contact, the seed's section 5.3.3 protocol (shared by the
// tests, the bench and `grains contact` checks): A at the origin, unrotated; a random unit
// normal c; pA = S_A(c); pB = pA - d c; B randomly rotated and placed so that S_B(-c) = pB.
// Shape groups of the seed's Table 1 (r+ = l e, r- = l (1 - e) per axis).
#pragma once

#include <optional>
#include <random>
#include <vector>

#include "grains/shape/posed_shape.h"
#include "grains/shape/random_rotation.h"

namespace grains::contact::validation {

enum class Group { PolySuperellipsoid, Superellipsoid, Ellipsoid };
const char* to_string(Group g);

struct ShapeRanges {
  double e_lo = 0.4, e_hi = 1.6;      // e1, e2
  double l_lo = 0.5, l_hi = 2.0;      // elongation per axis
  double ecc_lo = 0.2, ecc_hi = 0.8;  // eccentricity per axis
  static ShapeRanges of(Group g);
};

struct Case {
  PolySuperellipsoid shape_a, shape_b;
  Vec3 centre_a, centre_b;  // mass centres, shape frames
  Vec3 position_a, position_b;
  Quat q_a, q_b;
  Vec3 normal;              // the constructed common normal c (A -> B)
  Vec3 point_a, point_b;    // the constructed contact points
  double depth = 0;         // the constructed depth d (> 0 overlap, < 0 gap)
  double mean_radius = 0;   // of the twelve radii (the seed's r-bar)

  // Views valid while this Case lives at its address.
  PosedShape a() const { return PosedShape(shape_a, centre_a, position_a, q_a); }
  PosedShape b() const { return PosedShape(shape_b, centre_b, position_b, q_b); }
};

PolySuperellipsoid random_shape(const ShapeRanges& r, std::mt19937_64& rng);
using grains::random_rotation;  // grains/shape/random_rotation.h
Vec3 random_unit(std::mt19937_64& rng);

// Builds the case for given shapes, normal and depth; `offset` shifts the whole scene
// (for the far-from-origin checks), `q_a` rotates A (the seed uses the identity).
Case make_case(const PolySuperellipsoid& sa, const PolySuperellipsoid& sb, const Vec3& c, double depth,
               const Quat& q_b, const Vec3& offset = Vec3::Zero(), const Quat& q_a = Quat::Identity());

// n random cases of group g with depth uniform in [d_lo, d_hi].
std::vector<Case> random_cases(Group g, int n, double d_lo, double d_hi, std::uint64_t seed);

}  // namespace grains::contact::validation
