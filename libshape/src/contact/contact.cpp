#include "grains/contact/contact.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "detail.h"
#include "grains/shape/bounds.h"

namespace grains::contact {

const char* to_string(Method m) {
  switch (m) {
    case Method::None: return "none";
    case Method::SphereSphere: return "sphere-sphere";
    case Method::SphereWall: return "sphere-wall";
    case Method::Wall: return "wall";
    case Method::Facet: return "facet";
    case Method::LM: return "lm";
    case Method::GJK: return "gjk";
    case Method::EPA: return "epa";
  }
  return "unknown";
}

const char* to_string(Status s) {
  switch (s) {
    case Status::Converged: return "converged";
    case Status::Separated: return "separated";
    case Status::NotConverged: return "not-converged";
  }
  return "unknown";
}

const char* to_string(Feature f) {
  switch (f) {
    case Feature::None: return "none";
    case Feature::Face: return "face";
    case Feature::Edge: return "edge";
    case Feature::Vertex: return "vertex";
  }
  return "unknown";
}

bool Options::is_valid(std::string* why) const {
  auto bad = [&](const char* name, double v, const char* need) {
    if (why) *why = std::string(name) + " = " + std::to_string(v) + " " + need;
    return false;
  };
  if (!(eps_l > 0 && eps_l < 1)) return bad("eps_l", eps_l, "must lie in (0, 1)");
  if (!(eps_m > 0 && eps_m < 1)) return bad("eps_m", eps_m, "must lie in (0, 1) rad");
  if (!(eps_c > 0 && eps_c < 1)) return bad("eps_c", eps_c, "must lie in (0, 1)");
  if (!(eps_t >= 0 && eps_t < 1)) return bad("eps_t", eps_t, "must lie in [0, 1)");
  if (!(reuse_tol >= 0 && reuse_tol < 1)) return bad("reuse_tol", reuse_tol, "must lie in [0, 1) (a fraction of the depth)");
  if (max_iterations < 1 || max_iterations > 10000) return bad("max_iterations", max_iterations, "must lie in [1, 10000]");
  if (max_gjk_iterations < 4 || max_gjk_iterations > 10000)
    return bad("max_gjk_iterations", max_gjk_iterations, "must lie in [4, 10000]");
  return true;
}

Counters& counters() {
  static Counters c;
  return c;
}
void reset_counters() {
  auto& c = counters();
  c.not_converged = 0, c.gjk_fallbacks = 0, c.erosion_grown = 0, c.lm_restarts = 0, c.second_starts = 0;
  c.reuse_resolves = 0;
}

namespace {

std::atomic<bool> g_log_on{true};
std::atomic<bool> g_logged{false};

void append_posed(std::string* out, const PosedShape& p) {
  const auto& r = p.shape->radii();
  const Quat q(p.rotation);
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "{\"shape\": {\"r\": [%.17g, %.17g, %.17g, %.17g, %.17g, %.17g], \"eps\": [%.17g, %.17g]}, "
                "\"position\": [%.17g, %.17g, %.17g], \"orientation\": [%.17g, %.17g, %.17g, %.17g]}",
                r[0], r[1], r[2], r[3], r[4], r[5], p.shape->e1(), p.shape->e2(), p.position.x(), p.position.y(),
                p.position.z(), q.w(), q.x(), q.y(), q.z());
  *out += buf;
}

}  // namespace

std::string pair_json(const PosedShape& a, const PosedShape& b) {
  std::string s = "{\"a\": ";
  append_posed(&s, a);
  s += ", \"b\": ";
  append_posed(&s, b);
  s += "}";
  return s;
}

void set_log_nonconvergence(bool on) { g_log_on = on; }

namespace detail {
// Counts a non-convergence; true for the one call per process that should log it (the
// replay line is built only then: the common path allocates nothing).
bool count_not_converged() {
  counters().not_converged.fetch_add(1, std::memory_order_relaxed);
  return g_log_on.load(std::memory_order_relaxed) && !g_logged.exchange(true);
}
void log_not_converged(const char* what, const std::string& replay) {
  std::fprintf(stderr,
               "grains contact: %s did not converge (logged once; all are counted in "
               "contact::counters()); replay with `grains contact --pairs`:\n%s\n",
               what, replay.c_str());
}
}  // namespace detail

double cheap_bounding_radius(const PolySuperellipsoid& s, const Vec3& xc) {
  const auto& r = s.radii();
  if (s.kind() == ShapeKind::Sphere) return r[0] + xc.norm();
  // e1, e2 >= 1: the shape lies inside its octant ellipsoids, every point within the largest
  // radius of the centre. Otherwise: the farthest corner of the octant box from the mass centre.
  if (s.e1() >= 1 && s.e2() >= 1) return s.max_radius() + xc.norm();
  const double dx = std::max(r[RxPos] - xc.x(), r[RxNeg] + xc.x());
  const double dy = std::max(r[RyPos] - xc.y(), r[RyNeg] + xc.y());
  const double dz = std::max(r[RzPos] - xc.z(), r[RzNeg] + xc.z());
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

namespace {

using detail::Solution;

Result from_solution(const Solution& s, const Vec3& origin, Method m, int calls) {
  Result r;
  r.status = s.status;
  r.depth = s.h;
  r.touching = s.status != Status::Separated && s.h >= 0;
  r.normal = s.c;
  r.point_a = origin + s.pa;
  r.point_b = origin + s.pb;
  r.iterations = s.iterations;
  r.support_calls = calls;
  r.method = m;
  return r;
}

Result sphere_sphere(const PosedShape& a, const PosedShape& b) {
  // Geometric centres relative to A's mass centre.
  const Vec3 ga = -(a.rotation * a.mass_centre);
  const Vec3 gb = (b.position - a.position) - b.rotation * b.mass_centre;
  const double ra = a.shape->radius(RxPos), rb = b.shape->radius(RxPos);
  const Vec3 d = gb - ga;
  const double dist = d.norm();
  Result r;
  r.method = Method::SphereSphere;
  r.normal = dist > 0 ? Vec3(d / dist) : Vec3::UnitZ();  // coincident centres: any axis is exact
  r.depth = ra + rb - dist;
  r.touching = r.depth >= 0;
  r.status = r.touching ? Status::Converged : Status::Separated;
  r.point_a = a.position + ga + ra * r.normal;
  r.point_b = a.position + gb - rb * r.normal;
  return r;
}

}  // namespace

Bound bound(const PolySuperellipsoid& shape, const Vec3& mass_centre) {
  Bound b;
  b.radius = bounding_radius(shape, mass_centre);
  const Aabb box = aabb(shape, Mat3::Identity(), mass_centre);
  b.box_centre = 0.5 * (box.min + box.max);
  // The box is tight to the rounding of six support points; 1e-12 of the radius covers that
  // and the rounding of the separating-axis test, so a touching pair (depth 0) is kept.
  b.box_half = (0.5 * (box.max - box.min)).array() + 1e-12 * b.radius;
  b.length_scale = cheap_bounding_radius(shape, mass_centre);
  return b;
}

bool prefilter_rejects(const PosedShape& a, const PosedShape& b, const Bound& ba, const Bound& bb, Result* out) {
  // Relative to A's mass centre, like everything else here (poses far from the origin).
  const Vec3 rel = b.position - a.position;
  const double dist = rel.norm();
  if (dist > ba.radius + bb.radius) {
    if (out) {
      *out = Result{};
      out->depth = -(dist - (ba.radius + bb.radius));
      out->normal = rel / dist;
      out->point_a = a.position + ba.radius * out->normal;
      out->point_b = b.position - bb.radius * out->normal;
    }
    return true;
  }
  // Oriented boxes: A's in A's axes (the columns of RA), B's likewise. Separating-axis test
  // on A's 3 face normals, B's 3 and the 9 edge cross products, done in A's box frame.
  // Exact for two boxes: if the posed boxes are disjoint one of these axes shows it, so this
  // rejects at least every pair whose box-derived world AABBs are disjoint. Every axis is
  // evaluated and the widest gap kept: the best lower bound of the distance for the result.
  const Mat3& RA = a.rotation;
  const Mat3& RB = b.rotation;
  const Vec3 t = RA.transpose() * (rel + RB * bb.box_centre - RA * ba.box_centre);  // A's box frame
  const Mat3 R = RA.transpose() * RB;  // column j: B's axis j in A's frame
  const Mat3 absR = R.cwiseAbs();
  const Vec3& ha = ba.box_half;
  const Vec3& hb = bb.box_half;
  double gap = -std::numeric_limits<double>::infinity();
  Vec3 axis = Vec3::UnitX();  // unit, A's frame
  for (int i = 0; i < 3; ++i) {
    const double g = std::abs(t[i]) - ha[i] - hb.dot(absR.row(i).transpose());
    if (g > gap) gap = g, axis = Vec3::Unit(i);
  }
  for (int j = 0; j < 3; ++j) {
    const double g = std::abs(R.col(j).dot(t)) - ha.dot(absR.col(j)) - hb[j];
    if (g > gap) gap = g, axis = R.col(j);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const Vec3 L = Vec3::Unit(i).cross(R.col(j));
      const double len = L.norm();
      // Nearly parallel edges: the axis is ill-defined and the face axes cover the case;
      // skipping an axis can only keep a pair, never reject one wrongly.
      if (len < 1e-6) continue;
      const double g = (std::abs(L.dot(t)) - ha.dot(L.cwiseAbs()) - hb.dot((R.transpose() * L).cwiseAbs())) / len;
      if (g > gap) gap = g, axis = L / len;
    }
  if (!(gap > 0)) return false;
  if (out) {
    const Vec3 n = axis.dot(t) >= 0 ? axis : Vec3(-axis);  // A's frame, towards B
    const Vec3 nb = R.transpose() * n;                      // B's frame
    const Vec3 ext_a = ha.cwiseProduct(n.cwiseSign());      // A's box corner furthest along n
    const Vec3 ext_b = hb.cwiseProduct(nb.cwiseSign());     // B's box corner furthest along n
    *out = Result{};
    out->depth = -gap;
    out->normal = RA * n;
    out->point_a = a.position + RA * (ba.box_centre + ext_a);
    out->point_b = b.position + RB * (bb.box_centre - ext_b);
  }
  return true;
}

Result collide(const PosedShape& a, const PosedShape& b, const Options& opt, Vec3* warm_normal,
               const Bound* bound_a, const Bound* bound_b) {
  {
    const Bound ba = bound_a ? *bound_a : bound(a);
    const Bound bb = bound_b ? *bound_b : bound(b);
    Result pre;
    if (prefilter_rejects(a, b, ba, bb, &pre)) return pre;
  }
  return collide_unfiltered(a, b, opt, warm_normal, nullptr, bound_a, bound_b);
}

namespace {

// The pair's solve (hybrid, LM or GJK per Options).
template <class Map>
Solution solve_pair(Map& map, const PosedShape& a, const PosedShape& b, const Options& opt, bool warm,
                    const Vec3& c0, const Vec3& centre_dir, bool coincident, double scale, Method* method_out,
                    int* grown_out) {
  int grown = 0;
  Solution s;
  Method method = Method::LM;

  switch (opt.algorithm) {
    case Options::Algorithm::LM:
      s = detail::lm_solve(map, c0, opt, opt.max_iterations, scale);
      if (s.status == Status::NotConverged && warm) {
        counters().lm_restarts.fetch_add(1, std::memory_order_relaxed);
        const Solution s2 = detail::lm_solve(map, centre_dir, opt, opt.max_iterations, scale);
        const int it = s.iterations;
        s = s2;
        s.iterations += it;
      }
      break;
    case Options::Algorithm::GJK: {
      method = Method::GJK;
      Vec3 pa, pb;
      const Vec3 S = map.eval(c0, &pa, &pb);
      const double h0 = c0.dot(S);
      if (h0 < 0) {
        s.status = Status::Separated, s.c = c0, s.pa = pa, s.pb = pb, s.h = h0;
      } else {
        s = detail::gjk_solve(map, c0, h0, opt, scale, &grown);
      }
      break;
    }
    case Options::Algorithm::Hybrid: {
      s = detail::lm_solve(map, c0, opt, opt.max_iterations, scale);
      if (s.status == Status::Separated) break;
      if (s.status == Status::NotConverged) {
        // Slow LM (flat faces, where the support point races across a face as c turns):
        // GJK on the eroded shapes from the best direction seen (seed section 5.3.2).
        counters().gjk_fallbacks.fetch_add(1, std::memory_order_relaxed);
        const Solution g = detail::gjk_solve(map, s.best_c, s.best_h, opt, scale, &grown);
        const int it = s.iterations;
        if (g.status != Status::NotConverged || g.h < s.h) s = g, method = Method::GJK;
        s.iterations += it;
        if (s.status != Status::Converged) break;
        // GJK's normal is good to its distance gap (about sqrt(eps_c) in angle); from there
        // LM usually converges in a few steps and sharpens the contact point, which on a
        // flattish face moves a lot with the normal. Kept only if not deeper.
        const Solution p = detail::lm_solve(map, s.c, opt, opt.max_iterations, scale);
        s.iterations += p.iterations;
        if (p.status == Status::Converged && p.h <= s.h + 1e-12 * scale) {
          const int it2 = s.iterations;
          s = p;
          s.iterations = it2;
        }
      }
      // The shallowest common normal. LM finds a local minimum of the depth; near a sharp
      // ridge of C (sharp shapes: e -> 2), in deep overlaps and with coincident centres others
      // lie close by. Then start again from directions around it and keep the shallowest
      // (a warm start that stayed put is the previous step's answer: no second start).
      // A cold start on pointed shapes (Options::cold_multistart) does so always, with the
      // shapes' axes among the starts: the origin near a corner of C gives one local minimum
      // per face through the corner, and from the centre direction LM fell into a deeper one
      // (some with no small curvature to flag them; tests/contact/test_contact_hard.cpp,
      // ShallowOverlapsOfPointedShapes; bench/contact_pointed.cpp). A DEM contact is warm
      // from its first touch and tracks the right minimum (bench/contact_pointed.cpp walks
      // warm approaches from a gap to deep overlaps): no cost there.
      const double rmin = std::min(a.shape->mean_radius(), b.shape->mean_radius());
      const bool sharp = s.curvature < 0.05 * rmin;
      const bool deep = s.h > 0.05 * rmin;
      const bool stayed = warm && (s.c - c0).norm() < 0.05;
      auto pointed = [](const PolySuperellipsoid& sh) { return std::max(sh.e1(), sh.e2()) > 1.4; };
      const bool cold_pointed = opt.cold_multistart && !warm && (pointed(*a.shape) || pointed(*b.shape));
      if ((sharp || deep || coincident || cold_pointed) && !stayed) {
        counters().second_starts.fetch_add(1, std::memory_order_relaxed);
        Vec3 extra[13];
        int n = 0;
        if (!coincident && (warm || c0 != centre_dir)) extra[n++] = centre_dir;
        if (deep || coincident || cold_pointed)
          for (int k = 0; k < 3; ++k) {
            extra[n++] = a.rotation.col(k), extra[n++] = -a.rotation.col(k);
            extra[n++] = b.rotation.col(k), extra[n++] = -b.rotation.col(k);
          }
        const Status before = s.status;
        const double h_before = s.h;
        detail::second_starts(map, &s, opt, scale, extra, n);
        if (s.status != before || s.h < h_before) method = Method::LM;
      }
      break;
    }
  }
  *grown_out += grown;
  *method_out = method;
  return s;
}

// Shapes whose support has powers (the others cost less than the reuse's bookkeeping).
bool powered(const PolySuperellipsoid& sh) {
  return sh.kind() != ShapeKind::Sphere && sh.kind() != ShapeKind::Ellipsoid && sh.kind() != ShapeKind::PolyEllipsoid;
}

}  // namespace

Result collide_unfiltered(const PosedShape& a, const PosedShape& b, const Options& opt, Vec3* warm_normal,
                          SupportCache* cache, const Bound* bound_a, const Bound* bound_b) {
  const Vec3 rel = b.position - a.position;
  const double dist = rel.norm();
  // A length scale for the solvers' tolerances, not a bound: the O(1) radii, as before the
  // prefilter became exact, so the detection's numerics did not change with it.
  auto length_scale = [](const PosedShape& p, const Bound* bd) {
    return bd && bd->length_scale > 0 ? bd->length_scale : cheap_bounding_radius(p);
  };
  const double scale = length_scale(a, bound_a) + length_scale(b, bound_b);
  if (a.shape->kind() == ShapeKind::Sphere && b.shape->kind() == ShapeKind::Sphere) {
    Result r = sphere_sphere(a, b);
    if (warm_normal) *warm_normal = r.normal;
    return r;
  }

  const bool warm = warm_normal && warm_normal->allFinite() && warm_normal->squaredNorm() > 0.25;
  const bool coincident = !(dist > 1e-12 * scale);
  const Vec3 centre_dir = coincident ? Vec3(a.rotation.col(2)) : Vec3(rel / dist);
  const Vec3 c0 = warm ? Vec3(warm_normal->normalized()) : centre_dir;
  int grown = 0;
  Method method = Method::LM;
  detail::PairMap map{{LocalSupport(a, a.position)}, {LocalSupport(b, a.position)}};
  const bool reuse = cache && opt.reuse_tol > 0 && (powered(*a.shape) || powered(*b.shape));
  if (reuse) {
    if (powered(*a.shape)) map.A.side = &cache->a;
    if (powered(*b.shape)) map.B.side = &cache->b;
    // Windows from the last depth: each side's bound err_coef x rho^2 at most half of
    // reuse_tol x depth. A new contact (depth 0) gets none.
    const double allow = 0.5 * opt.reuse_tol * std::max(cache->depth, 0.0);
    map.A.limits = detail::reuse_window(*a.shape, allow, detail::face_point_tol(*a.shape, opt));
    map.B.limits = detail::reuse_window(*b.shape, allow, detail::face_point_tol(*b.shape, opt));
  }
  Solution s = solve_pair(map, a, b, opt, warm, c0, centre_dir, coincident, scale, &method, &grown);
  int calls = map.calls, reused = map.reused;
  if (reuse) {
    // The bound holds against the depth found, and separated answers are exact (a proven
    // gap): otherwise solve again with every evaluation exact (which refreshes the cache).
    const bool exact_needed = map.reused > 0 && (s.status == Status::Separated || !(s.h >= 0) ||
                                                 map.max_err > opt.reuse_tol * s.h);
    if (exact_needed) {
      counters().reuse_resolves.fetch_add(1, std::memory_order_relaxed);
      map.A.limits = map.B.limits = detail::ReuseWindow{};
      map.calls = map.reused = 0;
      map.max_err = 0;
      s = solve_pair(map, a, b, opt, warm, c0, centre_dir, coincident, scale, &method, &grown);
      calls += map.calls;
      reused = 0;
    }
    cache->depth = s.status != Status::Separated && s.h > 0 ? s.h : 0.0;
  }
  if (grown) counters().erosion_grown.fetch_add(grown, std::memory_order_relaxed);
  if (s.status == Status::NotConverged && detail::count_not_converged())
    detail::log_not_converged("particle-particle contact", pair_json(a, b));
  if (warm_normal) *warm_normal = s.c;
  Result r = from_solution(s, a.position, method, calls);
  r.reused = reused;
  return r;
}

Vec3 plane_contact_point(const PosedShape& a, const Vec3& point, const Vec3& n, const Options& opt, PlaneCache* cache,
                         double* depth, bool* reused) {
  const PolySuperellipsoid& s = *a.shape;
  const Vec3 c = a.rotation.transpose() * (-n);  // shape frame
  if (reused) *reused = false;
  if (!cache || !(opt.reuse_tol > 0) || !powered(s)) {
    const Vec3 pa = a.position + a.rotation * (s.support(c) - a.mass_centre);
    *depth = (point - pa).dot(n);
    return pa;
  }
  const double len2 = c.squaredNorm();
  const Vec3 u = len2 > 0 ? Vec3(c / std::sqrt(len2)) : Vec3(Vec3::UnitZ());
  // The limits as for a pair's side: the bound at most half of reuse_tol x the last depth.
  const double reuse_tol = opt.reuse_tol;
  const detail::ReuseWindow w =
      detail::reuse_window(s, 0.5 * reuse_tol * std::max(cache->depth, 0.0), detail::face_point_tol(s, opt));
  Vec3 x;
  double err;
  if (detail::taylor_support(cache->side, u, w, &x, &err)) {
    const Vec3 pa = a.position + a.rotation * (x - a.mass_centre);
    const double d = (point - pa).dot(n);
    if (d > 0 && err <= reuse_tol * d) {
      cache->depth = d;
      *depth = d;
      if (reused) *reused = true;
      return pa;
    }
  }
  Mat3 J;
  support_with_jacobian(s, u, &x, &J);
  cache->side.u = u, cache->side.x = x, cache->side.J = J;
  const Vec3 pa = a.position + a.rotation * (x - a.mass_centre);
  *depth = (point - pa).dot(n);
  cache->depth = *depth > 0 ? *depth : 0.0;
  return pa;
}

double support_overlap(const PosedShape& a, const PosedShape& b, const Vec3& c) {
  return c.dot(a.support_local(c) - ((b.position - a.position) + b.support_local(-c)));
}

Result collide_plane(const PosedShape& a, const Vec3& point, const Vec3& n_in) {
  const Vec3 n = n_in.normalized();
  const Vec3 c = -n;
  Result r;
  Vec3 pa_rel;
  if (a.shape->kind() == ShapeKind::Sphere) {
    pa_rel = -(a.rotation * a.mass_centre) + a.shape->radius(RxPos) * c;
    r.method = Method::SphereWall;
  } else {
    pa_rel = a.support_local(c);  // seed eq. 24
    r.method = Method::Wall;
    r.support_calls = 1;
  }
  const double height = (a.position - point).dot(n) + pa_rel.dot(n);
  r.depth = -height;
  r.touching = r.depth >= 0;
  r.status = r.touching ? Status::Converged : Status::Separated;
  r.normal = c;
  r.point_a = a.position + pa_rel;
  r.point_b = r.point_a + r.depth * n;  // the projection onto the wall
  r.feature = Feature::Face;
  return r;
}

}  // namespace grains::contact
