// World::step and the integrator. The broad phase lives in broad_phase.cpp, the contact
// kernels in contacts.cpp, measurements in measure.cpp.
#include "grains/dem/world.h"
#include "dem/domain.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace grains::dem {

const char* phase_name(unsigned k) {
  static const char* names[] = {"before_step", "force", "damping", "after_step"};
  return k < kPhaseCount ? names[k] : "?";
}

const char* Profile::slot_name(int k) {
  static const char* names[] = {"before_step effects", "half kick 1 + drift", "broad phase",
                                "contacts (narrow + law)", "reduction + walls", "force effects",
                                "damping effects", "half kick 2", "after_step effects"};
  return k >= 0 && k < kSlots ? names[k] : "?";
}

void PhaseLists::build(const std::vector<Effect*>& effects) {
  for (auto& l : list) l.clear();
  for (Effect* e : effects)
    for (Phase ph : {BeforeStep, Force, Damping, AfterStep})
      if (e->phases() & ph) list[phase_index(ph)].push_back(e);
}

namespace {
// Whether a column of optional kind `only` is kept, given what the world uses.
bool wanted(ColumnInfo::Only only, bool spring, bool cache, bool carry) {
  switch (only) {
    case ColumnInfo::Friction: return spring;
    case ColumnInfo::SupportCache: return cache;
    case ColumnInfo::Carry: return carry;
    default: return true;
  }
}
}  // namespace

void PairStore::resize(std::size_t n, bool with_spring, bool with_cache, bool with_carry) {
  for_each_column([&](const ColumnInfo& c, auto& col) {
    if (wanted(c.only, with_spring, with_cache, with_carry))
      col.resize(n, column_fill<typename std::decay_t<decltype(col)>::value_type>());
    else
      col.clear();
  });
}

void PlaneContacts::reset(std::size_t n, bool with_spring, bool with_cache) {
  for_each_column([&](const ColumnInfo& c, auto& col) {
    if (wanted(c.only, with_spring, with_cache, false))
      col.assign(n, column_fill<typename std::decay_t<decltype(col)>::value_type>());
    else
      col.clear();
  });
}

bool WorldOptions::is_valid(std::string* why) const {
  std::ostringstream o;
  if (!(dt > 0) || !std::isfinite(dt)) o << "dt = " << dt << " must be > 0";
  else if (!(skin >= 0) || !std::isfinite(skin)) o << "skin = " << skin << " must be >= 0";
  else if (sort_every < 0) o << "sort_every = " << sort_every << " must be >= 0";
  else if (carry_steps < 1 || carry_steps > 1000) o << "carry_steps = " << carry_steps << " must lie in [1, 1000]";
  else if (!(carry_tol > 0 && carry_tol < 1)) o << "carry_tol = " << carry_tol << " must lie in (0, 1)";
  else if (!detector.is_valid(why)) return false;
  else return true;
  if (why) *why = o.str();
  return false;
}

void World::refresh_mass() {
  // Every step of a radius expansion: parallel like the other per-particle loops.
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
  std::vector<double>& mass = p.mass.mut();
  std::vector<double>& inv_mass = p.inv_mass.mut();
  std::vector<Vec3>& inertia = p.inertia.mut();
  std::vector<double>& radius = p.radius.mut();
#pragma omp parallel for schedule(static) if (n > par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const ShapeEntry& e = shapes_[p.shape[k]];
    const double rho = materials.materials[p.material[k]].density;
    mass[k] = rho * e.volume();
    inv_mass[k] = p.fixed[k] ? 0.0 : 1.0 / mass[k];
    inertia[k] = rho * e.moments_per_density();
    radius[k] = e.bounding_radius();
  }
}

std::uint32_t World::add_shape(const PolySuperellipsoid& s, double scale) {
  const std::uint32_t id = shapes_.add(s);
  shapes_[id].set_scale(scale);
  return id;
}

std::size_t World::add_particle(std::uint32_t shape, std::uint32_t material, const Vec3& pos, const Quat& q) {
  return p.add(shape, material, pos, q);
}

std::size_t World::add_wall(const Wall& w) {
  walls_.push_back(w);
  return walls_.size() - 1;
}

void World::rescale_shapes(double scale) {
  auto& entries = shapes_.entries;
  const std::ptrdiff_t ns = static_cast<std::ptrdiff_t>(entries.size());
#pragma omp parallel for schedule(static) if (ns > par_min())
  for (std::ptrdiff_t k = 0; k < ns; ++k) entries[k].set_scale(scale);
  refresh_mass();
  shapes_rescaled();
}

bool World::wall_friction() const {
  for (const Wall& w : walls_)
    for (std::size_t m = 0; m < materials.materials.size(); ++m) {
      const PairParams& pp = materials.pair(w.material, m);
      if (pp.friction > 0 && (pp.kt > 0 || pp.g_star > 0)) return true;
    }
  return false;
}

namespace {
// A grain's rotation-cache entry (shape frame -> world) from its body rotation matrix and
// its principal axes in the shape frame (p.axes).
inline Mat3 shape_rotation(const Mat3& body, const Mat3& axes) { return body * axes.transpose(); }
}  // namespace

void World::refresh_shape_columns() {
  const std::size_t n = p.size();
  std::vector<std::uint8_t>& sphere = p.sphere.mut();
  std::vector<Mat3>& axes = p.axes.mut();
  sphere.resize(n);
  axes.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const ShapeEntry& e = shapes_[p.shape[k]];
    sphere[k] = e.sphere ? 1 : 0;
    axes[k] = e.principal_to_shape;
  }
}

void World::refresh_rotation_cache() {
  if (all_spheres_) return;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
  std::vector<Mat3>& rot = p.rot.mut();
#pragma omp parallel for schedule(static) if (n > par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k)
    if (!p.sphere[k]) rot[k] = shape_rotation(p.q[k].toRotationMatrix(), p.axes[k]);
}

void World::initialise() {
  if (materials.materials.empty()) throw std::invalid_argument("world has no material");
  for (const Material& m : materials.materials) {
    std::string why;
    if (!m.is_valid(&why)) throw std::invalid_argument(why);
  }
  {
    std::string why;
    if (!opt.is_valid(&why)) throw std::invalid_argument(why);
  }
  materials.build();
  all_spheres_ = shapes_.all_spheres();
  refresh_mass();
  refresh_shape_columns();
  refresh_rotation_cache();
  double rsum = 0;
  for (double r : p.radius) rsum += r;
  skin_ = opt.skin > 0 ? opt.skin : (p.size() ? 0.2 * rsum / p.size() : 0.0);
  plane_contacts_.reset(walls_.size() * p.size(), wall_friction(), uses_support_cache());
  init_mesh_walls();
  pairs_ = PairStore{};
  rebuild_neighbours();
}

namespace {
// One particle's half kick by h (inv_mass != 0). For a grain of unequal moments R (when
// given) receives its orientation matrix (world <- principal), which the drift reuses.
inline void kick_one(Particles& p, std::ptrdiff_t k, double h, Mat3* R) {
  p.v[k] += (h * p.inv_mass[k]) * p.f[k];
  const Vec3& I = p.inertia[k];
  if (I.x() == I.y() && I.y() == I.z()) {
    p.omega[k] += (h / I.x()) * p.t[k];
  } else {
    // dL = T h in the body frame, with the full (principal) inertia.
    const Mat3 Rq = p.q[k].toRotationMatrix();
    p.omega[k] += Rq * (h * (Rq.transpose() * p.t[k]).cwiseQuotient(I));
    if (R) *R = Rq;
  }
}
}  // namespace

void World::kick(double h) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(owned());  // ghosts: their owners' (exchange_ghosts)
#pragma omp parallel for schedule(static) if (n > par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    if (p.inv_mass[k] != 0) kick_one(p, k, h, nullptr);
  }
}

namespace {
// sin x and cos x. DEM steps turn a grain by 1e-3 rad and less: below 1e-2 rad the Taylor
// series (Horner in x^2, inverse factorials as constants) is exact to rounding (the first
// term left out is < 1e-19 relative) and costs a few multiplications instead of a libm call.
inline void small_sin_cos(double x, double* s, double* c) {
  if (std::abs(x) < 1e-2) {
    constexpr double s3 = 1.0 / 6, s5 = 1.0 / 120, s7 = 1.0 / 5040;
    constexpr double c2 = 0.5, c4 = 1.0 / 24, c6 = 1.0 / 720;
    const double x2 = x * x;
    *s = x * (1 - x2 * (s3 - x2 * (s5 - x2 * s7)));
    *c = 1 - x2 * (c2 - x2 * (c4 - x2 * c6));
  } else {
    *s = std::sin(x);
    *c = std::cos(x);
  }
}

// Free rotation about principal axis a by angle h * pi_a / I_a: the orientation turns with
// the body, and the body-frame angular momentum turns the other way (world L is constant).
// The full angle's sine and cosine from the half angle's (double-angle formulas): one
// sin/cos pair per sub-rotation (these were three quarters of a free-falling
// non-spherical step, 20 libm calls per grain). The axis is a template argument: with
// constant indices pi and q stay in registers.
template <int a>
inline void rotate_about(double h, const Vec3& inv_I, Vec3& pi, Quat& q) {
  const double th = h * pi[a] * inv_I[a];
  double sh, ch;
  small_sin_cos(0.5 * th, &sh, &ch);
  const double s = 2 * sh * ch, c = (ch - sh) * (ch + sh);
  constexpr int b = (a + 1) % 3, d = (a + 2) % 3;
  const double pb = pi[b], pd = pi[d];
  pi[b] = c * pb + s * pd;
  pi[d] = -s * pb + c * pd;
  // q <- q * (ch + sh e_a). The rotation's quaternion has two non-zero components, so each
  // of the product's is a sum of two products, not four (Eigen's general product adds the
  // other two as exact zeros: the same rounding; 13 % of the drift's instructions).
  const double w = q.w(), va = q.vec()[a], vb = q.vec()[b], vd = q.vec()[d];
  q.w() = w * ch - va * sh;
  q.vec()[a] = va * ch + w * sh;
  q.vec()[b] = vb * ch + vd * sh;
  q.vec()[d] = vd * ch - vb * sh;
}
}  // namespace

World::MotionBound World::kick_drift(double h) {
  // The first half kick (h/2) and the drift (h) in one pass: per particle neither needs
  // another particle, so fusing them is bit-identical to two loops, reads the particle's
  // columns once, forks the threads once, and forms the orientation matrix once. The
  // neighbour list's motion bound (need_rebuild) is taken in the same pass: maxima, so the
  // same for any order and thread count. This rank's grains only: the ghosts' new state
  // comes from their owners.
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(owned());
  MotionBound bound;
  bound.valid = x_at_build_.size() == p.size() && radius_at_build_.size() == p.size();
  const bool bounded = bound.valid;
  double d2 = 0, grow = 0;
  // The motion bound behind the pairs' proven gaps (contact_phase): translation plus, for
  // a rotation taking q to q', at most 2 |q' - q| times the bounding radius (a point at
  // distance r moves 2 sin(t/2) r <= 4 sin(t/4) r = 2 |q' - q| r for a turn by t).
  const bool track = !all_spheres_;
  std::vector<double>& motion = p.motion.mut();
  std::vector<Quat>& qs = p.q.mut();
  std::vector<Mat3>& rot = p.rot.mut();
  if (track && motion.size() != p.size()) motion.assign(p.size(), 0.0);
#pragma omp parallel for schedule(static) reduction(max : d2, grow) if (n > par_min())
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    if (bounded) grow = std::max(grow, p.radius[k] - radius_at_build_[k]);
    if (p.fixed[k]) {
      if (track) motion[k] = 0;
      // An effect may have moved a fixed particle: it counts for the neighbour list.
      if (bounded) d2 = std::max(d2, (p.x[k] - x_at_build_[k]).squaredNorm());
      continue;
    }
    Mat3 R_old;  // world <- principal before the drift: set by kick_one for unequal moments
    if (p.inv_mass[k] != 0) kick_one(p, k, 0.5 * h, &R_old);
    else R_old = p.q[k].toRotationMatrix();
    const Quat q_old = p.q[k];
    p.x[k] += h * p.v[k];
    const Vec3& I = p.inertia[k];
    if (I.x() == I.y() && I.y() == I.z()) {
      // The exact rotation by |w| h about w: q <- (cos a, sin a w/|w|) q, a = |w| h / 2.
      // Per step the half angle is tiny (1e-3 rad and less): there cos a and sin a / |w|
      // come from their Taylor series in a^2, exact to rounding below a = 1e-2 (the first
      // term left out is < 1e-19), with no square root, division or libm sincos (which
      // were a tenth of a settled sphere step). The product of unit quaternions stays unit
      // to rounding: it is renormalised only when |q|^2 drifts by 1e-12.
      const double w2 = p.omega[k].squaredNorm();
      if (w2 > 0) {
        const double a2 = 0.25 * h * h * w2;
        double ca, s_over_w;
        if (a2 < 1e-4) {
          // Horner in a^2 with the inverse factorials as constants (no division).
          constexpr double s3 = 1.0 / 6, s5 = 1.0 / 120, s7 = 1.0 / 5040;
          constexpr double c2 = 0.5, c4 = 1.0 / 24, c6 = 1.0 / 720;
          s_over_w = 0.5 * h * (1 - a2 * (s3 - a2 * (s5 - a2 * s7)));
          ca = 1 - a2 * (c2 - a2 * (c4 - a2 * c6));
        } else {
          const double wn = std::sqrt(w2), a = 0.5 * wn * h;
          s_over_w = std::sin(a) / wn;
          ca = std::cos(a);
        }
        const Vec3 u = s_over_w * p.omega[k];
        Quat q = Quat(ca, u.x(), u.y(), u.z()) * p.q[k];
        if (std::abs(q.squaredNorm() - 1) > 1e-12) q.normalize();
        qs[k] = q;
        if (!p.sphere[k]) rot[k] = shape_rotation(q.toRotationMatrix(), p.axes[k]);
      }
    } else {
      // Symmetric splitting of the free rotor (NO_SQUISH-like): each sub-step an exact
      // rotation about one principal axis; symplectic, time-reversible, |L| conserved.
      Quat q = p.q[k];
      const Vec3 inv_I = I.cwiseInverse();
      Vec3 pi = I.cwiseProduct(R_old.transpose() * p.omega[k]);
      rotate_about<0>(0.5 * h, inv_I, pi, q);
      rotate_about<1>(0.5 * h, inv_I, pi, q);
      rotate_about<2>(h, inv_I, pi, q);
      rotate_about<1>(0.5 * h, inv_I, pi, q);
      rotate_about<0>(0.5 * h, inv_I, pi, q);
      q.normalize();
      qs[k] = q;
      const Mat3 Rq = q.toRotationMatrix();
      p.omega[k] = Rq * pi.cwiseProduct(inv_I);
      if (!p.sphere[k]) rot[k] = shape_rotation(Rq, p.axes[k]);
    }
    if (track) motion[k] = h * p.v[k].norm() + 2 * (p.q[k].coeffs() - q_old.coeffs()).norm() * p.radius[k];
    if (bounded) d2 = std::max(d2, (p.x[k] - x_at_build_[k]).squaredNorm());
  }
  bound.d2 = d2;
  bound.grow = grow;
  if (dd_) {
    double m[3] = {d2, grow, bounded ? 0.0 : 1.0};
    comm_->max(m, 3);
    bound.d2 = m[0];
    bound.grow = m[1];
    bound.valid = m[2] == 0.0;
  }
  // The rotation cache (p.rot) was refreshed in the loop above for every particle that
  // turned (the same product refresh_rotation_cache() forms, on the quaternion just written):
  // one parallel pass fewer per step, and the quaternion's matrix formed once, not twice.
  for (Wall& w : walls_) w.move(h);  // translation (bit-identical to point += h v), rotation of meshes
  return bound;
}

namespace {
struct Timer {
  Profile& prof;
  int slot;
  std::chrono::steady_clock::time_point t0;
  Timer(Profile& p, int s) : prof(p), slot(s) {
    if (prof.enabled) t0 = std::chrono::steady_clock::now();
  }
  ~Timer() {
    if (prof.enabled)
      prof.seconds[slot] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

void run_effects(World& w, const std::vector<Effect*>& list, void (Effect::*fn)(World&)) {
  if (!w.profile.enabled) {
    for (Effect* e : list) (e->*fn)(w);
    return;
  }
  for (Effect* e : list) {
    const auto t0 = std::chrono::steady_clock::now();
    (e->*fn)(w);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto it = std::find_if(w.profile.effect_seconds.begin(), w.profile.effect_seconds.end(),
                           [&](const auto& kv) { return kv.first == e->name(); });
    if (it == w.profile.effect_seconds.end()) w.profile.effect_seconds.emplace_back(e->name(), s);
    else it->second += s;
  }
}
}  // namespace

void World::compute_forces(const PhaseLists& fx) {
  {
    Timer t(profile, Profile::Contacts);
    contact_phase();
  }
  {
    Timer t(profile, Profile::Reduce);
    clear_wall_sums();
    plane_phase();  // with the pair sums (reduce) when there are plane walls
    mesh_phase();
    finish_wall_sums();
  }
  {
    Timer t(profile, Profile::ForceFx);
    run_effects(*this, fx.of(Force), &Effect::force);
  }
  {
    Timer t(profile, Profile::DampingFx);
    run_effects(*this, fx.of(Damping), &Effect::damping);
  }
}

void World::step(const PhaseLists& fx) {
  const double h = opt.dt;
  {
    Timer t(profile, Profile::BeforeStepFx);
    run_effects(*this, fx.of(BeforeStep), &Effect::before_step);
  }
  MotionBound moved;
  {
    Timer t(profile, Profile::KickDrift);
    moved = kick_drift(h);
    if (dd_) dd_->exchange_ghosts(*this);  // the ghosts' drift, from their owners
  }
  time += h;
  {
    Timer t(profile, Profile::Broad);
    if (need_rebuild(moved)) rebuild_neighbours();
  }
  compute_forces(fx);
  {
    Timer t(profile, Profile::Kick2);
    kick(0.5 * h);
  }
  ++step_count;
  ++stats.steps;
  stats.total_narrow_calls += stats.narrow_calls;
  stats.total_support_calls += stats.support_calls;
  stats.total_reused += stats.reused_supports;
  stats.total_touching += stats.touching_pairs;
  {
    Timer t(profile, Profile::AfterStepFx);
    run_effects(*this, fx.of(AfterStep), &Effect::after_step);
  }
}

namespace {
// An exact sum's limbs and its non-finite terms (counts of NaN, +inf, -inf) over the ranks.
constexpr int kSumWords = ExactSum::kLimbs + 3;
void pack_sum(const ExactSum& s, std::int64_t* out) {
  ExactSum a = s;
  a.normalise();
  std::copy_n(a.limbs(), ExactSum::kLimbs, out);
  const double x = s.special();
  out[ExactSum::kLimbs] = std::isnan(x);
  out[ExactSum::kLimbs + 1] = x == INFINITY;
  out[ExactSum::kLimbs + 2] = x == -INFINITY;
}
double unpack_sum(std::int64_t* in) {
  ExactSum a;
  std::copy_n(in, ExactSum::kLimbs, a.limbs());
  a.normalise();
  const bool nan = in[ExactSum::kLimbs] > 0, pos = in[ExactSum::kLimbs + 1] > 0, neg = in[ExactSum::kLimbs + 2] > 0;
  if (nan || (pos && neg)) a.set_special(NAN);
  else if (pos) a.set_special(INFINITY);
  else if (neg) a.set_special(-INFINITY);
  return a.value();
}
}  // namespace

void World::finish_wall_sums() {
  const std::size_t nw = walls_.size();
  if (comm_ && comm_->size() > 1 && nw > 0) {
    // Every wall's sums over the ranks in one exchange: 4 exact sums and a count per wall.
    constexpr int per = 4 * kSumWords + 1;
    std::vector<std::int64_t>& w = wall_words_;
    w.assign(nw * per, 0);
    for (std::size_t k = 0; k < nw; ++k) {
      std::int64_t* o = w.data() + k * per;
      for (int c = 0; c < 3; ++c) pack_sum(wall_force_sum_[k].c[c], o + c * kSumWords);
      pack_sum(wall_stiffness_sum_[k], o + 3 * kSumWords);
      o[4 * kSumWords] = wall_contact_count_[k];
    }
    comm_->sum(w.data(), static_cast<int>(w.size()));
    for (std::size_t k = 0; k < nw; ++k) {
      std::int64_t* o = w.data() + k * per;
      Wall& W = walls_[k];
      for (int c = 0; c < 3; ++c) W.force[c] = unpack_sum(o + c * kSumWords);
      W.stiffness_sum = unpack_sum(o + 3 * kSumWords);
      W.contacts = static_cast<int>(o[4 * kSumWords]);
    }
    return;
  }
  for (std::size_t k = 0; k < nw; ++k) {
    Wall& W = walls_[k];
    W.force = wall_force_sum_[k].value();
    W.stiffness_sum = wall_stiffness_sum_[k].value();
    W.contacts = static_cast<int>(wall_contact_count_[k]);
  }
}

double World::total(const ExactSum& s) const {
  if (!comm_ || comm_->size() == 1) return s.value();
  std::array<std::int64_t, kSumWords> w;
  pack_sum(s, w.data());
  comm_->sum(w.data(), kSumWords);
  return unpack_sum(w.data());
}

Vec3 World::total(const ExactSum3& s) const {
  if (!comm_ || comm_->size() == 1) return s.value();
  std::array<std::int64_t, 3 * kSumWords> w;
  for (int c = 0; c < 3; ++c) pack_sum(s.c[c], w.data() + c * kSumWords);
  comm_->sum(w.data(), 3 * kSumWords);
  Vec3 v;
  for (int c = 0; c < 3; ++c) v[c] = unpack_sum(w.data() + c * kSumWords);
  return v;
}

std::int64_t World::total(std::int64_t v) const {
  if (comm_ && comm_->size() > 1) comm_->sum(&v, 1);
  return v;
}

double World::max_over_ranks(double v) const {
  max_over_ranks(&v, 1);
  return v;
}

void World::max_over_ranks(double* v, int n) const {
  if (comm_ && comm_->size() > 1) comm_->max(v, n);
}

double World::critical_dt() const {
  double kmax = 0;
  for (const PairParams& pp : materials.pairs) kmax = std::max(kmax, pp.kn);
  double best = INFINITY;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (law.normal == NormalModel::Hertz) {
      // Rayleigh time of the particle's material (the usual Hertz estimate).
      const Material& m = materials.materials[p.material[k]];
      if (m.youngs <= 0) continue;
      const double g = m.youngs / (2 * (1 + m.poisson));
      const double r = shapes_[p.shape[k]].equivalent_radius();
      best = std::min(best, M_PI * r * std::sqrt(m.density / g) / (0.1631 * m.poisson + 0.8766));
    } else if (kmax > 0) {
      best = std::min(best, std::sqrt(p.mass[k] / kmax));
    }
  }
  return best;
}

}  // namespace grains::dem
