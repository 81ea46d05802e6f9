#include "grains/checkpoint/checkpoint.h"
#include "grains/shape/output_file.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace grains::dem {

namespace {
constexpr char kMagic[8] = {'G', 'R', 'N', 'S', 'C', 'K', 'P', 'T'};
// The first version that ends in a checksum of everything before it.
constexpr std::uint32_t kFirstChecksummed = 10;

// A 64-bit checksum of the bytes, 8 at a time, in xxHash64's round structure. Each round is
// a bijection of the running value for a given word and of the word for a given value, so
// any change confined to one 8-byte word (any number of flipped bits in it) always changes
// the result, and wider damage goes unseen with odds of about 2^-64.
std::uint64_t checksum64(const char* data, std::size_t n) {
  constexpr std::uint64_t P1 = 0x9E3779B185EBCA87ull, P2 = 0xC2B2AE3D27D4EB4Full, P3 = 0x165667B19E3779F9ull,
                          P4 = 0x85EBCA77C2B2AE63ull;
  auto rotl = [](std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); };
  std::uint64_t h = P3 ^ (static_cast<std::uint64_t>(n) * P1);
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    std::uint64_t w;
    std::memcpy(&w, data + k, 8);
    h ^= rotl(w * P2, 31) * P1;
    h = rotl(h, 27) * P1 + P4;
  }
  for (; k < n; ++k) {
    h ^= static_cast<std::uint64_t>(static_cast<unsigned char>(data[k])) * P3;
    h = rotl(h, 11) * P1;
  }
  h ^= h >> 33;
  h *= P2;
  h ^= h >> 29;
  h *= P3;
  h ^= h >> 32;
  return h;
}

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

// Reads from the whole file in memory: every count is checked against the bytes left
// before anything is allocated for it, so a damaged count is an error, never a huge
// allocation or a read past the end.
struct In {
  const char* p;
  std::size_t left;
  std::string path;
  [[noreturn]] void fail(const std::string& what) const { throw CheckpointError(path + ": " + what); }
  void bytes(void* to, std::size_t n) {
    if (n > left) fail("truncated checkpoint (" + std::to_string(n) + " bytes wanted, " + std::to_string(left) + " left)");
    std::memcpy(to, p, n);
    p += n;
    left -= n;
  }
  template <class T>
  void pod(T& v) {
    bytes(&v, sizeof v);
  }
  template <class T>
  void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (n > left / sizeof(T))
      fail("corrupt checkpoint (an array of " + std::to_string(n) + " elements of " + std::to_string(sizeof(T)) +
           " bytes, with " + std::to_string(left) + " bytes left in the file)");
    v.resize(n);
    if (n) bytes(v.data(), n * sizeof(T));
  }
  void str(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    if (n > left) fail("corrupt checkpoint (a string of " + std::to_string(n) + " bytes, with " + std::to_string(left) + " left)");
    s.assign(p, n);
    p += n;
    left -= n;
  }
  // A count of items of at least `min_bytes` each, bounded by the bytes left.
  std::uint64_t count(std::size_t min_bytes, const char* what) {
    std::uint64_t n = 0;
    pod(n);
    if (n > left / min_bytes) fail("corrupt checkpoint (" + std::to_string(n) + " " + what + ")");
    return n;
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
  // A store's columns are written and read in sections, one per checkpoint version that first
  // saved some of them (ColumnInfo::saved_since), at the place in the file that version put
  // them. The sections walk the store's one column list; `done` records which were written,
  // so that a column of a section the writer does not write is an error, not a silent gap.
  template <class Store>
  static void write_section(Out& o, const Store& s, std::uint32_t since, std::vector<std::uint32_t>& done) {
    s.for_each_column([&](const ColumnInfo& c, const auto& col) {
      if (c.saved_since == since) o.vec(col);
    });
    done.push_back(since);
  }
  template <class Store>
  static void check_written(const Store& s, const std::vector<std::uint32_t>& done, const char* store) {
    s.for_each_column([&](const ColumnInfo& c, const auto&) {
      if (c.saved_since != 0 && std::find(done.begin(), done.end(), c.saved_since) == done.end())
        throw std::logic_error(std::string("checkpoint: the ") + store + " column '" + c.name + "' (saved since v" +
                               std::to_string(c.saved_since) + ") is in no section the writer writes");
    });
  }
  // Reads a section; a file older than the section leaves its columns as that version's run
  // had them: an optional column empty, any other `rows` rows of its first value.
  template <class Store>
  static void read_section(In& in, Store& s, std::uint32_t since, std::uint32_t version, std::size_t rows) {
    s.for_each_column([&](const ColumnInfo& c, auto& col) {
      if (c.saved_since != since) return;
      if (version >= since) in.vec(col);
      else if (c.only == ColumnInfo::Always) col.assign(rows, column_fill<typename std::decay_t<decltype(col)>::value_type>());
      else col.clear();
    });
  }
  // Checks that section `since`'s columns have `rows` rows (an optional one: 0 or `rows`).
  template <class Store>
  static void check_rows(const In& in, const Store& s, std::uint32_t since, std::size_t rows, const char* store) {
    s.for_each_column([&](const ColumnInfo& c, const auto& col) {
      if (c.saved_since != since || col.size() == rows || (c.only != ColumnInfo::Always && col.empty())) return;
      in.fail(std::string("corrupt checkpoint (") + store + " column '" + c.name + "' of " + std::to_string(col.size()) +
              " rows, not " + std::to_string(rows) + ")");
    });
  }

  // w: the whole world in id order (World::gathered), whatever the ranks the run is on.
  static void write(Out& o, const Simulation& sim, const World& w, std::uint64_t hash, const std::string& outputs) {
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
    o.pod(static_cast<std::uint64_t>(w.shapes_.size()));
    for (const ShapeEntry& e : w.shapes_.entries) {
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
    std::vector<std::uint32_t> p_done, pair_done, plane_done;
    write_section(o, w.p, 1, p_done);
    o.pod(static_cast<std::uint64_t>(w.walls_.size()));
    for (const Wall& W : w.walls_) {
      o.pod(W.point); o.pod(W.normal); o.pod(W.velocity); o.pod(W.force); o.pod(W.stiffness_sum); o.pod(W.contacts);
      o.pod(W.angular_velocity); o.pod(W.centre); o.pod(W.orientation.coeffs());  // v4: a mesh's pose
    }
    write_section(o, w.pairs_, 1, pair_done);
    write_section(o, w.plane_contacts_, 1, plane_done);
    const MeshContacts& mc = w.mesh_contacts_;
    o.vec(mc.cur); o.vec(mc.count); o.pod(mc.dropped);  // v3
    write_section(o, w.pairs_, 5, pair_done);
    write_section(o, w.pairs_, 6, pair_done);
    o.vec(w.x_at_build_); o.vec(w.wall_at_build_); o.vec(w.radius_at_build_); o.vec(w.off_); o.vec(w.ref_);
    o.pod(w.rebuilds_since_sort_);
    o.pod(w.skin_);
    o.pod(w.stats);
    write_section(o, w.plane_contacts_, 7, plane_done);
    write_section(o, w.pairs_, 8, pair_done);
    check_written(w.p, p_done, "particle");
    check_written(w.pairs_, pair_done, "pair");
    check_written(w.plane_contacts_, plane_done, "plane contact");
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
    in.bytes(magic, 8);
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
    const std::uint64_t ns = in.count(sizeof(std::array<double, 8>) + sizeof(double), "shapes");
    // The scene just loaded made these shapes already (the same scene, so the same
    // generation): an entry whose parameters match is kept and only rescaled, which is the
    // same state a new one reaches (ShapeEntry depends on its parameters alone, set_scale on
    // the scale alone), without its exact bounding radius and mass integration again (half a
    // 5000-grain resume's start-up, ~8e9 instructions).
    std::vector<ShapeEntry> made = std::move(w.shapes_.entries);
    w.shapes_.entries.clear();
    w.shapes_.entries.reserve(ns);
    for (std::uint64_t k = 0; k < ns; ++k) {
      std::array<double, 8> prm{};
      double scale = 1;
      in.pod(prm);
      in.pod(scale);
      if (k < made.size() && made[k].base.params() == prm) w.shapes_.entries.push_back(std::move(made[k]));
      else w.shapes_.entries.emplace_back(PolySuperellipsoid::from_params(prm));
      w.shapes_.entries.back().set_scale(scale);
    }
    // Without a scene hash to check (a caller applying a scene's options to another run's
    // state on purpose, as bench/support_reuse.cpp does) the scene's options stand.
    if (want_hash)
      apply_numerics(in.path, numerics, w.opt, notes, numerics_from == ResumeNumerics::Run, w.shapes_.all_spheres());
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
    read_section(in, p, 1, version, 0);
    // A file without a checksum (before v10) may be damaged anywhere: every index the step
    // follows is checked here, so damage is an error rather than a read out of bounds.
    const std::size_t n = p.x.size();
    check_rows(in, p, 1, n, "particle");
    for (std::size_t k = 0; k < n; ++k)
      if (p.shape[k] >= ns || p.material[k] >= nm)
        in.fail("corrupt checkpoint (particle " + std::to_string(k) + ": shape " + std::to_string(p.shape[k]) + " of " +
                std::to_string(ns) + ", material " + std::to_string(p.material[k]) + " of " + std::to_string(nm) + ")");
    std::uint64_t nw = 0;
    in.pod(nw);
    if (nw != w.walls_.size()) throw CheckpointError(in.path + ": wall count differs from the scene");
    for (Wall& W : w.walls_) {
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
    PairStore& s = w.pairs_;
    read_section(in, s, 1, version, 0);
    {
      const std::size_t np = s.i.size();
      check_rows(in, s, 1, np, "pair");
      for (std::size_t k = 0; k < np; ++k)
        if (s.i[k] >= n || s.j[k] >= n) in.fail("corrupt checkpoint (pair " + std::to_string(k) + " names a particle beyond " + std::to_string(n) + ")");
    }
    PlaneContacts& pc = w.plane_contacts_;
    read_section(in, pc, 1, version, 0);
    const std::size_t nplane = w.walls_.size() * n;
    check_rows(in, pc, 1, nplane, "plane contact");
    if (version >= 3) {
      MeshContacts& mc = w.mesh_contacts_;
      std::vector<MeshContacts::Slot> slots;
      std::vector<std::uint8_t> count;
      in.vec(slots); in.vec(count); in.pod(mc.dropped);
      if (slots.size() != mc.cur.size() || count.size() != mc.count.size())
        throw CheckpointError(in.path + ": the facet walls' contact state does not fit the scene's mesh walls");
      mc.cur.swap(slots);
      mc.count.swap(count);
    }
    // Before v5 no gap was proven: every pair is checked on the first step.
    read_section(in, s, 5, version, s.i.size());
    if (s.gap.size() != s.i.size()) throw CheckpointError(in.path + ": pair gaps do not match the pair list");
    // Before v6 no support was reused: the caches start empty (and fill on the first step).
    read_section(in, s, 6, version, s.i.size());
    w.all_spheres_ = w.shapes_.all_spheres();
    w.refresh_shape_columns();  // derived from p.shape and the shape table, not saved
    if (w.uses_support_cache() && s.cache.size() != s.i.size()) s.cache.assign(s.i.size(), contact::SupportCache{});
    if (!w.uses_support_cache()) s.cache.clear();
    in.vec(w.x_at_build_); in.vec(w.wall_at_build_); in.vec(w.radius_at_build_); in.vec(w.off_); in.vec(w.ref_);
    {
      bool ok = w.x_at_build_.size() == n && w.radius_at_build_.size() == n &&
                w.off_.size() == n + 1 && w.off_.front() == 0 && w.off_.back() == w.ref_.size();
      for (std::size_t k = 0; ok && k < n; ++k) ok = w.off_[k] <= w.off_[k + 1];
      for (std::size_t e = 0; ok && e < w.ref_.size(); ++e) ok = (w.ref_[e] >> 1) < s.i.size();
      if (!ok) in.fail("corrupt checkpoint (the neighbour list's particle index does not fit its pairs)");
    }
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
    read_section(in, pc, 7, version, nplane);
    if (w.uses_support_cache() && pc.cache.size() != nplane) pc.cache.assign(nplane, contact::PlaneCache{});
    if (!w.uses_support_cache()) pc.cache.clear();
    // Before v8 nothing was carried: every touching pair is solved on the first step. A scene
    // that turned the carry on or off since keeps its pairs' other state.
    read_section(in, s, 8, version, s.i.size());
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
    in.bytes(magic, 8);
    if (std::memcmp(magic, kMagic, 8) != 0) throw CheckpointError(in.path + ": corrupt checkpoint (bad trailer)");
    if (in.left != 0) in.fail("corrupt checkpoint (" + std::to_string(in.left) + " bytes after the trailer)");
  }
};

void save_checkpoint(const std::string& path, const Simulation& sim, std::uint64_t scene_hash,
                     const std::string& outputs) {
  // The whole world with its grains in id order: the same checkpoint from any number of
  // ranks, and from a run whose grains were sorted in space or not. Rank 0 writes it.
  const World whole = sim.world.gathered();
  Comm* comm = sim.world.comm();
  std::string error;
  if (!comm || comm->rank() == 0) {
    std::ostringstream buf;
    Out o{buf};
    CheckpointIO::write(o, sim, whole, scene_hash, outputs);
    std::string bytes = std::move(buf).str();
    const std::uint64_t sum = checksum64(bytes.data(), bytes.size());
    bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
    try {
      write_file_atomically(path, bytes);
    } catch (const OutputError& e) {
      error = e.what();
    }
  }
  if (comm && comm->size() > 1) {  // every rank fails alike
    std::vector<char> b(error.begin(), error.end());
    comm->broadcast(b, 0);
    error.assign(b.begin(), b.end());
  }
  if (!error.empty()) throw CheckpointError(error);
}

void load_checkpoint(const std::string& path, Simulation& sim, std::uint64_t scene_hash,
                     std::string* outputs, std::vector<std::string>* notes, ResumeNumerics numerics) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw CheckpointError(path + ": cannot open");
  std::string bytes{std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
  if (is.bad()) throw CheckpointError(path + ": read failed");
  constexpr std::size_t kHead = sizeof kMagic + sizeof(std::uint32_t);
  std::size_t body = bytes.size();
  if (bytes.size() >= kHead && std::memcmp(bytes.data(), kMagic, sizeof kMagic) == 0) {
    std::uint32_t version = 0;
    std::memcpy(&version, bytes.data() + sizeof kMagic, sizeof version);
    // The whole payload is checked before any of it is read: a damaged file is refused
    // before it has touched the simulation (or, through it, the run's outputs).
    if (version >= kFirstChecksummed && version <= kCheckpointVersion) {
      std::uint64_t stored = 0;
      if (bytes.size() < kHead + sizeof stored)
        throw CheckpointError(path + ": truncated checkpoint (" + std::to_string(bytes.size()) + " bytes)");
      body = bytes.size() - sizeof stored;
      std::memcpy(&stored, bytes.data() + body, sizeof stored);
      if (checksum64(bytes.data(), body) != stored)
        throw CheckpointError(path + ": damaged checkpoint: its checksum does not match its " + std::to_string(body) +
                              " bytes (flipped bits or a truncated or extended file); not resumed");
    }
  }
  if (sim.world.distributed())
    throw std::logic_error("load_checkpoint: the world is distributed already (resume first, then World::distribute)");
  In in{bytes.data(), body, path};
  try {
    CheckpointIO::read(in, sim, scene_hash, outputs, notes, numerics);
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    // What the state's own constructors refuse (a shape's parameters, an effect's state).
    throw CheckpointError(path + ": corrupt checkpoint (" + e.what() + ")");
  }
}

}  // namespace grains::dem
