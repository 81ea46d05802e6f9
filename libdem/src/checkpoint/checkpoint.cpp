#include "grains/checkpoint/checkpoint.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

namespace grains::dem {

namespace {
constexpr char kMagic[8] = {'G', 'R', 'N', 'S', 'C', 'K', 'P', 'T'};

struct Out {
  std::ostream& os;
  template <class T>
  void pod(const T& v) {
    // Eigen fixed-size types are plain arrays of doubles (not formally trivially copyable).
    os.write(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) os.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    os.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
};

struct In {
  std::istream& is;
  std::string path;
  void check() {
    if (!is) throw CheckpointError(path + ": truncated or unreadable checkpoint");
  }
  template <class T>
  void pod(T& v) {
    is.read(reinterpret_cast<char*>(&v), sizeof v);
    check();
  }
  template <class T>
  void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (n > (1ull << 34)) throw CheckpointError(path + ": corrupt checkpoint (array of " + std::to_string(n) + ")");
    v.resize(n);
    if (n) is.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    check();
  }
  void str(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    if (n > (1ull << 30)) throw CheckpointError(path + ": corrupt checkpoint (string)");
    s.resize(n);
    is.read(s.data(), static_cast<std::streamsize>(n));
    check();
  }
};
// v9: the numerical options the run ran with (WorldOptions apart from dt, which has its own
// field), one "key=value" line each, numbers to 17 digits. A checkpoint of the same scene
// resumes with these rather than with this build's defaults: the scene text is the same
// (its hash is checked), so a difference can only be a default that changed since the run
// began, and keeping the run's own makes the resumed run the same run. A value per name
// keeps the record readable whatever WorldOptions' layout.
struct Numeric {
  const char* key;
  double (*get)(const WorldOptions&);
  void (*set)(WorldOptions&, double);
  bool shaped_only;  // acts on non-spherical pairs only: a sphere-only run takes it unnoted
};
template <class T>
double to_number(T v) {
  if constexpr (std::is_enum_v<T>) return static_cast<double>(static_cast<long long>(v));
  else return static_cast<double>(v);
}
template <class T>
T from_number(double v) {
  if constexpr (std::is_enum_v<T>) return static_cast<T>(static_cast<long long>(v));
  else return static_cast<T>(v);
}
#define GRAINS_NUMERIC(key, field, type, shaped_only)                                             \
  Numeric {                                                                                        \
    key, [](const WorldOptions& o) { return to_number(o.field); },                                 \
        [](WorldOptions& o, double v) { o.field = from_number<type>(v); }, shaped_only             \
  }
const Numeric kNumerics[] = {
    GRAINS_NUMERIC("skin", skin, double, false),
    GRAINS_NUMERIC("sort_every", sort_every, int, false),
    GRAINS_NUMERIC("broad_phase", broad_phase, BroadPhaseKind, false),
    GRAINS_NUMERIC("algorithm", detector.algorithm, contact::Options::Algorithm, true),
    GRAINS_NUMERIC("eps_l", detector.eps_l, double, true),
    GRAINS_NUMERIC("eps_m", detector.eps_m, double, true),
    GRAINS_NUMERIC("eps_t", detector.eps_t, double, true),
    GRAINS_NUMERIC("eps_c", detector.eps_c, double, true),
    GRAINS_NUMERIC("reuse_tol", detector.reuse_tol, double, true),
    GRAINS_NUMERIC("cold_multistart", detector.cold_multistart, bool, true),
    GRAINS_NUMERIC("max_iterations", detector.max_iterations, int, true),
    GRAINS_NUMERIC("max_gjk_iterations", detector.max_gjk_iterations, int, true),
    GRAINS_NUMERIC("carry_steps", carry_steps, int, true),
    GRAINS_NUMERIC("carry_tol", carry_tol, double, true),
};
#undef GRAINS_NUMERIC

std::string numerics_record(const WorldOptions& o) {
  std::string r;
  char buf[64];
  for (const Numeric& n : kNumerics) {
    std::snprintf(buf, sizeof buf, "%.17g", n.get(o));
    r += std::string(n.key) + "=" + buf + "\n";
  }
  return r;
}

// Compares the run's options in `record` with `o`, one note per difference; with `take`,
// the run's values go into `o`, else `o` (the scene's) stands. In a sphere-only run the
// options of the general contact path change nothing, so their differences go unnoted.
void apply_numerics(const std::string& path, const std::string& record, WorldOptions& o,
                    std::vector<std::string>* notes, bool take, bool sphere_only) {
  std::istringstream is(record);
  std::string line;
  while (std::getline(is, line)) {
    const auto eq = line.find('=');
    const Numeric* n = nullptr;
    for (const Numeric& c : kNumerics)
      if (eq != std::string::npos && line.compare(0, eq, c.key) == 0 && std::strlen(c.key) == eq) n = &c;
    char* end = nullptr;
    const double v = n ? std::strtod(line.c_str() + eq + 1, &end) : 0;
    if (!n || end == line.c_str() + eq + 1 || *end != '\0')
      throw CheckpointError(path + ": corrupt checkpoint (numerical option record line '" + line + "')");
    const double now = n->get(o);
    if (v == now) continue;
    if (take) n->set(o, v);
    if (notes && !(sphere_only && n->shaped_only)) {
      std::ostringstream m;
      m.precision(17);
      if (take)
        m << path << ": resumed with " << n->key << " = " << v << " as the run ran (this build's default gives " << now
          << ")";
      else
        m << path << ": resumed with " << n->key << " = " << now << " from the scene (the run ran with " << v << ")";
      notes->push_back(m.str());
    }
  }
  std::string why;
  if (!o.is_valid(&why)) throw CheckpointError(path + ": the run's numerical options are invalid here: " + why);
}
}  // namespace

struct CheckpointIO {
  static void write(Out& o, const Simulation& sim, std::uint64_t hash, const std::string& outputs) {
    const World& w = sim.world;
    o.os.write(kMagic, 8);
    o.pod(kCheckpointVersion);
    o.pod(hash);
    o.pod(w.time);
    o.pod(w.step_count);
    o.pod(w.opt.dt);
    o.pod(sim.stage_index);
    o.pod(sim.stage_step);
    o.pod(sim.stage_start_time);
    o.pod(static_cast<std::uint8_t>(sim.forces_ready));
    o.str(numerics_record(w.opt));  // v9
    // Shapes: base parameters and scale (mass properties are recomputed, deterministically).
    o.pod(static_cast<std::uint64_t>(w.shapes.size()));
    for (const ShapeEntry& e : w.shapes.entries) {
      o.pod(e.base.params());
      o.pod(e.scale);
    }
    // Materials (stages may have overridden them).
    o.pod(static_cast<std::uint64_t>(w.materials.materials.size()));
    for (const Material& m : w.materials.materials) {
      o.str(m.name);
      const double v[9] = {m.density, m.kn, m.kt, m.friction, m.rolling_friction, m.restitution, m.youngs, m.poisson, 0};
      for (double x : v) o.pod(x);
    }
    const Particles& p = w.p;
    o.vec(p.x); o.vec(p.v); o.vec(p.w); o.vec(p.f); o.vec(p.t); o.vec(p.q); o.vec(p.rot);
    o.vec(p.mass); o.vec(p.inv_mass); o.vec(p.inertia); o.vec(p.radius);
    o.vec(p.shape); o.vec(p.material); o.vec(p.id); o.vec(p.fixed);
    o.pod(static_cast<std::uint64_t>(w.walls.size()));
    for (const Wall& W : w.walls) {
      o.pod(W.point); o.pod(W.normal); o.pod(W.velocity); o.pod(W.force); o.pod(W.stiffness_sum); o.pod(W.contacts);
      o.pod(W.angular_velocity); o.pod(W.centre); o.pod(W.orientation.coeffs());  // v4: a mesh's pose
    }
    const PairStore& s = w.pairs;
    o.vec(s.i); o.vec(s.j); o.vec(s.normal); o.vec(s.spring); o.vec(s.touching); o.vec(s.force);
    o.vec(s.torque_i); o.vec(s.torque_j); o.vec(s.point); o.vec(s.depth); o.vec(s.fn);
    const PlaneContacts& c = w.plane_contacts;
    o.vec(c.force); o.vec(c.point); o.vec(c.fn); o.vec(c.kn); o.vec(c.spring); o.vec(c.touching);
    const MeshContacts& mc = w.mesh_contacts;
    o.vec(mc.cur); o.vec(mc.count); o.pod(mc.dropped);
    o.vec(s.gap);
    o.vec(s.cache);
    o.vec(w.x_at_build_); o.vec(w.wall_at_build_); o.vec(w.radius_at_build_); o.vec(w.off_); o.vec(w.ref_);
    o.pod(w.rebuilds_since_sort_);
    o.pod(w.skin_);
    o.pod(w.stats);
    o.vec(w.plane_contacts.cache);  // v7
    o.vec(s.carry);  // v8
    // Effects of the current stage, by position and name.
    const auto fx = sim.effects_of(sim.stage_index);
    o.pod(static_cast<std::uint64_t>(fx.size()));
    for (const Effect* e : fx) {
      std::ostringstream blob;
      e->save(blob);
      o.str(e->name());
      o.str(blob.str());
    }
    o.str(outputs);
    o.os.write(kMagic, 8);
  }

  static void read(In& in, Simulation& sim, std::uint64_t want_hash, std::string* outputs,
                   std::vector<std::string>* notes, ResumeNumerics numerics_from) {
    World& w = sim.world;
    char magic[8];
    in.is.read(magic, 8);
    in.check();
    if (std::memcmp(magic, kMagic, 8) != 0) throw CheckpointError(in.path + ": not a grains checkpoint");
    std::uint32_t version = 0;
    in.pod(version);
    // Versions 1 and 2 lack the outputs record and the facet-wall contacts, versions 1 to 3
    // the mesh walls' rotation (they could not turn then): still readable.
    if (version < 1 || version > kCheckpointVersion)
      throw CheckpointError(in.path + ": checkpoint version " + std::to_string(version) + ", this build reads 1 to " +
                            std::to_string(kCheckpointVersion));
    std::uint64_t hash = 0;
    in.pod(hash);
    if (want_hash && hash != want_hash) throw CheckpointError(in.path + ": checkpoint of a different scene (the scene file changed)");
    in.pod(w.time);
    in.pod(w.step_count);
    double dt = 0;
    in.pod(dt);
    in.pod(sim.stage_index);
    in.pod(sim.stage_step);
    in.pod(sim.stage_start_time);
    std::uint8_t ready = 0;
    in.pod(ready);
    sim.forces_ready = ready != 0;
    // Before v9 the record was not written; those runs ran with carry_steps 1, the default
    // then, and every other option at the value it has now.
    std::string numerics = "carry_steps=1\n";
    if (version >= 9) in.str(numerics);
    std::uint64_t ns = 0;
    in.pod(ns);
    // The scene just loaded made these shapes already (the same scene, so the same
    // generation): an entry whose parameters match is kept and only rescaled, which is the
    // same state a new one reaches (ShapeEntry depends on its parameters alone, set_scale on
    // the scale alone), without its exact bounding radius and mass integration again (half a
    // 5000-grain resume's start-up, ~8e9 instructions).
    std::vector<ShapeEntry> made = std::move(w.shapes.entries);
    w.shapes.entries.clear();
    w.shapes.entries.reserve(ns);
    for (std::uint64_t k = 0; k < ns; ++k) {
      std::array<double, 8> prm{};
      double scale = 1;
      in.pod(prm);
      in.pod(scale);
      if (k < made.size() && made[k].base.params() == prm) w.shapes.entries.push_back(std::move(made[k]));
      else w.shapes.entries.emplace_back(PolySuperellipsoid::from_params(prm));
      w.shapes.entries.back().set_scale(scale);
    }
    // Without a scene hash to check (a caller applying a scene's options to another run's
    // state on purpose, as bench/support_reuse.cpp does) the scene's options stand.
    if (want_hash)
      apply_numerics(in.path, numerics, w.opt, notes, numerics_from == ResumeNumerics::Run, w.shapes.all_spheres());
    std::uint64_t nm = 0;
    in.pod(nm);
    if (nm != w.materials.materials.size()) throw CheckpointError(in.path + ": material count differs from the scene");
    for (Material& m : w.materials.materials) {
      in.str(m.name);
      double v[9];
      for (double& x : v) in.pod(x);
      m.density = v[0]; m.kn = v[1]; m.kt = v[2]; m.friction = v[3]; m.rolling_friction = v[4];
      m.restitution = v[5]; m.youngs = v[6]; m.poisson = v[7];
    }
    w.materials.build();
    Particles& p = w.p;
    in.vec(p.x); in.vec(p.v); in.vec(p.w); in.vec(p.f); in.vec(p.t); in.vec(p.q); in.vec(p.rot);
    in.vec(p.mass); in.vec(p.inv_mass); in.vec(p.inertia); in.vec(p.radius);
    in.vec(p.shape); in.vec(p.material); in.vec(p.id); in.vec(p.fixed);
    std::uint64_t nw = 0;
    in.pod(nw);
    if (nw != w.walls.size()) throw CheckpointError(in.path + ": wall count differs from the scene");
    for (Wall& W : w.walls) {
      in.pod(W.point); in.pod(W.normal); in.pod(W.velocity); in.pod(W.force); in.pod(W.stiffness_sum); in.pod(W.contacts);
      if (version >= 4) {
        Eigen::Vector4d q;
        in.pod(W.angular_velocity); in.pod(W.centre); in.pod(q);
        W.set_orientation(Quat(q[3], q[0], q[1], q[2]));  // coeffs() order: x, y, z, w
      } else {
        // Before version 4 no mesh could turn: its orientation was the identity.
        W.set_orientation(Quat::Identity());
      }
    }
    PairStore& s = w.pairs;
    in.vec(s.i); in.vec(s.j); in.vec(s.normal); in.vec(s.spring); in.vec(s.touching); in.vec(s.force);
    in.vec(s.torque_i); in.vec(s.torque_j); in.vec(s.point); in.vec(s.depth); in.vec(s.fn);
    PlaneContacts& c = w.plane_contacts;
    in.vec(c.force); in.vec(c.point); in.vec(c.fn); in.vec(c.kn); in.vec(c.spring); in.vec(c.touching);
    if (version >= 3) {
      MeshContacts& mc = w.mesh_contacts;
      std::vector<MeshContacts::Slot> slots;
      std::vector<std::uint8_t> count;
      in.vec(slots); in.vec(count); in.pod(mc.dropped);
      if (slots.size() != mc.cur.size() || count.size() != mc.count.size())
        throw CheckpointError(in.path + ": the facet walls' contact state does not fit the scene's mesh walls");
      mc.cur.swap(slots);
      mc.count.swap(count);
    }
    // Before v5 no gap was proven: every pair is checked on the first step.
    if (version >= 5) in.vec(s.gap);
    else s.gap.assign(s.i.size(), 0.0);
    if (s.gap.size() != s.i.size()) throw CheckpointError(in.path + ": pair gaps do not match the pair list");
    // Before v6 no support was reused: the caches start empty (and fill on the first step).
    if (version >= 6) in.vec(s.cache);
    else s.cache.clear();
    w.all_spheres_ = w.shapes.all_spheres();
    w.refresh_shape_columns();  // derived from p.shape and the shape table, not saved
    if (w.uses_support_cache() && s.cache.size() != s.i.size()) s.cache.assign(s.i.size(), contact::SupportCache{});
    if (!w.uses_support_cache()) s.cache.clear();
    in.vec(w.x_at_build_); in.vec(w.wall_at_build_); in.vec(w.radius_at_build_); in.vec(w.off_); in.vec(w.ref_);
    in.pod(w.rebuilds_since_sort_);
    in.pod(w.skin_);
    if (version >= 6) {
      in.pod(w.stats);
    } else {
      // The counters before v6: the same fields without the reuse ones.
      struct {
        std::int64_t touching_pairs, wall_contacts, narrow_calls, support_calls, rebuilds, sorts;
        std::int64_t total_narrow_calls, total_support_calls, total_touching, steps;
      } v5{};
      in.pod(v5);
      w.stats = StepStats{};
      w.stats.touching_pairs = v5.touching_pairs, w.stats.wall_contacts = v5.wall_contacts;
      w.stats.narrow_calls = v5.narrow_calls, w.stats.support_calls = v5.support_calls;
      w.stats.rebuilds = v5.rebuilds, w.stats.sorts = v5.sorts;
      w.stats.total_narrow_calls = v5.total_narrow_calls, w.stats.total_support_calls = v5.total_support_calls;
      w.stats.total_touching = v5.total_touching, w.stats.steps = v5.steps;
    }
    // Before v7 no wall support was reused: the caches start empty (and fill on the first step).
    PlaneContacts& pc = w.plane_contacts;
    if (version >= 7) in.vec(pc.cache);
    else pc.cache.clear();
    const std::size_t nplane = w.walls.size() * w.p.size();
    if (w.uses_support_cache() && pc.cache.size() != nplane) pc.cache.assign(nplane, contact::PlaneCache{});
    if (!w.uses_support_cache()) pc.cache.clear();
    // Before v8 nothing was carried: every touching pair is solved on the first step. A scene
    // that turned the carry on or off since keeps its pairs' other state.
    if (version >= 8) in.vec(s.carry);
    else s.carry.clear();
    if (w.uses_carry() && s.carry.size() != s.i.size()) s.carry.assign(s.i.size(), CarriedContact{});
    if (!w.uses_carry()) s.carry.clear();
    // The stage's effects attach, then read their own state back.
    sim.begin_stage(sim.stage_index);
    w.opt.dt = dt;
    std::uint64_t nf = 0;
    in.pod(nf);
    const auto fx = sim.effects_of(sim.stage_index);
    if (nf != fx.size()) throw CheckpointError(in.path + ": the stage's effects differ from the scene");
    for (Effect* e : fx) {
      std::string name, blob;
      in.str(name);
      in.str(blob);
      if (name != e->name()) throw CheckpointError(in.path + ": effect '" + name + "' where the scene has '" + e->name() + "'");
      std::istringstream bs(blob);
      e->load(bs);
    }
    std::string out_record;
    if (version >= 2) in.str(out_record);
    if (outputs) *outputs = std::move(out_record);
    in.is.read(magic, 8);
    in.check();
    if (std::memcmp(magic, kMagic, 8) != 0) throw CheckpointError(in.path + ": corrupt checkpoint (bad trailer)");
  }
};

void save_checkpoint(const std::string& path, const Simulation& sim, std::uint64_t scene_hash,
                     const std::string& outputs) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) throw CheckpointError(tmp + ": cannot write");
    Out o{os};
    CheckpointIO::write(o, sim, scene_hash, outputs);
    os.flush();
    if (!os) throw CheckpointError(tmp + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw CheckpointError(path + ": cannot rename the checkpoint into place: " + ec.message());
}

void load_checkpoint(const std::string& path, Simulation& sim, std::uint64_t scene_hash,
                     std::string* outputs, std::vector<std::string>* notes, ResumeNumerics numerics) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw CheckpointError(path + ": cannot open");
  In in{is, path};
  CheckpointIO::read(in, sim, scene_hash, outputs, notes, numerics);
}

}  // namespace grains::dem
