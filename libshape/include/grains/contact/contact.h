// Contact geometry between posed shapes (seed section 5). Pure geometry: no forces, no
// time. libdem calls this; it never looks inside a shape.
//
// Conventions (every function below):
//   normal   unit, from A towards B (for walls and facets: from the particle into the wall)
//   depth    > 0 overlap; < 0 a proven gap: |depth| is a LOWER bound on the distance
//            (the support planes along `normal` are at least that far apart). When the
//            bounding prefilter rejected the pair (Method::None, touching = false, no
//            support call) it is minus the gap between the bounding volumes along `normal`.
//   point_a  on A's surface, point_b on B's surface (world), point_b = point_a - depth*normal
//            at the common normal; for Method::None the bounding volumes' extreme points
//            along +-normal instead (not on the surfaces)
// All arithmetic is done relative to A's mass centre, so poses 1e6 length units from the
// origin lose nothing beyond the rounding of the positions themselves.
// The hot path (every function here) allocates nothing and is thread-safe.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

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
  EPA,           // reserved: deep-contact fallback (not used; see docs/contact.md)
};
const char* to_string(Method m);

enum class Status : std::uint8_t { Converged, Separated, NotConverged };
const char* to_string(Status s);

// Which feature of a triangle produced a facet contact.
enum class Feature : std::uint8_t { None, Face, Edge, Vertex };
const char* to_string(Feature f);

struct Options {
  enum class Algorithm { Hybrid, LM, GJK } algorithm = Algorithm::Hybrid;
  // LM stop (seed eq. 33): 1 - |d.c|/|d| < eps_l  (d parallel to c: the common normal) AND
  // the last Newton step (the estimated angular error of the normal, rad) < eps_m.
  // The seed's eps_l = 0.05 leaves the normal up to 18 deg off; ours default to converged.
  double eps_l = 1e-6;
  double eps_m = 1e-6;
  // The same common-normal test measured against the pair's size instead of |d|: the
  // tangential offset of the two support points below eps_t x (sum of the bounding radii)
  // passes as well (still with the step < eps_m). |d| is the overlap, so near touch the
  // first test asks for offsets of 1e-10 m at 1e-7 m overlaps, which rounding and the
  // non-smooth support map of flat faces (e < 1) cannot give; the depth error the offset
  // leaves is below offset x normal error (convexity of the support function). 0: only
  // eps_l (the seed's test). docs/contact.md, bench/contact.md.
  double eps_t = 2e-3;
  // GJK stop (seed eq. 34): |v|^2 - v.w < eps_c |v|^2.
  double eps_c = 1e-6;
  // Support reuse (collide_unfiltered with a SupportCache): a shape's support point and
  // derivative at a local direction within a small window of the one last evaluated
  // exactly for this pair come from its Taylor expansion there (first order, plus the
  // second-order term along the direction) instead of being evaluated (the transcendental
  // calls dominate a settled step). The window is sized so that the expansion's error
  // bound changes the depth by at most reuse_tol x depth; the bound is checked again at the
  // answer and the pair re-solved exactly if it fails, and separated answers are always
  // exact (proven gaps stay proofs). 0: never reuse. Only callers that keep a cache per
  // pair (a DEM) are affected. On a settled packing the default changes the depth by about
  // the rounding of the exact path, far inside the detector's own spread: docs/contact.md,
  // bench/contact.md.
  double reuse_tol = 1e-4;
  // Hybrid: a cold start (no warm normal) on pointed shapes (an exponent above 1.4) that finds a
  // contact starts LM again from the shapes' axes and around the answer and keeps the
  // shallowest: from the centre direction alone it can stop at a deeper local minimum of
  // such shapes. Costs several times the support calls of such cold contacts (a DEM's
  // contacts are warm from their first touch: no cost there). false: the seed's single
  // start (bench/contact.md compares both).
  bool cold_multistart = true;
  int max_iterations = 30;  // LM iterations before the hybrid hands over to GJK
  int max_gjk_iterations = 64;
  // Returns false and fills *why for an impossible value (Ceres' Options::IsValid style).
  bool is_valid(std::string* why) const;
};

struct Result {
  bool touching = false;
  double depth = 0;
  Vec3 normal = Vec3::UnitZ();
  Vec3 point_a = Vec3::Zero();
  Vec3 point_b = Vec3::Zero();
  int iterations = 0;     // LM iterations (trial steps) + GJK iterations
  int support_calls = 0;  // evaluations of the pair's support map (one point of each shape)
  int reused = 0;         // of those, shape points taken from a SupportCache (0, 1 or 2 per evaluation)
  Method method = Method::None;
  Status status = Status::Separated;
  Feature feature = Feature::None;  // facets only
};

// What the bounding prefilter needs of one shape, about its mass centre: computed once per
// SHAPE (not per pose, not per pair) and cached by the caller (a DEM shape table), because
// the exact radius costs many support calls (bench/contact.md). Both parts are exact up to
// rounding (grains/shape/bounds.h), so the prefilter is as tight as these volumes allow and
// never rejects a real contact.
struct Bound {
  double radius = 0;                 // true bounding radius about the mass centre (rigorous upper bound)
  Vec3 box_centre = Vec3::Zero();    // exact AABB of the shape in SHAPE axes, relative to
  Vec3 box_half = Vec3::Zero();      //   the mass centre: centre and half-extents
  // The solvers' length scale for this shape, cheap_bounding_radius (below): their
  // tolerances were tuned against it. Kept here because a settled step asks for it twice
  // per touching pair; 0: computed by the call.
  double length_scale = 0;
  // For the shape scaled by s about its geometric centre (the mass centre scales with it).
  // length_scale * s may differ from the scaled shape's own in the last bit: a caller that
  // wants the solvers' numbers unchanged sets it from cheap_bounding_radius of that shape.
  Bound scaled(double s) const { return {radius * s, box_centre * s, box_half * s, length_scale * s}; }
};
// The exact bound of a shape whose mass centre is `mass_centre` (shape frame). Allocates
// (branch and bound of bounds.h): call it once per shape, off the hot path.
Bound bound(const PolySuperellipsoid& shape, const Vec3& mass_centre);
inline Bound bound(const PosedShape& p) { return bound(*p.shape, p.mass_centre); }

// Particle-particle. warm_normal: in, the cached contact normal of this pair (or zero /
// nullptr for a cold start from the centre-joining direction); out, the normal to cache
// for the next step (also written for separated pairs: the separating axis found; left
// alone when the prefilter rejects the pair).
// bound_a, bound_b: the shapes' cached bounds (bound() above; what a DEM passes). Without
// one it is computed here (exact, slow and allocating: fine for `grains contact`, not for
// a simulation loop). The result does not depend on whether they were passed.
// Prefilter, both tests conservative: (1) centre distance > radius_a + radius_b; (2) the
// shapes' exact boxes, posed (oriented boxes), are disjoint: separating-axis test on their
// 15 axes, which is exact for two boxes, so it rejects every pair whose posed boxes (and
// hence whose world AABBs computed from them) are disjoint. No support call.
Result collide(const PosedShape& a, const PosedShape& b, const Options& opt = {}, Vec3* warm_normal = nullptr,
               const Bound* bound_a = nullptr, const Bound* bound_b = nullptr);

// collide() without its prefilter: for a pair that touched a step ago (a DEM's persistent
// contacts), where the prefilter almost never rejects and its 15-axis test was the largest
// single cost of a settled packing's step. The same result as collide() where the
// prefilter would pass the pair; where it would reject it, the solver finds a separating
// axis itself (Separated; depth = minus a lower bound of the distance, as there).
// cache: this pair's SupportCache (Options::reuse_tol > 0), or nullptr.
// bound_a, bound_b: optional, only their length_scale is read (the solvers' tolerances);
// without them it is computed (the same value).
struct SupportCache;
Result collide_unfiltered(const PosedShape& a, const PosedShape& b, const Options& opt = {}, Vec3* warm_normal = nullptr,
                          SupportCache* cache = nullptr, const Bound* bound_a = nullptr, const Bound* bound_b = nullptr);

// A pair's last exact support evaluations, one per shape, in the shape's own frame (so they
// stay valid however the grains move; a change of the SHAPE, e.g. its scale, voids them:
// clear()). Kept by the caller per pair, like the warm normal; plain data (checkpointable).
struct SupportCache {
  struct Side {
    Vec3 u = Vec3::Zero();  // unit local direction evaluated; zero: empty
    Vec3 x = Vec3::Zero();  // support point there
    Mat3 J = Mat3::Zero();  // dS/dn there (for |n| = 1)
  };
  Side a, b;
  double depth = 0;  // the pair's depth at the last call (sizes the next call's windows)
  void clear() { *this = SupportCache{}; }
};

// The overlap of the two shapes' support planes along the unit direction c (from A towards
// B): c.(S_A(c) - S_B(-c)), from exact support points, relative to A's mass centre. Any c
// gives an upper bound of the penetration depth (< 0: c separates the shapes by at least
// minus it); a common normal gives the depth itself. What a check of a detector's (or a
// cache's) depth at the normal it reported compares against.
double support_overlap(const PosedShape& a, const PosedShape& b, const Vec3& c);

// Particle against an infinite plane through `point` with outward unit normal `n` (the side
// particles live on). One support call; analytic for spheres.
Result collide_plane(const PosedShape& a, const Vec3& point, const Vec3& n);

// A particle-plane pair's last exact support evaluation (plane_contact_point), in the shape's
// frame; plain data, kept per pair by the caller like a SupportCache.
struct PlaneCache {
  SupportCache::Side side;
  double depth = 0;  // the depth at the last call (sizes the next call's window)
  void clear() { *this = PlaneCache{}; }
};

// collide_plane's geometry without its Result, for a DEM's plane walls (every nearby grain,
// every step): the deepest point of `a` below the plane (its support point along -n, world)
// and *depth, the overlap (> 0) or minus the gap. Exact (one support call) without a cache or
// with opt.reuse_tol = 0. With both, the support reuse of collide_unfiltered (its limits,
// face test included): while the grain has turned so little relative to the plane that the
// Taylor expansion at the cached evaluation is off by at most half of reuse_tol x the last
// depth, the point comes from it, and it is kept only if that bound is also within
// reuse_tol x the depth it gives; otherwise (and for every answer that is not an overlap)
// the evaluation is exact and cached. *reused: which.
Vec3 plane_contact_point(const PosedShape& a, const Vec3& point, const Vec3& n, const Options& opt, PlaneCache* cache,
                         double* depth, bool* reused = nullptr);

// Particle against the triangle (v0, v1, v2), two-sided: the side is the one holding the
// particle's mass centre. Face, edge and vertex contacts. warm_normal as in collide().
// bound_a: as in collide() (nullptr: computed). Prefilter: the triangle's nearest point to
// the mass centre beyond the exact bounding radius.
Result collide_triangle(const PosedShape& a, const Vec3& v0, const Vec3& v1, const Vec3& v2,
                        const Options& opt = {}, Vec3* warm_normal = nullptr, const Bound* bound_a = nullptr);

// The bounding prefilter of collide() alone: true when it proves the pair apart (then *out,
// if given, is the Method::None result collide() returns). No support call; what the bench
// measures.
bool prefilter_rejects(const PosedShape& a, const PosedShape& b, const Bound& bound_a, const Bound& bound_b,
                       Result* out = nullptr);

// The former O(1) prefilter radius, kept for comparison (bench, tests): a ball about the
// mass centre that contains the shape, larger than the exact one (largest radius +
// |mass centre| for e1, e2 >= 1, else the octant box's farthest corner). No longer the
// prefilter's: the solvers' length scale (Bound::length_scale).
double cheap_bounding_radius(const PolySuperellipsoid& shape, const Vec3& mass_centre);
inline double cheap_bounding_radius(const PosedShape& a) { return cheap_bounding_radius(*a.shape, a.mass_centre); }

// Rare events, counted process-wide (relaxed atomics: cheap, never on the common path).
struct Counters {
  std::atomic<long> not_converged{0};   // results with Status::NotConverged
  std::atomic<long> gjk_fallbacks{0};   // hybrid: LM slow or suspect -> GJK
  std::atomic<long> erosion_grown{0};   // GJK: eroded cores still overlapped, erosion grown
  std::atomic<long> lm_restarts{0};     // LM restarted from the centre-joining direction
  std::atomic<long> second_starts{0};   // a second start looking for a shallower solution
  std::atomic<long> reuse_resolves{0};  // support reuse: pairs solved again exactly (bound too large, or separated)
};
Counters& counters();
void reset_counters();

// The pair as one JSON line in the `grains contact --pairs` input format (replayable).
std::string pair_json(const PosedShape& a, const PosedShape& b);
// Non-convergence is logged once per process (to stderr, with pair_json) unless disabled.
void set_log_nonconvergence(bool on);

}  // namespace grains::contact
