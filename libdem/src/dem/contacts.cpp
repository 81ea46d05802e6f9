// Contact kernels: particle-particle pairs from the neighbour list (analytic for two
// spheres, contact::collide with the pair's cached normal otherwise) and particle-plane
// contacts (one support call, seed eq. 24), with the contact law of seed eq. 23:
//   Fn = kn d (linear) or 4/3 E* sqrt(R*) d^1.5 (Hertz), optional viscous damping;
//   Ft incremental: the previous spring rotated into the new contact plane, minus
//   kt * (relative tangential displacement this step), capped by mu |Fn|;
//   optional rolling resistance, a torque mu_r R* |Fn| against the relative rolling.
// Forces are stored per contact; reduce() sums them per particle in a fixed order.
#include <algorithm>
#include <cmath>

#include "dem/balance.h"
#include "dem/wall_law.h"
#include "grains/dem/world.h"

namespace grains::dem {

namespace {
struct LawOut {
  Vec3 force;  // on the second body ("B"), A -> B normal
  double fn;
  double kn;   // normal stiffness used (tangent stiffness for Hertz)
};

// n: unit A -> B. vrel: velocity of B's contact point minus A's. spring: tangential force
// on B (updated in place), or null without friction.
[[gnu::always_inline]] inline LawOut apply_law(const PairParams& pp, bool hertz, bool tdamp, double rstar, double mstar, double depth,
                        const Vec3& n, const Vec3& vrel, double dt, Vec3* spring) {
  double kn = pp.kn, kt = pp.kt, fn;
  if (hertz) {
    const double a = std::sqrt(rstar * depth);
    kn = 2 * pp.e_star * a;
    kt = 8 * pp.g_star * a;
    fn = (4.0 / 3.0) * pp.e_star * a * depth;
  } else {
    fn = kn * depth;
  }
  const double vn = n.dot(vrel);
  double c = 0;
  if (pp.damping_ratio > 0) {
    c = 2 * pp.damping_ratio * std::sqrt(mstar * kn);
    fn -= c * vn;  // vn < 0: approaching, more repulsion
  }
  fn = std::max(fn, 0.0);  // no attraction
  Vec3 F = fn * n;
  if (spring && pp.friction > 0) {
    Vec3 s = *spring;
    // Rotate the previous spring into the new contact plane, keeping its magnitude. In
    // squared norms: one square root instead of two (this law is the settled step's
    // critical path, a chain of square roots and divisions).
    const double s0sq = s.squaredNorm();
    if (s0sq > 0) {
      s -= n * n.dot(s);
      const double s1sq = s.squaredNorm();
      if (s1sq > 0) s *= std::sqrt(s0sq / s1sq);
    }
    const Vec3 vt = vrel - vn * n;
    s -= (kt * dt) * vt;
    const double cap = pp.friction * fn, snsq = s.squaredNorm();
    const bool sliding = snsq > cap * cap;  // the norm is needed only to cap
    if (sliding) s *= cap / std::sqrt(snsq);
    *spring = s;
    F += s;
    if (tdamp && c > 0 && !sliding) {
      Vec3 d = -(c * std::sqrt(kt / kn)) * vt;
      const double room = cap - s.norm(), dn = d.norm();
      if (dn > room) d *= dn > 0 ? room / dn : 0.0;
      F += d;
    }
  }
  return {F, fn, kn};
}

inline double reduced(double a, double b) { return a * b / (a + b); }

// A carried contact's next stretch from what the carry was off by at the end of the last
// one (the normal's angle, the depth's relative error): cut to a quarter beyond tol, doubled
// within a quarter of it, kept in between (the band keeps a pair from flipping each check).
inline std::int32_t next_stretch(std::int32_t stretch, double angle, double derr, double tol, std::int32_t max) {
  if (!(angle <= tol && derr <= tol)) return std::max<std::int32_t>(1, stretch / 4);  // NaN: cut
  if (angle <= 0.25 * tol && derr <= 0.25 * tol) return std::min<std::int32_t>(2 * stretch, max);
  return stretch;
}
}  // namespace

void World::contact_phase() {
  const std::ptrdiff_t np = static_cast<std::ptrdiff_t>(pairs_.size());
  const bool fric = !pairs_.spring.empty();
  const bool hertz = law.normal == NormalModel::Hertz;
  const bool tdamp = law.tangential_damping;
  const bool rolling = materials.any_rolling;
  const double dt = opt.dt;
  const bool track_gaps = !all_spheres_;
  const std::uint32_t own = static_cast<std::uint32_t>(owned());  // sphere-only worlds never set a gap
  long long calls = 0, supp = 0, touching = 0, reused = 0, carried = 0, checks = 0, over = 0, apart = 0;
  double max_angle = carry.max_angle, max_depth_error = carry.max_depth_error;
  double max_depth_abs_error = carry.max_depth_abs_error, depth_sum = 0;
  const bool carry_on = !pairs_.carry.empty();
  const int carry_max = opt.carry_steps;
  const double carry_tol = opt.carry_tol;
  const bool parallel = np > par_min_pairs() && omp_get_max_threads() > 1;
  // A touching pair's cost: pair_cost (balance.h). With the carry on, a touching pair is
  // solved once per stretch and carried between: callgrind of the settled poly packing gives a carried
  // step (the contact law with the carried points) ~25 apart pairs and a solve ~110 more,
  // so over the next steps it costs 25 + 110 / stretch a step.
  // The split is made at each neighbour rebuild and every kResplitSteps steps, not every
  // step: no result depends on it (each pair is computed on its own; the counters are sums
  // and maxima), the pairs' costs change slowly, and making it was a serial pass over the
  // pairs per step (3 % of the master thread's instructions in a two-thread carried step).
  constexpr int kResplitSteps = 8;
  if (parallel) ++split_age_;  // steps since the split was made
  if (parallel && (split_rebuilds_ != stats.rebuilds || split_age_ >= kResplitSteps ||
                   pair_bounds_.size() != static_cast<std::size_t>(omp_get_max_threads()) + 1 ||
                   pair_bounds_.back() != np)) {
    if (carry_on)
      split_by_cost(np, [&](std::ptrdiff_t k) { return pairs_.touching[k] ? 25.0 + 110.0 / pairs_.carry[k].stretch : 1.0; },
                    &pair_bounds_);
    else
      split_by_cost(np, [&](std::ptrdiff_t k) { return pair_cost(pairs_.touching[k], all_spheres_); }, &pair_bounds_);
    split_rebuilds_ = stats.rebuilds;
    split_age_ = 0;
  }
#pragma omp parallel reduction(+ : calls, supp, touching, reused, carried, checks, over, apart, depth_sum) \
    reduction(max : max_angle, max_depth_error, max_depth_abs_error) if (parallel)
  {
  std::ptrdiff_t k_begin = 0, k_end = np;
  if (parallel) thread_range(pair_bounds_, np, omp_get_thread_num(), omp_get_num_threads(), &k_begin, &k_end);
  for (std::ptrdiff_t k = k_begin; k < k_end; ++k) {
    const std::uint32_t i = pairs_.i[k], j = pairs_.j[k];
    // A pair with grains on two ranks is computed on both: the counters count it on its
    // grain i's rank only, so that they add up over the ranks.
    const long long mine = i < own ? 1 : 0;
    const Vec3 d = p.x[j] - p.x[i];
    const double rr = p.radius[i] + p.radius[j];
    const double dist2 = d.squaredNorm();
    auto clear = [&] {
      pairs_.touching[k] = 0;
      pairs_.force[k].setZero();
      pairs_.torque_i[k].setZero();
      pairs_.torque_j[k].setZero();
      pairs_.fn[k] = 0;
      pairs_.depth[k] = 0;
      if (fric) pairs_.spring[k].setZero();
      if (!pairs_.cache.empty()) pairs_.cache[k].depth = 0;  // a new touch starts with no reuse window
    };
    if (dist2 >= rr * rr) {
      if (pairs_.touching[k]) clear();
      if (track_gaps) pairs_.gap[k] = 0;  // the motion is not tracked while the bounding spheres are apart
      continue;
    }
    // The shape entries are read only where needed (the exact solve, Hertz): p.sphere is the
    // particles' own column (a shape entry per grain of a random packing misses the cache).
    const ShapeEntry& A = shapes_[p.shape[i]];
    const ShapeEntry& B = shapes_[p.shape[j]];
    Vec3 n, cp;
    double depth;
    if (p.sphere[i] && p.sphere[j]) {
      const double dist = std::sqrt(dist2);
      n = dist > 0 ? Vec3(d / dist) : Vec3(Vec3::UnitZ());
      depth = rr - dist;
      cp = p.x[i] + (p.radius[i] - 0.5 * depth) * n;
    } else {
      // A pair proven apart by more than both grains have moved since cannot touch: in a
      // settled packing about half the neighbour pairs, each of which cost a support call
      // (or the prefilter) every step.
      double& gap = pairs_.gap[k];
      if (gap > 0) {
        gap -= p.motion[i] + p.motion[j];
        if (gap > 0) continue;
        gap = 0;
      }
      // A carried contact (WorldOptions::carry_steps): the last exact normal, the depth and
      // point from the last exact surface points moved with the grains. A carried depth
      // that is no overlap is not trusted: the pair is solved.
      double carried_depth = -1;
      bool carried_now = false;
      if (carry_on && pairs_.touching[k]) {
        CarriedContact& cc = pairs_.carry[k];
        const Vec3 pa = p.x[i] + p.rot[i] * cc.a, pb = p.x[j] + p.rot[j] * cc.b;
        carried_depth = pairs_.normal[k].dot(pa - pb);
        if (cc.left > 0 && carried_depth > 0) {
          --cc.left;
          carried += mine;
          n = pairs_.normal[k];
          depth = carried_depth;
          cp = 0.5 * (pa + pb);
          carried_now = true;
        } else if (cc.left > 0) {
          apart += mine;  // the carried overlap vanished mid-stretch: solved now, carried again from 1 step
          cc.stretch = 1;
        }
      }
      if (!carried_now) {
        const Vec3 carried_normal = pairs_.normal[k];
        Vec3 warm = pairs_.normal[k];
        contact::SupportCache* cache = pairs_.cache.empty() ? nullptr : &pairs_.cache[k];
        const contact::Result res =
            pairs_.touching[k] ? contact::collide_unfiltered(posed(i), posed(j), opt.detector, &warm, cache, &A.bound, &B.bound)
                              : contact::collide(posed(i), posed(j), opt.detector, &warm, &A.bound, &B.bound);
        calls += mine;
        supp += mine * res.support_calls;
        reused += mine * res.reused;
        pairs_.normal[k] = warm;
        if (!res.touching || !(res.depth > 0)) {
          if (carry_on && carried_depth > 0) apart += mine;  // the carry said overlap, the solve says apart
          if (pairs_.touching[k]) clear();
          // Separated results carry minus a lower bound of the distance (prefilter: bounding
          // spheres or box axes; solver: a separating axis' gap); a relative 1e-9 is left
          // for the rounding in it.
          if (!res.touching && res.depth < 0) gap = -res.depth * (1 - 1e-9);
          continue;
        }
        n = res.normal;
        depth = res.depth;
        cp = 0.5 * (res.point_a + res.point_b);
        if (carry_on) {
          // What the carry from the last solve is off by at this one (the end of its stretch,
          // where the grains have moved furthest), and from that the next stretch's length. At
          // a stretch of 1 nothing was carried (the error is what a carry would have made); a
          // pair that has just touched starts there (the approach turns its normal fastest).
          CarriedContact& cc = pairs_.carry[k];
          if (carried_depth > 0) {
            const double angle = std::acos(std::min(1.0, carried_normal.dot(n)));
            const double dabs = std::abs(carried_depth - depth), derr = dabs / depth;
            if (cc.stretch > 1) {  // a carried stretch ends here: what the carry cost
              checks += mine;
              over += mine * !(angle <= carry_tol && derr <= carry_tol);
              max_angle = std::max(max_angle, angle);
              max_depth_error = std::max(max_depth_error, derr);
              max_depth_abs_error = std::max(max_depth_abs_error, dabs);
              depth_sum += mine ? depth : 0.0;
            }
            cc.stretch = next_stretch(cc.stretch, angle, derr, carry_tol, carry_max);
          } else {
            cc.stretch = 1;
          }
          cc.a = p.rot[i].transpose() * (res.point_a - p.x[i]);
          cc.b = p.rot[j].transpose() * (res.point_b - p.x[j]);
          cc.left = cc.stretch - 1;
        }
      }
    }
    touching += mine;
    const PairParams& pp = materials.pair(p.material[i], p.material[j]);
    const Vec3 ri = cp - p.x[i], rj = cp - p.x[j];
    const Vec3 vrel = (p.v[j] + p.omega[j].cross(rj)) - (p.v[i] + p.omega[i].cross(ri));
    const double rstar = hertz ? reduced(A.equivalent_radius(), B.equivalent_radius()) : 0.0;
    const double mstar = p.inv_mass[i] == 0 ? p.mass[j] : p.inv_mass[j] == 0 ? p.mass[i] : reduced(p.mass[i], p.mass[j]);
    const LawOut out = apply_law(pp, hertz, tdamp, rstar, mstar, depth, n, vrel, dt, fric ? &pairs_.spring[k] : nullptr);
    Vec3 ti = ri.cross(-out.force), tj = rj.cross(out.force);
    if (rolling && pp.rolling > 0) {
      const Vec3 wr = p.omega[i] - p.omega[j];
      const double wn = wr.norm();
      if (wn > 0) {
        const double rs = reduced(p.radius[i], p.radius[j]);
        const Vec3 M = (pp.rolling * rs * out.fn / wn) * wr;
        ti -= M;
        tj += M;
      }
    }
    pairs_.touching[k] = 1;
    pairs_.force[k] = out.force;
    pairs_.torque_i[k] = ti;
    pairs_.torque_j[k] = tj;
    pairs_.point[k] = cp;
    pairs_.depth[k] = depth;
    pairs_.fn[k] = out.fn;
  }
  }
  stats.narrow_calls = calls;
  stats.support_calls = supp;
  stats.reused_supports = reused;
  stats.touching_pairs = touching;
  if (carry_on) {
    carry.carried += carried;
    carry.checks += checks;
    carry.over += over;
    carry.apart += apart;
    carry.max_angle = max_angle;
    carry.max_depth_error = max_depth_error;
    carry.max_depth_abs_error = max_depth_abs_error;
    carry.depth_sum += depth_sum;
  }
}

inline void World::pair_sum(std::ptrdiff_t k) {
  Vec3 f = Vec3::Zero(), t = Vec3::Zero();
  for (std::uint32_t e = off_[k]; e < off_[k + 1]; ++e) {
    const std::uint32_t r = ref_[e], c = r >> 1;
    if (!pairs_.touching[c]) continue;
    if (r & 1u) {
      f += pairs_.force[c];
      t += pairs_.torque_j[c];
    } else {
      f -= pairs_.force[c];
      t += pairs_.torque_i[c];
    }
  }
  p.f[k] = f;
  p.t[k] = t;
}

void World::reduce() {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(owned());
#pragma omp parallel for schedule(static) if (n > par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) pair_sum(k);
}

void World::plane_phase() {
  const std::size_t nw = walls_.size();
  if (nw == 0) {
    reduce();
    return;
  }
  const std::size_t n = p.size();
  const bool fric = !plane_contacts_.spring.empty();
  const bool hertz = law.normal == NormalModel::Hertz;
  const bool tdamp = law.tangential_damping;
  const double dt = opt.dt;
  long long touching = 0;
  // One thread: the per-wall sums are taken in the particle loop itself, in particle order.
  // Several: each thread lists the entries it found touching (its particles are one
  // contiguous ascending range: schedule(static)), and the sums walk the lists in thread
  // order, which is particle order again: the same additions as one thread's (an entry
  // not touching holds exact zeros, which change no sum), bit-identical, and a few hundred
  // entries instead of walls x particles (that serial pass was 3 % of the master thread's
  // instructions in a two-thread carried step). One thread also when only one is allowed
  // (the full triaxial runs: 5000 grains on one core).
  const bool parallel = static_cast<std::ptrdiff_t>(n) > par_min() && omp_get_max_threads() > 1;
  if (parallel) {
    if (wall_touch_.size() < static_cast<std::size_t>(omp_get_max_threads()))
      wall_touch_.resize(static_cast<std::size_t>(omp_get_max_threads()));
    for (auto& list : wall_touch_) list.clear();
  }
  // The particle's pair sum (reduce) first, then its wall contacts: one pass and one fork
  // for both, the same additions in the same order as the two passes were. This rank's
  // grains only (a ghost's contacts are its owner's).
  const std::ptrdiff_t own = static_cast<std::ptrdiff_t>(owned());
#pragma omp parallel for schedule(static) reduction(+ : touching) if (parallel)
  for (std::ptrdiff_t kk = 0; kk < own; ++kk) {
    const std::size_t k = static_cast<std::size_t>(kk);
    pair_sum(kk);
    std::vector<std::uint32_t>* touched = parallel ? &wall_touch_[static_cast<std::size_t>(omp_get_thread_num())] : nullptr;
    for (std::size_t w = 0; w < nw; ++w) {
      const Wall& W = walls_[w];
      if (W.kind != Wall::Kind::Plane) continue;
      const std::size_t idx = w * n + k;
      const Vec3& nw_ = W.normal;
      const double dist = (p.x[k] - W.point).dot(nw_);
      auto clear = [&] {
        if (!plane_contacts_.touching[idx]) return;
        plane_contacts_.touching[idx] = 0;
        plane_contacts_.force[idx].setZero();
        plane_contacts_.fn[idx] = 0;
        plane_contacts_.kn[idx] = 0;
        if (fric) plane_contacts_.spring[idx].setZero();
      };
      if (dist >= p.radius[k]) {
        clear();
        continue;
      }
      const ShapeEntry& A = shapes_[p.shape[k]];
      Vec3 pa;
      double depth;
      if (p.sphere[k]) {
        pa = p.x[k] - p.radius[k] * nw_;
        depth = p.radius[k] - dist;
      } else {
        // One support call (seed eq. 24), reused while the grain barely turns against the
        // wall (a settled grain's wall contact otherwise cost an exact evaluation per step).
        contact::PlaneCache* pc = plane_contacts_.cache.empty() ? nullptr : &plane_contacts_.cache[idx];
        pa = contact::plane_contact_point(posed(k), W.point, nw_, opt.detector, pc, &depth);
      }
      if (!(depth > 0)) {
        clear();
        continue;
      }
      ++touching;
      const Vec3 cp = pa + 0.5 * depth * nw_;
      const PairParams& pp = materials.pair(p.material[k], W.material);
      const Vec3 r = cp - p.x[k];
      // Body B is the particle, A the wall: n = wall normal points A -> B.
      const Vec3 vrel = (p.v[k] + p.omega[k].cross(r)) - W.velocity;
      const double rstar = hertz ? A.equivalent_radius() : 0.0;
      const LawOut out = apply_law(pp, hertz, tdamp, rstar, p.mass[k], depth, nw_, vrel, dt,
                                   fric ? &plane_contacts_.spring[idx] : nullptr);
      p.f[k] += out.force;
      p.t[k] += r.cross(out.force);
      if (pp.rolling > 0) {
        const double wn = p.omega[k].norm();
        if (wn > 0) p.t[k] -= (pp.rolling * p.radius[k] * out.fn / wn) * p.omega[k];
      }
      plane_contacts_.touching[idx] = 1;
      plane_contacts_.force[idx] = out.force;
      plane_contacts_.point[idx] = cp;
      plane_contacts_.fn[idx] = out.fn;
      plane_contacts_.kn[idx] = out.kn;
      if (!parallel) {
        wall_force_sum_[w].add(-out.force);
        wall_stiffness_sum_[w].add(out.kn);
        ++wall_contact_count_[w];
      } else {
        touched->push_back(static_cast<std::uint32_t>(idx));
      }
    }
  }
  stats.wall_contacts = touching;
  if (!parallel) return;
  for (const auto& list : wall_touch_)
    for (const std::uint32_t idx : list) {
      const std::size_t w = idx / n;
      wall_force_sum_[w].add(-plane_contacts_.force[idx]);
      wall_stiffness_sum_[w].add(plane_contacts_.kn[idx]);
      ++wall_contact_count_[w];
    }
}

void World::clear_wall_sums() {
  const std::size_t nw = walls_.size();
  wall_force_sum_.assign(nw, ExactSum3{});
  wall_stiffness_sum_.assign(nw, ExactSum{});
  wall_contact_count_.assign(nw, 0);
}


}  // namespace grains::dem

namespace grains::dem {
// Facet walls (mesh_wall.cpp) use the walls' law: this same apply_law.
WallLawOut wall_law(const PairParams& pp, bool hertz, bool tdamp, double rstar, double mstar, double depth,
                    const Vec3& n, const Vec3& vrel, double dt, Vec3* spring) {
  const LawOut o = apply_law(pp, hertz, tdamp, rstar, mstar, depth, n, vrel, dt, spring);
  return {o.force, o.fn, o.kn};
}
}  // namespace grains::dem
