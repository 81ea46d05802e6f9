// The world: particles, shapes, materials, walls, contacts, time. World::step() is the
// whole fixed step, in this order (each line one phase; effects run only where a stage
// listed them):
//
//   1. BeforeStep effects        servo walls set wall velocities, expansion grows shapes
//   2. half kick                 v += dt/2 F/m ;  L += dt/2 T   (full inertia, body frame)
//   3. drift                     x += dt v ; free-rotor splitting R1(h/2)R2(h/2)R3(h)R2(h/2)R1(h/2)
//                                walls move with their velocities (2 and 3 in one pass)
//   4. broad phase               neighbour list (cell grid, Verlet skin) rebuilt only when
//                                something moved more than skin/2; spatial sort now and then
//   5. contacts                  per pair: analytic sphere-sphere, else contact::collide with
//                                the pair's cached normal; forces per contact (seed eq. 23)
//   6. reduction                 per particle, in a fixed order: deterministic for any thread count
//   7. Force effects             gravity, ...
//   8. Damping effects           Cundall local damping, ...
//   9. half kick                 v, w at the full step
//  10. AfterStep effects         measurements
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "grains/contact/contact.h"
#include "grains/dem/comm.h"
#include "grains/dem/contact_law.h"
#include "grains/dem/effect.h"
#include "grains/dem/exact_sum.h"
#include "grains/dem/mesh_wall.h"
#include "grains/dem/particles.h"
#include "grains/dem/walls.h"

namespace grains::dem {

struct Decomposition;
struct GrainRows;

// Below these sizes a loop runs on one thread: a parallel region costs more than it saves
// (and much more on an oversubscribed machine). A non-spherical contact costs ~1 us, so
// its world's loops pay from a few hundred items (1000 settled poly-superellipsoids, 2
// threads: particle loops from 2000 -> 500, 7.7e5 -> 8.6e5 particle-steps/s); a sphere
// contact costs a few ns, and 1000 settled spheres ran slower on 2 threads than on 1
// (5.5e6 vs 7.1e6) with the contact loop parallel, so sphere-only worlds wait for more.
// World::par_min() / par_min_pairs() pick by the world's kind.
inline constexpr std::ptrdiff_t kParallelMin = 500;
inline constexpr std::ptrdiff_t kParallelMinPairs = 256;
inline constexpr std::ptrdiff_t kParallelMinSpheres = 2000;
inline constexpr std::ptrdiff_t kParallelMinSpherePairs = 6000;

// Particle-particle candidate pairs (the neighbour list) with their persistent contact
// state. A pair's roles follow the grains' ids: i is the grain of the lower id (so a pair is
// computed the same way wherever the grains sit in memory, or on which rank); the list is
// in memory order, by the pair's lower and higher particle index. `spring` exists only when
// some pair has friction.
// A touching pair's contact carried between exact solves (WorldOptions::carry_steps): the two
// surface points of its last exact solve as body-fixed points (each grain's shape axes, about
// its mass centre), how many more steps it may take its contact from them (0: solved next
// step), and the length of its carried stretches, set from what the last one was off by.
struct CarriedContact {
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  std::int32_t left = 0;
  std::int32_t stretch = 1;
};

struct PairStore {
  std::vector<std::uint32_t> i, j;
  std::vector<Vec3> normal;    // unit, i -> j: warm start of non-sphere pairs, zero = cold
  std::vector<Vec3> spring;    // tangential force on j (incremental), friction only
  std::vector<std::uint8_t> touching;
  // Results of the last contact phase (zero when not touching):
  std::vector<Vec3> force;     // total contact force on j (on i: -force)
  std::vector<Vec3> torque_i, torque_j;
  std::vector<Vec3> point;     // contact point (midway between the surface points)
  std::vector<double> depth;   // overlap
  std::vector<double> fn;      // normal force magnitude
  // Non-sphere pairs: a proven lower bound of the shapes' distance (m), less the motion of
  // both grains since it was proven (Particles::motion). While > 0 the pair cannot touch
  // and the narrow phase is skipped; 0: unknown (checked). Only separated results set it.
  std::vector<double> gap;
  // Non-sphere pairs, only with contact::Options::reuse_tol > 0: the last exact support
  // evaluations of both shapes (contact::SupportCache), reused while the grains barely turn.
  std::vector<contact::SupportCache> cache;
  // Non-sphere pairs, only with WorldOptions::carry_steps > 1 (CarriedContact).
  std::vector<CarriedContact> carry;

  // THE list of the columns (ColumnInfo, particles.h): f(info, column of each store given),
  // in the order checkpoints write them.
  template <class F, class... S>
  static void columns(F&& f, S&... s) {
    f(ColumnInfo{"i", 1, ColumnInfo::Always, true}, s.i...);
    f(ColumnInfo{"j", 1, ColumnInfo::Always, true}, s.j...);
    f(ColumnInfo{"normal", 1}, s.normal...);
    f(ColumnInfo{"spring", 1, ColumnInfo::Friction}, s.spring...);
    f(ColumnInfo{"touching", 1}, s.touching...);
    f(ColumnInfo{"force", 1}, s.force...);
    f(ColumnInfo{"torque_i", 1}, s.torque_i...);
    f(ColumnInfo{"torque_j", 1}, s.torque_j...);
    f(ColumnInfo{"point", 1}, s.point...);
    f(ColumnInfo{"depth", 1}, s.depth...);
    f(ColumnInfo{"fn", 1}, s.fn...);
    f(ColumnInfo{"gap", 5}, s.gap...);
    f(ColumnInfo{"cache", 6, ColumnInfo::SupportCache}, s.cache...);
    f(ColumnInfo{"carry", 8, ColumnInfo::Carry}, s.carry...);
  }
  template <class F>
  void for_each_column(F&& f) { columns(f, *this); }
  template <class F>
  void for_each_column(F&& f) const { columns(f, *this); }

  std::size_t size() const { return i.size(); }
  void resize(std::size_t n, bool with_spring, bool with_cache = false, bool with_carry = false);
  // Copies pair `from`'s contact state (every column but i, j) into slot `to`; an optional
  // column only where both stores have it.
  void copy_state(std::size_t to, const PairStore& src, std::size_t from) {
    columns(
        [&](const ColumnInfo& c, auto& mine, const auto& theirs) {
          if (!c.key && !mine.empty() && !theirs.empty()) mine[to] = theirs[from];
        },
        *this, src);
  }
  // Pair k's grains swap roles (i <-> j): what depends on which one is i follows. Every
  // column above that is not symmetric in i and j is named here.
  void swap_roles(std::size_t k) {
    std::swap(i[k], j[k]);
    normal[k] = -normal[k];
    if (!spring.empty()) spring[k] = -spring[k];
    force[k] = -force[k];
    std::swap(torque_i[k], torque_j[k]);
    if (!cache.empty()) std::swap(cache[k].a, cache[k].b);
    if (!carry.empty()) std::swap(carry[k].a, carry[k].b);
  }
};

// Contacts of particles with plane walls: dense per (wall, particle), index w*N + p,
// because every particle is tested against every plane (a handful) each step.
struct PlaneContacts {
  std::vector<Vec3> force;   // on the particle
  std::vector<Vec3> point;
  std::vector<double> fn, kn;
  std::vector<Vec3> spring;  // only when some wall has friction
  std::vector<std::uint8_t> touching;
  // Non-sphere worlds with contact::Options::reuse_tol > 0: each pair's last exact support
  // evaluation (contact::plane_contact_point), reused while the grain barely turns.
  std::vector<contact::PlaneCache> cache;

  // THE list of the columns (ColumnInfo, particles.h), in the order checkpoints write them.
  template <class F, class... S>
  static void columns(F&& f, S&... s) {
    f(ColumnInfo{"force", 1}, s.force...);
    f(ColumnInfo{"point", 1}, s.point...);
    f(ColumnInfo{"fn", 1}, s.fn...);
    f(ColumnInfo{"kn", 1}, s.kn...);
    f(ColumnInfo{"spring", 1, ColumnInfo::Friction}, s.spring...);
    f(ColumnInfo{"touching", 1}, s.touching...);
    f(ColumnInfo{"cache", 7, ColumnInfo::SupportCache}, s.cache...);
  }
  template <class F>
  void for_each_column(F&& f) { columns(f, *this); }
  template <class F>
  void for_each_column(F&& f) const { columns(f, *this); }
  // Every column n rows of their first values (an optional one: only where asked for, else
  // empty).
  void reset(std::size_t n, bool with_spring, bool with_cache);
};

enum class BroadPhaseKind { Grid, SweepAndPrune };

struct WorldOptions {
  double dt = 1e-5;
  double skin = 0;              // Verlet skin; 0: 0.2 x the mean bounding radius
  int sort_every = 20;          // spatial sort every this many neighbour-list rebuilds (0: never)
  BroadPhaseKind broad_phase = BroadPhaseKind::Grid;
  contact::Options detector;
  // Carried contacts: a non-spherical touching pair may skip its exact solve for up to
  // carry_steps - 1 steps; meanwhile it keeps its normal and takes its depth and point from
  // its two last surface points carried with the grains (body-fixed), n.(pa' - pb'). Each
  // pair's stretch between solves is set from what the last one was off by, measured at the
  // solve that ends it: the carried normal's angle to the exact one (rad) and the carried
  // depth's error relative to the exact depth. Above carry_tol the stretch is cut to a
  // quarter; within carry_tol / 4 it doubles (up to carry_steps); a new contact starts at 1.
  // carry_steps = 1: every pair solved every step. The default 8 with carry_tol 1e-4 takes
  // 1.85x off a settled poly step at a 99th-percentile depth error of 5e-6 of the depth and
  // normals within 1.1e-4 rad (the detector's own spread is up to 3e-3), and kept the reduced
  // triaxial within the spread of the uncarried runs: bench/dem.md ("Carrying touching
  // contacts between solves", "Carried contacts by default") gives the accuracy against time.
  int carry_steps = 8;
  double carry_tol = 1e-4;
  bool is_valid(std::string* why) const;
};

// What the carried contacts (WorldOptions::carry_steps) cost in accuracy, counted since the
// world was made or loaded (not checkpointed): at each exact solve that ends a carried
// stretch, the carried normal's angle to the exact one and the carried depth's error
// relative to the exact depth.
struct CarryStats {
  std::int64_t carried = 0;  // touching contact-steps taken from carried points
  std::int64_t checks = 0;   // exact solves that ended a carried stretch (one of 2 steps or more)
  std::int64_t over = 0;     // of those: off by more than carry_tol (the stretch was cut)
  std::int64_t apart = 0;    // carried overlaps that were none (the solve found the pair apart, or the carried depth vanished)
  double max_angle = 0;      // rad
  double max_depth_error = 0;  // |carried - exact| / exact depth
  // The same error as a length, and the exact depths' sum over the checks: a pair that has
  // barely touched has a tiny depth, so its relative error can be large while its force
  // error is not; against the mean depth the worst error reads as what it does to forces.
  double max_depth_abs_error = 0;
  double depth_sum = 0;
  // The worst depth error over the checked contacts' mean exact depth (0 before any check).
  double depth_error_of_mean_depth() const {
    const double mean = checks > 0 ? depth_sum / double(checks) : 0.0;
    return mean > 0 ? max_depth_abs_error / mean : 0.0;
  }
};

// Time per phase (and per effect), filled only when enabled.
struct Profile {
  bool enabled = false;
  static constexpr int kSlots = 9;
  std::array<double, kSlots> seconds{};  // see slot names in slot_name()
  std::vector<std::pair<std::string, double>> effect_seconds;
  static const char* slot_name(int k);
  enum Slot { BeforeStepFx, KickDrift, Broad, Contacts, Reduce, ForceFx, DampingFx, Kick2, AfterStepFx };
};

// Counters of the last step and cumulative ones (for support calls per contact per step).
struct StepStats {
  std::int64_t touching_pairs = 0, wall_contacts = 0, narrow_calls = 0, support_calls = 0, reused_supports = 0;
  std::int64_t rebuilds = 0, sorts = 0;
  std::int64_t total_narrow_calls = 0, total_support_calls = 0, total_touching = 0, steps = 0;
  std::int64_t total_reused = 0;  // shape points taken from support caches (two per pair evaluation at most)
};

// The effects of the current stage, one list per phase (built once per stage).
struct PhaseLists {
  std::array<std::vector<Effect*>, kPhaseCount> list;  // by phase_index()
  void build(const std::vector<Effect*>& effects);
  const std::vector<Effect*>& of(Phase phase) const { return list[phase_index(phase)]; }
};

// The stores (particles, shapes, walls, contacts) are World's: everyone reads them through
// the accessors below; effects and setup change the values that are theirs to change (the
// particles' positions, velocities, forces and torques, a wall's motion, the materials
// followed by materials_changed()), and every change of a store's size or order, or of what
// a cache derives from, goes through a World method that keeps the rest consistent.
class World {
 public:
  MaterialTable materials;  // after a change: materials_changed()
  ContactLawOptions law;
  std::optional<Box> box;
  Vec3 domain_lo = Vec3::Zero(), domain_hi = Vec3::Ones();  // potential-energy reference: domain_lo
  WorldOptions opt;
  double time = 0;
  std::int64_t step_count = 0;

  Profile profile;
  StepStats stats;
  CarryStats carry;
  // Effects of the running stage (set by the stage runner): told when particles are re-ordered.
  std::vector<Effect*> active_effects;

  // The stores. Particles' columns: x, v, omega, f, t writable (Column), the others read-only
  // (EngineColumn); neither can be resized from outside.
  const Particles& particles() const { return p; }
  Particles& particles() { return p; }
  const ShapeTable& shapes() const { return shapes_; }
  const std::vector<Wall>& walls() const { return walls_; }
  // A wall, to change its motion (velocity, angular velocity, pose) or read its load.
  Wall& wall(std::size_t k) { return walls_[k]; }
  const Wall& wall(std::size_t k) const { return walls_[k]; }
  const PairStore& pairs() const { return pairs_; }
  const PlaneContacts& plane_contacts() const { return plane_contacts_; }
  const MeshContacts& mesh_contacts() const { return mesh_contacts_; }

  // This rank's grains are rows [0, owned()); the rows after them are ghosts, copies of
  // other ranks' grains near this rank's domain (a decomposed run: grains/dem/domain.h).
  // One rank: no ghosts. Measurements and loads are over every rank's own grains.
  std::size_t owned() const { return p.size() - ghosts_; }
  // Over every rank, the same value on each (one rank: the value itself): exact sums.
  double total(const ExactSum& s) const;
  Vec3 total(const ExactSum3& s) const;
  std::int64_t total(std::int64_t v) const;
  double max_over_ranks(double v) const;
  void max_over_ranks(double* v, int n) const;  // element-wise, in place
  // The ranks sharing this world (null: one).
  Comm* comm() const { return comm_; }
  // Shares the world among the ranks of `comm` (libdem/src/dem/domain.h): every rank holds the
  // same whole world (as initialise() or a checkpoint left it) and keeps its own grains and
  // their neighbours' copies; from then on each step exchanges them and each neighbour
  // rebuild migrates grains between ranks. Results stay those of one rank, bit for bit.
  void distribute(Comm& comm);
  bool distributed() const { return dd_ != nullptr; }
  // The whole world, every rank's own grains in id order, on rank 0 (elsewhere: empty); one
  // rank: the world itself in id order. Collective: every rank calls it.
  World gathered() const;
  // A decomposed run's own counters (this rank's), for the summary.
  struct DomainShare {
    std::int64_t grains = 0, ghosts = 0, migrated = 0, ghost_rows_sent = 0, balances = 0;
    double exchange_seconds = 0;
    Vec3 box_lo = Vec3::Constant(-INFINITY), box_hi = Vec3::Constant(INFINITY);  // this rank's domain now
    // Grains that left through each face of the domain (x-, x+, y-, y+, z-, z+).
    std::array<std::int64_t, 6> crossed{};
  };
  DomainShare domain_share() const;

  // Setup, before initialise(): what the world is made of. add_shape deduplicates
  // (ShapeTable::add) and sets the shape's scale; add_particle appends a grain at rest.
  std::uint32_t add_shape(const PolySuperellipsoid& s, double scale = 1);
  std::size_t add_particle(std::uint32_t shape, std::uint32_t material, const Vec3& pos, const Quat& q);
  std::size_t add_wall(const Wall& w);

  // Call after adding particles/walls/materials (and after changing shape scales):
  // masses, inertias, radii, rotation caches, pair tables, neighbour list, initial forces.
  void initialise();
  // Materials were edited (a stage's overrides): pair table, friction state, masses.
  void materials_changed();
  // Recomputes masses, inertias and bounding radii from the shape table.
  void refresh_mass();
  // Every shape to `scale` x its base size (radius expansion), with all that depends on
  // the size: masses, inertias, bounding radii, and the caches it voids (shapes_rescaled).
  void rescale_shapes(double scale);
  // One step (see the top of this file).
  void step(const PhaseLists& fx);

  // Contact forces at the current positions, without moving anything (initial forces).
  void compute_forces(const PhaseLists& fx);

  // Posed shape of particle k for contact detection.
  // Inline and built in place: every narrow-phase call makes two (as a call that first
  // wrote PosedShape's defaults it was 3 % of a shearing poly-superellipsoid step).
  PosedShape posed(std::size_t k) const {
    const ShapeEntry& e = shapes_[p.shape[k]];
    return PosedShape(e.shape, e.mass_centre(), p.x[k], p.rot[k]);
  }
  const ShapeEntry& shape_of(std::size_t k) const { return shapes_[p.shape[k]]; }
  // The depth the last step gave the touching contact of particle k with plane wall `wall`:
  // its stored point lies midway between the grain's deepest point and the plane.
  double plane_contact_depth(std::size_t wall, std::size_t k) const {
    const Wall& W = walls_[wall];
    return 2 * (W.point - plane_contacts_.point[wall * p.size() + k]).dot(W.normal);
  }
  bool has_friction() const { return !pairs_.spring.empty() || !plane_contacts_.spring.empty(); }

  // sqrt(m_min / k_max): the time scale of the stiffest, lightest contact. A linear
  // undamped spring-mass is stable below 2x this; a safe dt is a fraction of it.
  double critical_dt() const;

  // Measurements.
  double kinetic_translational() const;
  double kinetic_rotational() const;
  double elastic_energy() const;
  double solid_volume() const;
  // Number of contacts of each particle (particles + walls).
  std::vector<int> coordination() const;
  // Mean particle-particle coordination 2 C / N.
  double mean_coordination() const;
  // Void ratio in the box (if any), else in the domain.
  double void_ratio() const;
  // Love-Weber stress tensor of the particle contacts over volume V (seed eq. 39), plus
  // wall contacts taken at their contact points.
  Mat3 contact_stress(double volume) const;
  // Torque the grains exert on mesh wall `wall` about its pivot (point + centre), from the
  // last force evaluation's facet contacts (mesh_wall.cpp): a turning drum's load torque.
  Vec3 mesh_torque(std::size_t wall) const;

  // Loop sizes from which this world's loops run in parallel (kParallelMin* above).
  std::ptrdiff_t par_min() const { return all_spheres_ ? kParallelMinSpheres : kParallelMin; }
  std::ptrdiff_t par_min_pairs() const { return all_spheres_ ? kParallelMinSpherePairs : kParallelMinPairs; }

  // Every proven gap between pairs is void (shapes changed size or pose outside the drift).
  void forget_gaps() { std::fill(pairs_.gap.begin(), pairs_.gap.end(), 0.0); }
  // Whether pairs carry their contacts between exact solves.
  bool uses_carry() const { return !all_spheres_ && opt.carry_steps > 1; }
  // Whether pairs keep support caches: non-sphere worlds with reuse on.
  bool uses_support_cache() const { return !all_spheres_ && opt.detector.reuse_tol > 0; }

  // Neighbour list rebuild (public for benches and tests).
  void rebuild_neighbours();
  double skin() const { return skin_; }

 private:
  // Shapes changed size (rescale_shapes): proven gaps and cached support points are void.
  void shapes_rescaled() {
    forget_gaps();
    for (contact::SupportCache& c : pairs_.cache) c.clear();
    for (contact::PlaneCache& c : plane_contacts_.cache) c.clear();
    for (CarriedContact& c : pairs_.carry) c = CarriedContact{};  // points of the old size
  }
  // The largest squared displacement and radius growth since the last neighbour rebuild,
  // for need_rebuild(); `valid` false when no rebuild was made for these particles yet.
  struct MotionBound {
    double d2 = 0, grow = 0;
    bool valid = false;
  };
  void kick(double h);
  // The first half kick (h / 2) and the drift (h), fused; returns the motion bound of the
  // particles' new positions (taken in the same pass).
  MotionBound kick_drift(double h);
  void refresh_rotation_cache();
  // p.sphere and p.axes from the shape table (initialise, resume): neither changes with scale.
  void refresh_shape_columns();
  bool need_rebuild(const MotionBound& m) const;
  // Whether some wall's material pair has friction (the plane contacts then keep springs).
  bool wall_friction() const;
  void spatial_sort();
  void contact_phase();
  void plane_phase();       // the particles' pair sums (as reduce()) and their plane-wall contacts
  void init_mesh_walls();   // mesh_wall.cpp: facet grids, contact slots
  void mesh_phase();        // mesh_wall.cpp: particle-facet contacts, after plane_phase
  void permute_mesh_contacts(const std::vector<std::uint32_t>& perm);
  void reduce();  // the pair sums alone (no plane walls)
  // The walls' loads from this step's contacts (plane_phase, mesh_phase add to the sums):
  // exact sums, so a load does not depend on the order of the grains, the threads or ranks.
  void clear_wall_sums();
  void finish_wall_sums();
  // off_ and ref_ from the pair list (the neighbour rebuild).
  void index_pairs();
  void pair_sum(std::ptrdiff_t k);  // p.f[k], p.t[k] <- particle k's pair forces, in pair order
  void build_grid_pairs(std::vector<std::uint32_t>& oi, std::vector<std::uint32_t>& oj) const;
  void build_sap_pairs(std::vector<std::uint32_t>& oi, std::vector<std::uint32_t>& oj) const;

  Comm* comm_ = nullptr;
  std::size_t ghosts_ = 0;
  ShapeTable shapes_;
  Particles p;
  std::vector<Wall> walls_;
  PairStore pairs_;
  PlaneContacts plane_contacts_;
  MeshContacts mesh_contacts_;  // facet walls (mesh_wall.cpp)
  double skin_ = 0;
  // Contiguous cost-balanced thread ranges of the pair loop (src/dem/balance.h), remade at
  // each neighbour rebuild and every kResplitSteps steps from the pairs' contacts.
  std::vector<std::ptrdiff_t> pair_bounds_;
  std::int64_t split_rebuilds_ = -1;  // stats.rebuilds when pair_bounds_ was made
  int split_age_ = 0;                 // steps since
  // Per thread, the (wall, particle) entries of the plane contacts touching this step, in
  // loop order: the per-wall sums in particle order read these, not every entry.
  std::vector<std::vector<std::uint32_t>> wall_touch_;
  std::vector<ExactSum3> wall_force_sum_;  // per wall: the force on it
  std::vector<ExactSum> wall_stiffness_sum_;
  std::vector<std::int64_t> wall_contact_count_;
  std::vector<std::int64_t> wall_words_;  // their exchange between ranks
  std::vector<Vec3> x_at_build_;
  std::vector<Vec3> wall_at_build_;
  std::vector<double> radius_at_build_;
  // CSR: for particle k, entries [off_[k], off_[k+1]) of ref_ are pair indices * 2 + role
  // (role 0: k is i, 1: k is j).
  std::vector<std::uint32_t> off_, ref_;
  int rebuilds_since_sort_ = 0;
  bool all_spheres_ = false;
  friend struct CheckpointIO;
  friend struct Decomposition;
  friend struct GrainRows;
  // Decomposition's hooks: the rows `rows` of the whole world (the first n_own this rank's),
  // with their pairs; the neighbour list over the rows, each pair's state looked up by its
  // grains' ids in `pool` (lookup: index in pool or -1); the spatial sort's cell keys.
  void keep_rows(const std::vector<std::uint32_t>& rows, std::size_t n_own);
  template <class Lookup>
  void build_pairs(Lookup lookup, const PairStore& pool);
  std::vector<std::uint64_t> spatial_keys(const std::vector<Vec3>& x, const std::vector<double>& radius, std::size_t n) const;
  std::shared_ptr<Decomposition> dd_;
};

}  // namespace grains::dem
