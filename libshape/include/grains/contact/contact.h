// Contact geometry between posed shapes (seed section 5). Pure geometry: no forces, no
// time. libdem calls this; it never looks inside a shape.
//
// DRAFT INTERFACE (the contact-detection work owns and may refine it; keep libdem's use
// to these names).
#pragma once

#include <cstdint>

#include "grains/shape/posed_shape.h"

namespace grains::contact {

enum class Method : std::uint8_t {
  None,          // rejected by the bounding prefilter
  SphereSphere,  // analytic
  SphereWall,    // analytic
  Wall,          // one support call (seed eq. 24)
  Facet,         // particle-triangle: face, edge or vertex
  LM,            // Levenberg-Marquardt on the contact direction
  GJK,           // GJK on eroded shapes
  EPA,           // deep-contact fallback
};
const char* to_string(Method m);

enum class Status : std::uint8_t { Converged, Separated, NotConverged };

struct Options {
  enum class Algorithm { Hybrid, LM, GJK } algorithm = Algorithm::Hybrid;
  double eps_l = 1e-6;  // |d.c| > (1 - eps_l)|d|  (paper: 0.05, which leaves the normal ~18 deg off)
  double eps_m = 1e-9;  // parameter step (rad)
  double eps_c = 1e-6;  // GJK: |v|^2 - v.c < eps_c |v|^2
  int max_iterations = 50;
  // Returns false and fills *why for an impossible value (Ceres' Options::IsValid style).
  bool is_valid(std::string* why) const;
};

struct Result {
  bool touching = false;
  double depth = 0;           // > 0 overlap, < 0 separation when known
  Vec3 normal = Vec3::UnitZ();// unit, from A towards B
  Vec3 point_a = Vec3::Zero();// on A's surface, world
  Vec3 point_b = Vec3::Zero();// on B's surface, world
  int iterations = 0;
  int support_calls = 0;
  Method method = Method::None;
  Status status = Status::Separated;
};

// Particle-particle. warm_normal: in, the cached contact normal of this pair (or zero for
// a cold start from the centre-joining direction); out, the normal to cache for next step.
Result collide(const PosedShape& a, const PosedShape& b, const Options& opt, Vec3* warm_normal = nullptr);

// Particle against an infinite plane through `point` with outward unit normal `n`
// (the side particles live on).
Result collide_plane(const PosedShape& a, const Vec3& point, const Vec3& n);

}  // namespace grains::contact
