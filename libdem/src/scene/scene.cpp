// Scene reader: TOML -> Simulation. Parsing lives only here; effects and the world take
// plain option structs. Every table is read through Tab, which remembers the keys it was
// asked for, so that any other key is reported (with its line) as unknown.
#include "grains/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "grains/dem/mesh_wall.h"
#include "grains/dem/placement.h"
#include "grains/library/generate.h"
#include "grains/library/library.h"
#include "grains/scene/twin.h"
#include "grains/shape/validate.h"

namespace grains::dem {

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

namespace {

// One scene's particle budget: the engine's indices are 32-bit, and a count this large is a
// typo far more often than a plan. Memory per particle (its columns, shape, neighbour pairs
// with their cached contact state, output buffers): the peak resident size of a 5000-grain
// poly-superellipsoid consolidation over its grain count, doubled for the pairs of a dense
// packing, so that a scene the machine cannot hold is refused before it is built rather
// than after minutes of allocation.
constexpr double kMaxParticles = 1e7;
constexpr std::uint64_t kBytesPerParticle = 16384;

std::string box_text(const Vec3& lo, const Vec3& hi) {
  std::ostringstream o;
  o << "min = [" << lo.x() << ", " << lo.y() << ", " << lo.z() << "], max = [" << hi.x() << ", " << hi.y() << ", " << hi.z()
    << "]";
  return o.str();
}

struct Ctx {
  std::string file;
  std::filesystem::path base;
};

std::string where(const Ctx& c, const toml::source_region& r) {
  std::ostringstream o;
  o << c.file;
  if (r.begin.line > 0) o << ":" << r.begin.line << ":" << r.begin.column;
  return o.str();
}

[[noreturn]] void fail(const Ctx& c, const toml::source_region& r, const std::string& key, const std::string& msg) {
  throw SceneError(where(c, r) + ": " + key + ": " + msg);
}

// A table being read: every key asked for is marked used; finish() reports the others.
class Tab {
 public:
  Tab(const Ctx& c, const toml::table& t, std::string path) : c_(c), t_(t), path_(std::move(path)) {}
  const Ctx& ctx() const { return c_; }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  const toml::source_region& region() const { return t_.source(); }
  bool has(const std::string& k) const { return t_.contains(k); }
  const toml::node* peek(const std::string& k) const { return t_.get(k); }
  const toml::node* node(const std::string& k) {
    used_.insert(k);
    return t_.get(k);
  }
  [[noreturn]] void bad(const std::string& k, const std::string& msg) {
    const toml::node* n = t_.get(k);
    fail(c_, n ? n->source() : t_.source(), key(k), msg);
  }
  double num(const std::string& k, std::optional<double> def = {}) {
    const toml::node* n = node(k);
    if (!n) {
      if (!def) fail(c_, t_.source(), key(k), "missing (a number is required)");
      return *def;
    }
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
      if (!std::isfinite(*v)) bad(k, "must be finite");
      return *v;
    }
    bad(k, std::string("expected a number, got ") + type_name(*n));
  }
  double positive(const std::string& k, std::optional<double> def = {}) {
    const double v = num(k, def);
    if (!(v > 0)) bad(k, "= " + fmt(v) + " must be > 0");
    return v;
  }
  double nonneg(const std::string& k, std::optional<double> def = {}) {
    const double v = num(k, def);
    if (!(v >= 0)) bad(k, "= " + fmt(v) + " must be >= 0");
    return v;
  }
  std::int64_t integer(const std::string& k, std::optional<std::int64_t> def = {}) {
    const toml::node* n = node(k);
    if (!n) {
      if (!def) fail(c_, t_.source(), key(k), "missing (an integer is required)");
      return *def;
    }
    if (!n->is_integer()) bad(k, std::string("expected an integer, got ") + type_name(*n));
    return *n->value<std::int64_t>();
  }
  bool boolean(const std::string& k, bool def) {
    const toml::node* n = node(k);
    if (!n) return def;
    if (!n->is_boolean()) bad(k, std::string("expected true or false, got ") + type_name(*n));
    return *n->value<bool>();
  }
  std::string str(const std::string& k, std::optional<std::string> def = {}) {
    const toml::node* n = node(k);
    if (!n) {
      if (!def) fail(c_, t_.source(), key(k), "missing (a string is required)");
      return *def;
    }
    if (!n->is_string()) bad(k, std::string("expected a string, got ") + type_name(*n));
    return *n->value<std::string>();
  }
  std::string choice(const std::string& k, const std::vector<std::string>& allowed, std::optional<std::string> def = {}) {
    const std::string v = str(k, def);
    if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string all;
      for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + ("\"" + a + "\"");
      bad(k, "\"" + v + "\" is not one of " + all);
    }
    return v;
  }
  std::vector<double> numbers(const std::string& k, std::size_t min_len, std::size_t max_len) {
    const toml::node* n = node(k);
    if (!n) fail(c_, t_.source(), key(k), "missing (an array of numbers is required)");
    const toml::array* a = n->as_array();
    if (!a) bad(k, std::string("expected an array of numbers, got ") + type_name(*n));
    std::vector<double> out;
    for (const toml::node& e : *a) {
      auto v = e.value<double>();
      if (!v || !(e.is_floating_point() || e.is_integer()))
        fail(c_, e.source(), key(k), std::string("expected a number, got ") + type_name(e));
      if (!std::isfinite(*v)) fail(c_, e.source(), key(k), "must be finite");
      out.push_back(*v);
    }
    if (out.size() < min_len || out.size() > max_len) {
      std::ostringstream o;
      o << "expected " << min_len;
      if (max_len != min_len) o << " to " << max_len;
      o << " numbers, got " << out.size();
      bad(k, o.str());
    }
    return out;
  }
  Vec3 vec3(const std::string& k, std::optional<Vec3> def = {}) {
    if (!has(k)) {
      used_.insert(k);
      if (!def) fail(c_, t_.source(), key(k), "missing (an array of 3 numbers is required)");
      return *def;
    }
    const auto v = numbers(k, 3, 3);
    return {v[0], v[1], v[2]};
  }
  // One [x, y, z] or an array of them.
  std::vector<Vec3> vec3s(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) fail(c_, t_.source(), key(k), "missing ([x, y, z] or an array of them is required)");
    const toml::array* a = n->as_array();
    if (!a || a->empty() || !a->get(0)->is_array()) return {vec3(k)};
    std::vector<Vec3> out;
    for (const toml::node& e : *a) {
      const toml::array* v = e.as_array();
      if (!v || v->size() != 3) fail(c_, e.source(), key(k), "expected [x, y, z]");
      Vec3 x;
      for (int c = 0; c < 3; ++c) {
        const toml::node& xc = *v->get(c);
        const auto d = xc.value<double>();
        if (!d || !(xc.is_floating_point() || xc.is_integer()))
          fail(c_, xc.source(), key(k), std::string("expected a number, got ") + type_name(xc));
        if (!std::isfinite(*d)) fail(c_, xc.source(), key(k), "must be finite");
        x[c] = *d;
      }
      out.push_back(x);
    }
    return out;
  }
  // A number or [min, max] (uniform); returns {lo, hi}.
  std::pair<double, double> range(const std::string& k, std::optional<std::pair<double, double>> def = {}) {
    const toml::node* n = t_.get(k);
    used_.insert(k);
    if (!n) {
      if (!def) fail(c_, t_.source(), key(k), "missing (a number or [min, max] is required)");
      return *def;
    }
    if (n->is_array()) {
      const auto v = numbers(k, 2, 2);
      if (v[0] > v[1]) bad(k, "[min, max] with min > max");
      return {v[0], v[1]};
    }
    const double x = num(k);
    return {x, x};
  }
  std::vector<std::string> strings(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) fail(c_, t_.source(), key(k), "missing (a string or an array of strings is required)");
    std::vector<std::string> out;
    if (n->is_string()) {
      out.push_back(*n->value<std::string>());
      return out;
    }
    const toml::array* a = n->as_array();
    if (!a) bad(k, std::string("expected a string or an array of strings, got ") + type_name(*n));
    for (const toml::node& e : *a) {
      if (!e.is_string()) fail(c_, e.source(), key(k), std::string("expected a string, got ") + type_name(e));
      out.push_back(*e.value<std::string>());
    }
    return out;
  }
  std::optional<Tab> table(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    const toml::table* t = n->as_table();
    if (!t) bad(k, std::string("expected a table, got ") + type_name(*n));
    return Tab(c_, *t, key(k));
  }
  // [[k]] array of tables (or absent).
  std::vector<Tab> tables(const std::string& k) {
    std::vector<Tab> out;
    const toml::node* n = node(k);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) bad(k, std::string("expected an array of tables ([[") + k + "]]), got " + type_name(*n));
    int idx = 0;
    for (const toml::node& e : *a) {
      const toml::table* t = e.as_table();
      if (!t) fail(c_, e.source(), key(k), "expected tables");
      out.emplace_back(c_, *t, key(k) + "[" + std::to_string(idx++) + "]");
    }
    return out;
  }
  void finish() const {
    for (auto&& [k, v] : t_) {
      const std::string name(k.str());
      if (!used_.count(name)) fail(c_, v.source(), key(name), "unknown key");
    }
  }
  std::filesystem::path file(const std::string& k) {
    const std::string s = str(k);
    std::filesystem::path p(s);
    if (p.is_relative()) p = c_.base / p;
    if (!std::filesystem::exists(p)) bad(k, "file '" + p.string() + "' does not exist");
    return p;
  }
  static std::string fmt(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
  static const char* type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date/time";
    }
  }

 private:
  const Ctx& c_;
  const toml::table& t_;
  std::string path_;
  std::set<std::string> used_;
};

Material read_material(Tab& t, const Material& base) {
  Material m = base;
  m.name = t.str("name", base.name == "default" ? std::optional<std::string>() : std::optional<std::string>(base.name));
  m.density = t.positive("density", base.density);
  // The supported range of docs/shape.md: with the shapes' own range, every grain's mass and
  // inertia stay representable.
  if (!(m.density >= validate::kDensity.lo && m.density <= validate::kDensity.hi))
    t.bad("density", "= " + Tab::fmt(m.density) + " is outside the supported range [" + Tab::fmt(validate::kDensity.lo) +
                         ", " + Tab::fmt(validate::kDensity.hi) + "]");
  m.kn = t.positive("kn", base.kn);
  m.kt = t.nonneg("kt", base.kt);
  m.friction = t.nonneg("friction", base.friction);
  m.rolling_friction = t.nonneg("rolling_friction", base.rolling_friction);
  m.restitution = t.num("restitution", base.restitution);
  if (!(m.restitution > 0 && m.restitution <= 1)) t.bad("restitution", "= " + Tab::fmt(m.restitution) + " must be in (0, 1]");
  m.youngs = t.nonneg("youngs", base.youngs);
  m.poisson = t.num("poisson", base.poisson);
  if (!(m.poisson > -1 && m.poisson < 0.5)) t.bad("poisson", "= " + Tab::fmt(m.poisson) + " must be in (-1, 0.5)");
  t.finish();
  return m;
}

// An [[effects]] table as the engine's OptionReader: the effect reads its own keys, with
// the same messages (FILE:LINE:COL, key, value) and unknown-key check as every other table.
class TableOptions final : public OptionReader {
 public:
  TableOptions(Tab& t, std::string type) : t_(t), type_(std::move(type)) {}
  bool has(const std::string& k) const override { return t_.has(k); }
  bool is_array(const std::string& k) const override {
    const toml::node* n = t_.peek(k);
    return n && n->is_array();
  }
  double number(const std::string& k, std::optional<double> def) override { return t_.num(k, def); }
  std::int64_t integer(const std::string& k, std::optional<std::int64_t> def) override { return t_.integer(k, def); }
  bool boolean(const std::string& k, bool def) override { return t_.boolean(k, def); }
  std::string string(const std::string& k, std::optional<std::string> def) override { return t_.str(k, def); }
  std::string choice(const std::string& k, const std::vector<std::string>& allowed,
                     std::optional<std::string> def) override {
    return t_.choice(k, allowed, def);
  }
  Vec3 vec3(const std::string& k, std::optional<Vec3> def) override { return t_.vec3(k, def); }
  std::vector<double> numbers(const std::string& k, std::size_t lo, std::size_t hi) override { return t_.numbers(k, lo, hi); }
  std::vector<std::string> strings(const std::string& k) override { return t_.strings(k); }
  std::vector<Vec3> vec3s(const std::string& k) override { return t_.vec3s(k); }
  [[noreturn]] void bad(const std::string& k, const std::string& msg) override {
    if (k.empty()) fail(t_.ctx(), t_.region(), t_.key("type = " + type_), msg);
    t_.bad(k, msg);
  }

 private:
  Tab& t_;
  std::string type_;
};

std::unique_ptr<Effect> read_effect(Tab& t) {
  const std::string type = t.choice("type", effect_keys());
  TableOptions options(t, type);
  std::unique_ptr<Effect> e = find_effect(type)(options);
  t.finish();
  return e;
}

struct ShapeGen {
  enum class Kind { Sphere, Poly, Fixed, Library } kind = Kind::Sphere;
  std::pair<double, double> radius{0.05, 0.05};
  library::ShapeIntervals poly;  // Poly: the library's eq. 37 generator
  std::optional<std::pair<double, double>> diameter;  // equivalent diameter, rescales
  std::optional<library::SieveCurve> sieve;           // or sampled from a sieve curve
  std::array<double, 8> params{};
  std::vector<PolySuperellipsoid> library;
  bool library_random = true;
  std::pair<double, double> scale{1, 1};
};

double uniform(std::mt19937_64& rng, const std::pair<double, double>& r) {
  if (r.first == r.second) return r.first;
  return std::uniform_real_distribution<double>(r.first, r.second)(rng);
}

PolySuperellipsoid make_shape(const ShapeGen& g, std::mt19937_64& rng, std::size_t k) {
  PolySuperellipsoid s = PolySuperellipsoid::sphere(1);
  switch (g.kind) {
    case ShapeGen::Kind::Sphere: s = PolySuperellipsoid::sphere(uniform(rng, g.radius)); break;
    case ShapeGen::Kind::Fixed: s = PolySuperellipsoid::from_params(g.params); break;
    case ShapeGen::Kind::Library: {
      const std::size_t idx = g.library_random
                                  ? std::uniform_int_distribution<std::size_t>(0, g.library.size() - 1)(rng)
                                  : k % g.library.size();
      s = g.library[idx];
      break;
    }
    case ShapeGen::Kind::Poly:
      s = library::draw_shape(g.poly, [&](const library::Interval& i) { return uniform(rng, {i.lo, i.hi}); });
      break;
  }
  double f = uniform(rng, g.scale);
  if (g.diameter || g.sieve) {
    const double d = g.sieve ? g.sieve->sample(std::uniform_real_distribution<double>(0, 1)(rng)) : uniform(rng, *g.diameter);
    const double deq = library::equivalent_diameter(mass_properties(s).volume);
    f *= d / deq;
  }
  if (f != 1) {
    auto r = s.radii();
    for (double& v : r) v *= f;
    s = PolySuperellipsoid(r, s.e1(), s.e2());
  }
  return s;
}

// A [[particles]] block read and its shapes generated; placed once the walls are known.
struct Pending {
  const Ctx* ctx = nullptr;
  toml::source_region region_src;
  std::string key;
  std::vector<PolySuperellipsoid> shapes;
  double volume = 0;  // at full scale
  std::optional<std::pair<Vec3, Vec3>> region;
  std::optional<double> volume_fraction;
  toml::source_region inside_src;
  PlacementOptions place;  // lo, hi: the block's region, or the box's or domain's once known
  bool poses = false;           // placement = "poses": the library's grains at their poses
  std::vector<TwinGrain> twin;
  std::string twin_library;
};

// The grains' sizes: `diameter` (number or [min, max], uniform) or `sieve`, a sieve curve
// file (percent passing against equivalent diameter, read by library::read_sieve_curve;
// path relative to the scene) with `by_mass` (default true: sieve practice, percent of the
// mass; false: percent of the grains). Both rescale every shape to its sampled diameter.
void read_sizes(Tab& t, ShapeGen& g) {
  if (t.has("diameter")) {
    g.diameter = t.range("diameter");
    if (!(g.diameter->first > 0)) t.bad("diameter", "must be > 0");
  }
  if (t.has("sieve")) {
    if (g.diameter) t.bad("sieve", "give either diameter or sieve, not both");
    const auto path = t.file("sieve");
    const bool by_mass = t.boolean("by_mass", true);
    try {
      g.sieve = library::read_sieve_curve(path.string(), by_mass);
    } catch (const std::exception& e) {
      t.bad("sieve", e.what());
    }
  } else if (t.has("by_mass")) {
    t.bad("by_mass", "only meaningful with sieve");
  }
}

// placement = "poses" (the digital twin of a CT specimen, docs/ct.md): every grain of a
// library from grains ct at its recorded pose and size (twin.h); `scale` multiplies shapes and
// positions alike (units), `initial_scale` shrinks the grains about their mass centres.
Pending read_twin_block(Tab& t, Pending& pb, int mat, std::optional<double>& initial_scale) {
  (void)t.str("placement");
  for (const char* k : {"count", "diameter", "sieve", "by_mass", "pick", "shape", "region", "lattice", "orientation",
                        "volume_fraction", "void_ratio", "overlap", "inside", "max_attempts", "seed", "velocity"})
    if (t.has(k))
      t.bad(k, "not with placement = \"poses\" (every grain of the library at its recorded pose and size, at rest)");
  if (!t.has("library")) fail(t.ctx(), t.region(), t.key("library"), "missing (placement = \"poses\" places a library's grains)");
  const auto path = t.file("library");
  double scale = 1;
  if (t.has("scale")) {
    if (t.peek("scale")->is_array()) t.bad("scale", "with placement = \"poses\" a single number (one unit for the whole specimen)");
    scale = t.positive("scale");
  }
  try {
    pb.twin = twin_grains(library::read_library(path.string()), path.string(), scale);
  } catch (const std::exception& e) {
    t.bad("library", e.what());
  }
  const double s0 = t.positive("initial_scale", 1.0);
  if (initial_scale && *initial_scale != s0)
    t.bad("initial_scale", "every [[particles]] block must use the same initial_scale (shapes scale together)");
  initial_scale = s0;
  t.finish();
  pb.place.material = static_cast<std::uint32_t>(mat);
  pb.poses = true;
  pb.twin_library = path.string();
  pb.place.initial_scale = s0;
  for (const TwinGrain& g : pb.twin) pb.volume += mass_properties(g.shape).volume;
  return pb;
}

Pending read_particles(Tab& t, World& w, std::mt19937_64& rng, std::optional<double>& initial_scale) {
  Pending pb;
  pb.ctx = &t.ctx();
  pb.region_src = t.region();
  pb.key = t.key("");
  ShapeGen g;
  const int mat = [&] {
    const std::string name = t.str("material", w.materials.materials.size() == 1 ? std::optional<std::string>(w.materials.materials[0].name) : std::nullopt);
    const int m = w.materials.find(name);
    if (m < 0) t.bad("material", "no material named '" + name + "'");
    return m;
  }();
  if (const toml::node* pl = t.peek("placement"); pl && pl->value<std::string>() == std::string("poses"))
    return read_twin_block(t, pb, mat, initial_scale);
  if (t.has("library")) {
    g.kind = ShapeGen::Kind::Library;
    const auto path = t.file("library");
    try {
      const library::Library lib = library::read_library(path.string());
      for (const auto& pp : lib.particles) g.library.push_back(pp.shape);
    } catch (const std::exception& e) {
      t.bad("library", e.what());
    }
    if (g.library.empty()) t.bad("library", "the library has no particles");
    g.library_random = t.choice("pick", {"random", "cycle"}, "random") == "random";
    read_sizes(t, g);
    if (t.has("shape")) t.bad("shape", "give either library or shape, not both");
  } else {
    auto st = t.table("shape");
    if (!st) fail(t.ctx(), t.region(), t.key("shape"), "missing (a shape table or a library file is required)");
    const std::string kind = st->choice("kind", {"sphere", "poly_superellipsoid", "superellipsoid", "ellipsoid", "params"});
    auto positive_range = [&](const char* k, std::pair<double, double> def) {
      auto r = st->range(k, def);
      if (!(r.first > 0)) st->bad(k, "must be > 0");
      return r;
    };
    if (kind == "sphere") {
      g.kind = ShapeGen::Kind::Sphere;
      g.radius = positive_range("radius", {0.05, 0.05});
    } else if (kind == "params") {
      g.kind = ShapeGen::Kind::Fixed;
      const auto v = st->numbers("params", 8, 8);
      std::copy(v.begin(), v.end(), g.params.begin());
      try {
        (void)PolySuperellipsoid::from_params(g.params);
      } catch (const std::exception& e) {
        st->bad("params", e.what());
      }
    } else {
      g.kind = ShapeGen::Kind::Poly;
      auto interval = [](std::pair<double, double> r) { return library::Interval{r.first, r.second}; };
      library::ShapeIntervals& d = g.poly;
      if (kind != "ellipsoid") {
        d.e1 = interval(st->range("e1", std::pair{1.0, 1.0}));
        d.e2 = interval(st->range("e2", std::pair{1.0, 1.0}));
        for (auto [k, e] : {std::pair{"e1", d.e1}, std::pair{"e2", d.e2}})
          if (!(e.lo > 0 && e.hi < 2)) st->bad(k, "must lie in (0, 2)");
      }
      const auto lx = positive_range("lx", {0.1, 0.1});
      d.length[0] = interval(lx);
      for (int a = 1; a < 3; ++a) {
        const std::string axis = a == 1 ? "ly" : "lz";
        d.ratio[a] = st->has(axis + "_ratio");
        d.length[a] = interval(d.ratio[a] ? positive_range((axis + "_ratio").c_str(), {1, 1}) : positive_range(axis.c_str(), lx));
      }
      if (kind == "poly_superellipsoid") {
        const char* keys[3] = {"ex", "ey", "ez"};
        for (int a = 0; a < 3; ++a) d.eccentricity[a] = interval(st->range(keys[a], std::pair{0.5, 0.5}));
        for (int a = 0; a < 3; ++a)
          if (!(d.eccentricity[a].lo > 0 && d.eccentricity[a].hi < 1)) st->bad(keys[a], "eccentricity must lie in (0, 1)");
      }
    }
    read_sizes(*st, g);
    st->finish();
  }
  if (t.has("scale")) {
    g.scale = t.range("scale");
    if (!(g.scale.first > 0)) t.bad("scale", "must be > 0");
  }
  const double s0 = t.positive("initial_scale", 1.0);
  if (initial_scale && *initial_scale != s0)
    t.bad("initial_scale", "every [[particles]] block must use the same initial_scale (shapes scale together)");
  initial_scale = s0;

  if (auto r = t.table("region")) {
    const Vec3 lo = r->vec3("min"), hi = r->vec3("max");
    if (!((hi - lo).minCoeff() > 0)) r->bad("max", "region max must exceed min on every axis");
    r->finish();
    pb.region = std::pair{lo, hi};
  }
  PlacementOptions& po = pb.place;
  const std::string placement = t.choice("placement", {"lattice", "random", "poses"}, "random");
  po.layout = placement == "lattice" ? PlacementOptions::Layout::Lattice : PlacementOptions::Layout::Random;
  po.random_orientation = t.choice("orientation", {"random", "identity"}, "random") == "random";
  po.velocity = t.vec3("velocity", Vec3::Zero());
  po.overlap = t.boolean("overlap", false);
  if (t.has("inside")) {
    pb.inside_src = t.node("inside")->source();
    po.inside = t.str("inside");
    if (po.inside.empty()) t.bad("inside", "expected the name of a mesh wall");
  }
  po.attempts = t.integer("max_attempts", 2000);
  if (t.has("seed")) rng.seed(static_cast<std::uint64_t>(t.integer("seed")));

  std::int64_t count = -1;
  double target_volume = -1;
  if (t.has("count")) {
    count = t.integer("count");
    if (count <= 0) t.bad("count", "must be > 0");
  }
  if (t.has("volume_fraction") || t.has("void_ratio")) {
    if (count >= 0) t.bad(t.has("volume_fraction") ? "volume_fraction" : "void_ratio", "give count or a volume fraction/void ratio, not both");
    double vf;
    if (t.has("volume_fraction")) {
      vf = t.num("volume_fraction");
      if (!(vf > 0 && vf < 1)) t.bad("volume_fraction", "must lie in (0, 1)");
    } else {
      const double e = t.positive("void_ratio");
      vf = 1 / (1 + e);
    }
    pb.volume_fraction = vf;
    if (!pb.region) t.bad(t.has("volume_fraction") ? "volume_fraction" : "void_ratio", "needs a region (the box is not known yet)");
    const Vec3 d = pb.region->second - pb.region->first;
    target_volume = vf * d.x() * d.y() * d.z();
  }
  std::array<long, 3> dims{0, 0, 0};
  if (placement == "lattice") {
    const auto v = t.numbers("lattice", 3, 3);
    for (int a = 0; a < 3; ++a) {
      if (v[a] < 1 || v[a] != std::floor(v[a]) || v[a] > kMaxParticles)
        t.bad("lattice", "expected three positive integers, at most " + Tab::fmt(kMaxParticles) + " each");
      dims[a] = static_cast<long>(v[a]);
    }
    const std::int64_t cells = dims[0] * dims[1] * dims[2];
    if (count < 0 && target_volume < 0) count = cells;
    if (count > cells) t.bad("count", "more particles than lattice sites (" + std::to_string(cells) + ")");
  } else if (count < 0 && target_volume < 0) {
    fail(t.ctx(), t.region(), t.key("count"), "missing (give count, volume_fraction or void_ratio)");
  }
  t.finish();

  // Generate shapes first (by count or until the target volume, at full scale). The number
  // of particles is known (count) or estimated from the first shapes' mean volume (a
  // volume fraction) and refused before anything large is allocated, naming the key that
  // set it.
  const std::string count_key = count >= 0 || target_volume < 0 ? (t.has("count") ? "count" : "lattice")
                                : (t.has("volume_fraction") ? "volume_fraction" : "void_ratio");
  const std::string count_value = count_key == "count" || count_key == "lattice"
                                      ? std::to_string(count)
                                      : Tab::fmt(t.num(count_key));
  auto refuse_count = [&](double n) {
    const std::string what = "needs about " + Tab::fmt(n) + " particles";
    if (n > kMaxParticles)
      fail(t.ctx(), t.region(), t.key(count_key), "= " + count_value + " " + what + ", more than the " +
                                                     Tab::fmt(kMaxParticles) + " one scene may hold");
    try {
      validate::memory(validate::times(kBytesPerParticle, static_cast<std::uint64_t>(n)), t.key(count_key), count_value);
    } catch (const InputError& e) {
      fail(t.ctx(), t.region(), t.key(count_key), std::string(e.what()) + " (" + what + ")");
    }
  };
  if (count >= 0) refuse_count(static_cast<double>(count));
  std::vector<PolySuperellipsoid> shapes;
  double vol = 0;
  for (std::size_t k = 0;; ++k) {
    if (count >= 0 && static_cast<std::int64_t>(shapes.size()) >= count) break;
    if (count < 0 && vol >= target_volume) break;
    if (count < 0 && (k == 64 || k == 4096)) refuse_count(target_volume / (vol / static_cast<double>(k)));
    PolySuperellipsoid s = make_shape(g, rng, k);
    if (k < 64) {  // the generator's bounds are the scene's: its first draws show a range error
      const std::string where = t.key("shape");
      try {
        validate::shape_params(s.radii(), s.e1(), s.e2(), where);
      } catch (const InputError& e) {
        std::string m = e.what();
        if (m.rfind(where + ": ", 0) == 0) m.erase(0, where.size() + 2);
        fail(t.ctx(), t.region(), where, m + " (a generated shape)");
      }
    }
    vol += mass_properties(s).volume;
    shapes.push_back(s);
  }
  po.material = static_cast<std::uint32_t>(mat);
  po.lattice = dims;
  po.initial_scale = s0;
  pb.shapes = std::move(shapes);
  pb.volume = vol;
  return pb;
}

void place_particles(const Pending& pb, World& w, std::mt19937_64& rng, Placer& placer, const Vec3& default_lo,
                     const Vec3& default_hi) {
  if (pb.poses) {
    const auto [lo, hi] = twin_extent(pb.twin);
    if ((lo - w.domain_lo).minCoeff() < 0 || (w.domain_hi - hi).minCoeff() < 0)
      fail(*pb.ctx, pb.region_src, pb.key + "placement",
           "the grains of '" + pb.twin_library + "' at their poses span " + box_text(lo, hi) +
               ", not inside the domain " + box_text(w.domain_lo, w.domain_hi) + " (give a [domain] that holds the specimen)");
    place_twin(w, pb.twin, pb.place.material, pb.place.initial_scale);
    return;
  }
  PlacementOptions o = pb.place;
  o.lo = pb.region ? pb.region->first : default_lo;
  o.hi = pb.region ? pb.region->second : default_hi;
  // Grains placed outside the domain leave the broad phase's grid and the walls' reach: the
  // run then explodes instead of failing here.
  if (pb.region && ((o.lo - w.domain_lo).minCoeff() < 0 || (w.domain_hi - o.hi).minCoeff() < 0))
    fail(*pb.ctx, pb.region_src, pb.key + "region",
         "region " + box_text(o.lo, o.hi) + " is not inside the domain " + box_text(w.domain_lo, w.domain_hi));
  try {
    placer.place(w, pb.shapes, o, rng);
  } catch (const PlacementError& e) {
    fail(*pb.ctx, e.option() == "inside" ? pb.inside_src : pb.region_src, pb.key + e.option(), e.what());
  }
}

// `extent`: the placed grains' exact extent when every block is placed at its poses (else
// none), for a box `around = "particles"`.
void read_walls(Tab& t, World& w, double solid_volume, const std::optional<std::pair<Vec3, Vec3>>& extent) {
  const std::string type = t.choice("type", {"plane", "box", "mesh"});
  auto material = [&] {
    const std::string name = t.str("material", w.materials.materials.size() == 1 ? std::optional<std::string>(w.materials.materials[0].name) : std::nullopt);
    const int m = w.materials.find(name);
    if (m < 0) t.bad("material", "no material named '" + name + "'");
    return static_cast<std::uint32_t>(m);
  };
  if (type == "box") {
    if (w.box) t.bad("type", "only one box per scene");
    Vec3 lo, hi;
    if (t.has("void_ratio")) {
      // A cube at the domain's lower corner holding the particles at this void ratio.
      const double e = t.positive("void_ratio");
      if (t.has("min") || t.has("max")) t.bad("void_ratio", "give min/max or void_ratio, not both");
      if (!(solid_volume > 0)) t.bad("void_ratio", "needs particles");
      lo = w.domain_lo;
      hi = lo + Vec3::Constant(std::cbrt((1 + e) * solid_volume));
    } else if (t.has("around")) {
      // The digital twin's walls: the smallest box holding the grains at their poses, grown
      // by `margin` on every side.
      (void)t.choice("around", {"particles"});
      if (t.has("min") || t.has("max")) t.bad("around", "give min/max or around, not both");
      if (!extent)
        t.bad("around", "needs every [[particles]] block placed at its poses (placement = \"poses\"): the other "
                        "placements fill the box, so it must be known first");
      const double margin = t.nonneg("margin", 0.0);
      lo = extent->first - Vec3::Constant(margin);
      hi = extent->second + Vec3::Constant(margin);
      if ((lo - w.domain_lo).minCoeff() < 0 || (w.domain_hi - hi).minCoeff() < 0)
        t.bad("around", "the box " + box_text(lo, hi) + " around the grains is not inside the domain " +
                            box_text(w.domain_lo, w.domain_hi));
    } else {
      lo = t.vec3("min");
      hi = t.vec3("max");
    }
    if (!((hi - lo).minCoeff() > 0)) t.bad("max", "box max must exceed min on every axis");
    const std::uint32_t m = material();
    Box b;
    const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
    for (int k = 0; k < 6; ++k) {
      Wall W;
      W.name = names[k];
      W.material = m;
      const int axis = k / 2;
      W.normal = Vec3::Zero();
      W.normal[axis] = k % 2 == 0 ? 1 : -1;
      W.point = k % 2 == 0 ? lo : hi;
      b.wall[k] = static_cast<int>(w.walls().size());
      w.add_wall(W);
    }
    w.box = b;
  } else if (type == "mesh") {
    // A facet wall from STL (mesh_wall.h): world = translate + scale * file coordinates.
    Wall W;
    W.kind = Wall::Kind::Mesh;
    W.name = t.str("name", "mesh" + std::to_string(w.walls().size()));
    const std::filesystem::path file = t.file("file");
    const double scale = t.positive("scale", 1.0);
    W.point = t.vec3("translate", Vec3::Zero());
    W.velocity = t.vec3("velocity", Vec3::Zero());
    W.material = material();
    std::vector<std::array<Vec3, 3>> tris;
    try {
      tris = read_stl(file.string());
    } catch (const StlError& e) {
      t.bad("file", e.what());
    }
    for (auto& tri : tris)
      for (Vec3& c : tri) c *= scale;
    std::size_t dropped = 0;
    auto mesh = std::make_shared<FacetMesh>(FacetMesh::build(tris, &dropped));
    if (mesh->tri.empty())
      t.bad("file", "'" + file.string() + "': all " + std::to_string(tris.size()) + " triangles are degenerate (zero area)");
    // A grid for placement (keeps grains off the facets); the world rebuilds it with cells
    // of a grain diameter.
    mesh->build_grid((mesh->hi() - mesh->lo()).maxCoeff() / 32);
    W.mesh = mesh;
    // Rotation about `centre` (world coordinates at t = 0; default the mesh's box centre),
    // stored in mesh coordinates (world = translate + mesh at t = 0).
    W.angular_velocity = t.vec3("angular_velocity", Vec3::Zero());
    W.centre = t.has("centre") ? Vec3(t.vec3("centre") - W.point) : Vec3(0.5 * (mesh->lo() + mesh->hi()));
    // Not a plane: the normal is unused (series.csv reports the position along z).
    W.normal = Vec3::UnitZ();
    w.add_wall(W);
  } else {
    Wall W;
    W.name = t.str("name", "plane" + std::to_string(w.walls().size()));
    W.point = t.vec3("point");
    const Vec3 n = t.vec3("normal");
    if (!(n.norm() > 0)) t.bad("normal", "must not be zero");
    W.normal = n.normalized();
    W.velocity = t.vec3("velocity", Vec3::Zero());
    W.material = material();
    w.add_wall(W);
  }
  t.finish();
}

// One "PATH=VALUE" override (see scene.h) applied to the parsed file. The new node is a
// copy without a source position (toml++ copies drop it), so a message about it names the
// file and key but no line of the file.
void apply_override(toml::table& root, const std::string& name, const std::string& set) {
  auto err = [&](const std::string& msg) { throw SceneError(name + ": override '" + set + "': " + msg); };
  const auto eq = set.find('=');
  if (eq == std::string::npos) err("expected PATH=VALUE");
  auto trim = [](std::string x) {
    const auto a = x.find_first_not_of(" \t"), b = x.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : x.substr(a, b - a + 1);
  };
  const std::string path = trim(set.substr(0, eq)), value = trim(set.substr(eq + 1));
  if (path.empty() || value.empty()) err("expected PATH=VALUE");
  toml::table parsed;
  try {
    const std::string doc = "v = " + value;
    parsed = toml::parse(std::string_view(doc), std::string_view("override"));
  } catch (const toml::parse_error& e) {
    err("VALUE is not a TOML value: " + std::string(e.description()));
  }
  const toml::node& v = *parsed.get("v");
  // Split PATH into its parent and last component: a key (table) or [N] (array element).
  const auto cut = path.find_last_of(".[");
  const std::string parent_path = cut == std::string::npos ? "" : path.substr(0, cut);
  toml::node* parent = parent_path.empty() ? &root : root.at_path(parent_path).node();
  // A top-level table the file leaves out (e.g. [contact] for `--set contact.carry_steps=8`)
  // is made empty; its key is then checked like the file's own. Deeper paths must exist.
  if (!parent && parent_path.find_first_of(".[") == std::string::npos)
    parent = root.insert_or_assign(parent_path, toml::table{}).first->second.as_table();
  if (!parent) err("no '" + parent_path + "' in the scene");
  if (cut != std::string::npos && path[cut] == '[') {
    toml::array* a = parent->as_array();
    if (!a || path.back() != ']') err("'" + parent_path + "' is not an array");
    const std::string idx = path.substr(cut + 1, path.size() - cut - 2);
    char* end = nullptr;
    const long i = std::strtol(idx.c_str(), &end, 10);
    if (idx.empty() || *end || i < 0 || static_cast<std::size_t>(i) >= a->size()) err("no element [" + idx + "]");
    a->replace(a->begin() + i, v);
  } else {
    toml::table* t = parent->as_table();
    if (!t) err("'" + parent_path + "' is not a table");
    const std::string key = cut == std::string::npos ? path : path.substr(cut + 1);
    if (key.empty()) err("empty key");
    t->insert_or_assign(key, v);
  }
}

}  // namespace

Scene load_scene_text(const std::string& text, const std::string& name, const std::string& base_dir,
                      const std::vector<std::string>& overrides) {
  Ctx ctx{name, base_dir};
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw SceneError(where(ctx, e.source()) + ": " + std::string(e.description()));
  }
  std::string hashed = text;  // a checkpoint belongs to the file and its overrides
  for (const std::string& o : overrides) {
    apply_override(root, name, o);
    hashed += "\n#set " + o;
  }
  Scene scene;
  scene.path = name;
  scene.hash = fnv1a(hashed);
  Simulation& sim = scene.sim;
  World& w = sim.world;
  Tab top(ctx, root, "");

  // Domain.
  if (auto d = top.table("domain")) {
    w.domain_lo = d->vec3("min");
    w.domain_hi = d->vec3("max");
    if (!((w.domain_hi - w.domain_lo).minCoeff() > 0)) d->bad("max", "domain max must exceed min on every axis");
    d->finish();
  } else {
    fail(ctx, root.source(), "domain", "missing ([domain] with min and max is required)");
  }

  // Materials.
  for (Tab& m : top.tables("materials")) {
    Material mat = read_material(m, Material{});
    if (w.materials.find(mat.name) >= 0) fail(ctx, m.region(), m.key("name"), "duplicate material '" + mat.name + "'");
    w.materials.materials.push_back(mat);
  }
  if (w.materials.materials.empty()) fail(ctx, root.source(), "materials", "missing (at least one [[materials]] is required)");

  // Contact law and broad phase.
  bool auto_dt = false;
  double safety = 0.2, warn_fraction = 0.5;
  if (auto c = top.table("contact")) {
    w.law.normal = c->choice("model", {"linear", "hertz"}, "linear") == "hertz" ? NormalModel::Hertz : NormalModel::Linear;
    w.law.tangential_damping = c->boolean("tangential_damping", false);
    w.opt.skin = c->nonneg("skin", 0.0);
    w.opt.broad_phase = c->choice("broad_phase", {"grid", "sap"}, "grid") == "sap" ? BroadPhaseKind::SweepAndPrune : BroadPhaseKind::Grid;
    w.opt.sort_every = static_cast<int>(c->integer("sort_every", 20));
    if (w.opt.sort_every < 0) c->bad("sort_every", "must be >= 0");
    const std::string alg = c->choice("algorithm", {"hybrid", "lm", "gjk"}, "hybrid");
    w.opt.detector.algorithm = alg == "lm" ? contact::Options::Algorithm::LM
                               : alg == "gjk" ? contact::Options::Algorithm::GJK : contact::Options::Algorithm::Hybrid;
    w.opt.detector.eps_l = c->positive("eps_l", w.opt.detector.eps_l);
    w.opt.detector.eps_m = c->positive("eps_m", w.opt.detector.eps_m);
    w.opt.detector.eps_c = c->positive("eps_c", w.opt.detector.eps_c);
    w.opt.detector.eps_t = c->nonneg("eps_t", w.opt.detector.eps_t);
    if (!(w.opt.detector.eps_t < 1)) c->bad("eps_t", "must lie in [0, 1) (a fraction of the pair's size)");
    w.opt.detector.reuse_tol = c->nonneg("reuse_tol", w.opt.detector.reuse_tol);
    if (!(w.opt.detector.reuse_tol < 1)) c->bad("reuse_tol", "must lie in [0, 1) (a fraction of the contact's depth)");
    w.opt.carry_steps = static_cast<int>(c->integer("carry_steps", w.opt.carry_steps));
    if (w.opt.carry_steps < 1 || w.opt.carry_steps > 1000) c->bad("carry_steps", "must lie in [1, 1000] (1: every contact solved every step)");
    w.opt.carry_tol = c->positive("carry_tol", w.opt.carry_tol);
    if (!(w.opt.carry_tol < 1)) c->bad("carry_tol", "must lie in (0, 1) (rad, and a fraction of the contact's depth)");
    c->finish();
  }
  if (w.law.normal == NormalModel::Hertz)
    for (const Material& m : w.materials.materials)
      if (!(m.youngs > 0)) fail(ctx, root.source(), "materials", "model = \"hertz\" needs youngs > 0 for material '" + m.name + "'");

  // Time step.
  std::optional<double> user_dt;
  if (auto t = top.table("time")) {
    if (const toml::node* n = t->node("dt"); n && n->is_string()) {
      if (*n->value<std::string>() != "auto") t->bad("dt", "expected a number or \"auto\"");
      auto_dt = true;
    } else {
      user_dt = t->positive("dt");
    }
    safety = t->positive("safety", 0.2);
    warn_fraction = t->positive("warn_fraction", 0.5);
    t->finish();
  } else {
    auto_dt = true;
  }

  // Particles' shapes, then the walls (a box may be sized from the particles' volume), then
  // placement (in the box unless a block names its region).
  std::mt19937_64 rng(12345);
  std::optional<double> initial_scale;
  std::vector<Pending> blocks;
  double solid = 0;
  for (Tab& pt : top.tables("particles")) {
    blocks.push_back(read_particles(pt, w, rng, initial_scale));
    solid += blocks.back().volume;
  }
  if (blocks.empty()) fail(ctx, root.source(), "particles", "missing (at least one [[particles]] block is required)");
  std::optional<std::pair<Vec3, Vec3>> extent;  // of the grains placed at their poses
  bool all_twin = true;
  for (const Pending& pb : blocks) {
    if (!pb.poses) {
      all_twin = false;
      continue;
    }
    const auto e = twin_extent(pb.twin);
    extent = extent ? std::pair{Vec3(extent->first.cwiseMin(e.first)), Vec3(extent->second.cwiseMax(e.second))} : e;
  }
  if (!all_twin) extent.reset();
  for (Tab& wt : top.tables("walls")) read_walls(wt, w, solid, extent);
  Vec3 region_lo = w.domain_lo, region_hi = w.domain_hi;
  if (w.box) {
    region_lo = w.box->lo(w.walls());
    region_hi = w.box->hi(w.walls());
  }
  Placer placer;
  for (const Pending& pb : blocks) place_particles(pb, w, rng, placer, region_lo, region_hi);

  // Effects of every stage.
  for (Tab& et : top.tables("effects")) sim.global_effects.push_back(read_effect(et));

  // Stages.
  for (Tab& st : top.tables("stages")) {
    Stage s;
    s.name = st.str("name", "stage" + std::to_string(sim.stages.size() + 1));
    if (st.has("dt")) s.dt = st.positive("dt");
    if (auto sc = st.table("stop")) {
      s.stop.steps = sc->integer("steps", 0);
      if (s.stop.steps < 0) sc->bad("steps", "must be >= 0");
      s.stop.time = sc->nonneg("time", 0.0);
      if (sc->has("kinetic_energy_below")) s.stop.kinetic_energy_below = sc->positive("kinetic_energy_below");
      s.stop.converged = sc->boolean("converged", false);
      s.stop.min_steps = sc->integer("min_steps", 0);
      s.stop.check_every = sc->integer("check_every", 100);
      if (s.stop.check_every <= 0) sc->bad("check_every", "must be > 0");
      sc->finish();
    }
    if (s.stop.steps == 0 && s.stop.time == 0)
      fail(ctx, st.region(), st.key("stop"), "needs steps or time (a limit that always ends the stage)");
    for (Tab& et : st.tables("effects")) s.effects.push_back(read_effect(et));
    for (Tab& mt : st.tables("materials")) {
      const std::string mname = mt.str("name");
      const int id = w.materials.find(mname);
      if (id < 0) mt.bad("name", "no material named '" + mname + "'");
      s.material_overrides.push_back(read_material(mt, w.materials.materials[id]));
    }
    st.finish();
    sim.stages.push_back(std::move(s));
  }
  if (sim.stages.empty()) fail(ctx, root.source(), "stages", "missing (at least one [[stages]] is required)");

  // Outputs.
  if (auto o = top.table("output")) {
    scene.output.dir = o->str("dir", "");
    scene.output.csv_every = o->integer("csv_every", 100);
    scene.output.vtk_every = o->integer("vtk_every", 0);
    scene.output.checkpoint_every = o->integer("checkpoint_every", 0);
    for (const char* k : {"csv_every", "vtk_every", "checkpoint_every"})
      if (o->integer(k, 0) < 0) o->bad(k, "must be >= 0");
    scene.output.vtk_contacts = o->boolean("vtk_contacts", true);
    scene.output.surface_resolution = static_cast<int>(o->integer("surface_resolution", 0));
    scene.output.progress = o->boolean("progress", true);
    o->finish();
  }
  top.finish();

  // Build.
  w.opt.dt = user_dt.value_or(1.0);  // provisional: the critical step needs masses
  try {
    w.initialise();
  } catch (const std::exception& e) {
    throw SceneError(name + ": " + e.what());
  }
  scene.critical_dt = w.critical_dt();
  // The digital twin: how far the fitted grains at their poses overlap (relax_overlaps
  // removes it, docs/ct.md).
  std::vector<TwinBlock> twins;
  std::size_t first = 0;  // the block's first particle (blocks are placed in order)
  for (const Pending& pb : blocks) {
    if (pb.poses) twins.push_back({first, &pb.twin, pb.twin_library});
    first += pb.poses ? pb.twin.size() : pb.shapes.size();
  }
  if (!twins.empty()) scene.warnings.push_back(twin_note(w, name, twins));
  if (auto_dt) {
    if (!std::isfinite(scene.critical_dt)) throw SceneError(name + ": time.dt = \"auto\" but no critical step could be estimated");
    w.opt.dt = safety * scene.critical_dt;
  } else if (*user_dt > warn_fraction * scene.critical_dt) {
    std::ostringstream o;
    o << name << ": warning: time.dt = " << *user_dt << " exceeds " << warn_fraction << " x the critical step "
      << scene.critical_dt << " (sqrt(m_min/k_max)); the run may be unstable";
    scene.warnings.push_back(o.str());
  }
  for (Stage& s : sim.stages)
    if (s.dt && *s.dt > warn_fraction * scene.critical_dt) {
      std::ostringstream o;
      o << name << ": warning: stage '" << s.name << "' dt = " << *s.dt << " exceeds " << warn_fraction
        << " x the critical step " << scene.critical_dt;
      scene.warnings.push_back(o.str());
    }
  // Check effect references (wall names, the box) now, not mid-run.
  for (std::size_t k = 0; k < sim.stages.size(); ++k) {
    try {
      for (const Effect* e : sim.effects_of(static_cast<int>(k))) e->validate(w);
    } catch (const std::exception& e) {
      throw SceneError(name + ": stages[" + std::to_string(k) + "]: " + e.what());
    }
  }
  return scene;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return load_scene_text(ss.str(), path, std::filesystem::path(path).parent_path().string(), overrides);
}

}  // namespace grains::dem
