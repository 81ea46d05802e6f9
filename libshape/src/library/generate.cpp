#include "grains/library/generate.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "grains/shape/validate.h"

namespace grains::library {
namespace {

// std::mt19937_64 is specified exactly by the
// standard, but the distributions are not; so uniforms are formed here from its raw bits.
struct Rng {
  std::mt19937_64 g;
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double uniform() { return static_cast<double>(g() >> 11) * 0x1.0p-53; }  // [0, 1)
  double in(const Interval& i) { return i.lo + (i.hi - i.lo) * uniform(); }
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(uniform() * static_cast<double>(n)); }
};

void check(const Interval& i, const char* name, double lo, double hi) {
  if (!(std::isfinite(i.lo) && std::isfinite(i.hi) && i.lo <= i.hi))
    throw LibraryError(std::string("shape distribution: ") + name + " interval [" + std::to_string(i.lo) + ", " +
                       std::to_string(i.hi) + "] is not an interval");
  if (!(i.lo >= lo && i.hi <= hi) || i.lo == 0)
    throw LibraryError(std::string("shape distribution: ") + name + " interval [" + std::to_string(i.lo) + ", " +
                       std::to_string(i.hi) + "] must lie in (" + std::to_string(lo) + ", " + std::to_string(hi) + ")");
}

nlohmann::json interval_json(const Interval& i) { return nlohmann::json::array({i.lo, i.hi}); }

}  // namespace

void ShapeDistribution::validate() const {
  // Every drawn exponent must be one the readers accept (grains/shape/validate.h).
  for (const auto& [i, name] : {std::pair{e1, "e1"}, std::pair{e2, "e2"}})
    if (!(std::isfinite(i.lo) && std::isfinite(i.hi) && i.lo <= i.hi && i.lo >= validate::kExponent.lo &&
          i.hi <= validate::kExponent.hi))
      throw LibraryError(std::string("shape distribution: ") + name + " interval [" + validate::format_value(i.lo) +
                         ", " + validate::format_value(i.hi) + "] must lie in the supported range [" +
                         validate::format_value(validate::kExponent.lo) + ", " +
                         validate::format_value(validate::kExponent.hi) + "]");
  if (use_ratios) {
    check(ratio_y, "ratio_y", 0.0, 1e6);
    check(ratio_z, "ratio_z", 0.0, 1e6);
  } else {
    check(length, "length", 0.0, 1e12);
  }
  check(eccentricity, "eccentricity", 0.0, 1.0);
  if (eccentricity.hi >= 1.0) throw LibraryError("shape distribution: eccentricity must be < 1");
}

ShapeIntervals ShapeDistribution::intervals() const {
  ShapeIntervals d;
  d.e1 = e1;
  d.e2 = e2;
  if (use_ratios) {
    d.unit_x = true;
    d.length = {Interval{1, 1}, ratio_y, ratio_z};
    d.ratio = {false, true, true};
  } else {
    d.length = {length, length, length};
  }
  d.eccentricity = {eccentricity, eccentricity, eccentricity};
  return d;
}

PolySuperellipsoid draw_shape(const ShapeIntervals& d, const std::function<double(const Interval&)>& draw) {
  const double e1 = draw(d.e1), e2 = draw(d.e2);
  double l[3];
  l[0] = d.unit_x ? 1.0 : draw(d.length[0]);
  for (int a = 1; a < 3; ++a) {
    l[a] = draw(d.length[a]);
    if (d.ratio[a]) l[a] *= l[0];
  }
  double e[3];
  for (int a = 0; a < 3; ++a) e[a] = draw(d.eccentricity[a]);
  std::array<double, 6> r{};
  for (int a = 0; a < 3; ++a) {
    r[2 * a] = l[a] * e[a];
    r[2 * a + 1] = l[a] * (1.0 - e[a]);
  }
  return PolySuperellipsoid(r, e1, e2);
}

ShapeDistribution shape_preset(const std::string& name) {
  ShapeDistribution d;
  const Interval ecc_sym{0.5, 0.5}, one{1.0, 1.0};
  if (name.rfind("table1-", 0) == 0) {
    d.use_ratios = false;
    d.length = {0.5, 2.0};
    d.e1 = d.e2 = {0.4, 1.6};
    d.eccentricity = {0.2, 0.8};
    if (name == "table1-poly") return d;
    if (name == "table1-super") return d.eccentricity = ecc_sym, d;
    if (name == "table1-ellipsoid") return d.eccentricity = ecc_sym, d.e1 = d.e2 = one, d;
  } else if (name.rfind("table2-", 0) == 0) {
    d.use_ratios = true;
    d.ratio_y = d.ratio_z = {1.0, 1.5};
    d.e1 = d.e2 = {0.5, 1.4};
    d.eccentricity = {0.25, 0.75};
    if (name == "table2-poly") return d;
    if (name == "table2-super") return d.eccentricity = ecc_sym, d;
    if (name == "table2-ellipsoid") return d.eccentricity = ecc_sym, d.e1 = d.e2 = one, d;
    if (name == "table2-sphere")
      return d.eccentricity = ecc_sym, d.e1 = d.e2 = one, d.ratio_y = d.ratio_z = one, d;
  }
  std::string names;
  for (const auto& n : shape_preset_names()) names += (names.empty() ? "" : ", ") + n;
  throw LibraryError("unknown shape preset \"" + name + "\" (known: " + names + ")");
}

std::vector<std::string> shape_preset_names() {
  return {"table1-poly", "table1-super", "table1-ellipsoid", "table2-poly", "table2-super", "table2-ellipsoid",
          "table2-sphere"};
}

// Within a segment [d0, d1] the curve's fraction is linear in d (mass or number, as given).
// A by-mass curve has number density ~ (mass density) / d^3 within a segment.
double SieveCurve::mass_cdf(double d) const {
  const std::size_t n = diameter.size();
  if (d <= diameter.front()) return 0.0;
  if (d >= diameter.back()) return 1.0;
  if (by_mass) {
    const auto it = std::upper_bound(diameter.begin(), diameter.end(), d);
    const std::size_t i = static_cast<std::size_t>(it - diameter.begin()) - 1;
    const double t = (d - diameter[i]) / (diameter[i + 1] - diameter[i]);
    return (passing[i] + t * (passing[i + 1] - passing[i])) / 100.0;
  }
  // Number curve: mass fraction = integral of d^3 dN, numerically per segment (exact for
  // linear-in-d number CDF: the segment's d^3 integral in closed form).
  auto seg_mass = [&](std::size_t i, double hi) {
    const double dn = (passing[i + 1] - passing[i]) / (diameter[i + 1] - diameter[i]);
    return dn * (std::pow(hi, 4) - std::pow(diameter[i], 4)) / 4.0;
  };
  double total = 0, below = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    total += seg_mass(i, diameter[i + 1]);
    if (diameter[i + 1] <= d) below += seg_mass(i, diameter[i + 1]);
    else if (diameter[i] < d) below += seg_mass(i, d);
  }
  return below / total;
}

double SieveCurve::number_cdf(double d) const {
  const std::size_t n = diameter.size();
  if (d <= diameter.front()) return 0.0;
  if (d >= diameter.back()) return 1.0;
  if (!by_mass) {
    const auto it = std::upper_bound(diameter.begin(), diameter.end(), d);
    const std::size_t i = static_cast<std::size_t>(it - diameter.begin()) - 1;
    const double t = (d - diameter[i]) / (diameter[i + 1] - diameter[i]);
    return (passing[i] + t * (passing[i + 1] - passing[i])) / 100.0;
  }
  // Number in a segment: (dF/dd) * integral of d^-3 = dm * (d0^-2 - d^-2) / 2.
  auto seg_num = [&](std::size_t i, double hi) {
    const double dm = (passing[i + 1] - passing[i]) / (diameter[i + 1] - diameter[i]);
    return dm * (1.0 / (diameter[i] * diameter[i]) - 1.0 / (hi * hi)) / 2.0;
  };
  double total = 0, below = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    total += seg_num(i, diameter[i + 1]);
    if (diameter[i + 1] <= d) below += seg_num(i, diameter[i + 1]);
    else if (diameter[i] < d) below += seg_num(i, d);
  }
  return below / total;
}

double SieveCurve::sample(double u) const {
  // Invert number_cdf by bisection: monotone, cheap (a few dozen evaluations).
  double lo = diameter.front(), hi = diameter.back();
  for (int it = 0; it < 100 && hi - lo > 1e-15 * diameter.back(); ++it) {
    const double mid = 0.5 * (lo + hi);
    (number_cdf(mid) < u ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

SieveCurve read_sieve_curve(const std::string& path, bool by_mass) {
  try {
    validate::input_file(path);
  } catch (const InputError& e) {
    throw LibraryError(std::string(e.what()) + " (sieve curve)");
  }
  std::ifstream in(path);
  if (!in) throw LibraryError(path + ": cannot open sieve curve");
  SieveCurve c;
  c.by_mass = by_mass;
  double unit = 0;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    std::string a, b;
    ls >> a >> b;
    const std::string where = path + ":" + std::to_string(lineno);
    if (unit == 0) {
      if (a == "diameter_mm") unit = 1e-3;
      else if (a == "diameter_m" || a == "diameter") unit = 1.0;
      else throw LibraryError(where + ": header must start with diameter_mm, diameter_m or diameter, found \"" + a + "\"");
      if (b != "percent_passing" && b != "passing")
        throw LibraryError(where + ": second column must be percent_passing, found \"" + b + "\"");
      continue;
    }
    char* end = nullptr;
    const double d = std::strtod(a.c_str(), &end);
    if (a.empty() || *end) throw LibraryError(where + ": diameter \"" + a + "\" is not a number");
    const double p = std::strtod(b.c_str(), &end);
    if (b.empty() || *end) throw LibraryError(where + ": percent passing \"" + b + "\" is not a number");
    try {
      // In the file's unit, so that the message shows the value as written.
      validate::number_in(d, {validate::kDiameter.lo / unit, validate::kDiameter.hi / unit},
                          where + ": diameter (" + (unit == 1.0 ? "m" : "mm") + ")");
    } catch (const InputError& e) {
      throw LibraryError(e.what());
    }
    if (!(p >= 0 && p <= 100)) throw LibraryError(where + ": percent passing must lie in [0, 100]");
    if (!c.diameter.empty() && !(d * unit > c.diameter.back()))
      throw LibraryError(where + ": diameters must increase");
    if (!c.passing.empty() && p < c.passing.back()) throw LibraryError(where + ": percent passing must not decrease");
    c.diameter.push_back(d * unit);
    c.passing.push_back(p);
  }
  if (c.diameter.size() < 2) throw LibraryError(path + ": a sieve curve needs at least 2 points");
  if (c.passing.front() != 0 || c.passing.back() != 100)
    throw LibraryError(path + ": percent passing must start at 0 and end at 100");
  return c;
}

std::vector<std::pair<std::size_t, std::size_t>> likely_duplicates(const Library& lib, double tolerance) {
  struct Key {
    double volume;
    Vec3 moments;  // principal moments / volume^(5/3), ascending
  };
  const std::size_t n = lib.particles.size();
  std::vector<Key> key(n);
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Properties& pr = lib.particles[k].properties;
    key[k].volume = pr.volume;
    const Eigen::SelfAdjointEigenSolver<Mat3> es(pr.inertia, Eigen::EigenvaluesOnly);
    key[k].moments = es.eigenvalues() / std::pow(pr.volume, 5.0 / 3.0);
    order[k] = k;
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a].volume < key[b].volume; });
  auto close = [&](double a, double b) { return std::abs(a - b) <= tolerance * std::max(std::abs(a), std::abs(b)); };
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t x = 0; x < n; ++x) {
    const Key& a = key[order[x]];
    if (!(a.volume > 0)) continue;
    for (std::size_t y = x + 1; y < n && close(a.volume, key[order[y]].volume); ++y) {
      const Key& b = key[order[y]];
      if (close(a.moments[0], b.moments[0]) && close(a.moments[1], b.moments[1]) && close(a.moments[2], b.moments[2]))
        out.emplace_back(std::min(order[x], order[y]), std::max(order[x], order[y]));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

Library generate_library(const GenerateOptions& o) {
  if (o.count == 0) throw LibraryError("generate: count must be > 0");
  if (!o.resample_from) o.shapes.validate();
  if (o.resample_from && o.resample_from->particles.empty()) throw LibraryError("generate: the source library is empty");
  if (!o.resample_from && !o.exclude.empty()) throw LibraryError("generate: exclude applies to a source library only");
  // The source grains drawn from: all but the excluded ones.
  std::vector<const Particle*> pool;
  if (o.resample_from) {
    for (const std::string& id : o.exclude)
      if (!o.resample_from->find(id)) throw LibraryError("generate: exclude \"" + id + "\": no grain with this id in the source library");
    for (const Particle& p : o.resample_from->particles)
      if (std::find(o.exclude.begin(), o.exclude.end(), p.id) == o.exclude.end()) pool.push_back(&p);
    if (pool.empty()) throw LibraryError("generate: every grain of the source library is excluded");
  }
  if (!o.sizes && !(o.diameter > 0 && std::isfinite(o.diameter))) throw LibraryError("generate: diameter must be > 0");
  Rng rng(o.seed);
  Library lib;
  auto& info = lib.info;
  info["generator"] = "grains library generate";
  info["seed"] = o.seed;
  info["count"] = o.count;
  if (o.resample_from) {
    info["resampled_from"] = pool.size();
    if (!o.exclude.empty()) info["excluded"] = o.exclude;
    // Pairs among the grains drawn from: the source's pairs less those with an excluded grain.
    const auto& src = o.resample_from->particles;
    auto excluded = [&](const Particle& p) { return std::find(o.exclude.begin(), o.exclude.end(), p.id) != o.exclude.end(); };
    nlohmann::json dups = nlohmann::json::array();
    for (const auto& [a, b] : likely_duplicates(*o.resample_from, kDuplicateTolerance))
      if (!excluded(src[a]) && !excluded(src[b])) dups.push_back({src[a].id, src[b].id});
    if (!dups.empty()) info["likely_duplicates"] = dups;
  } else {
    const auto& d = o.shapes;
    info["shapes"] = {{"e1", interval_json(d.e1)}, {"e2", interval_json(d.e2)}, {"eccentricity", interval_json(d.eccentricity)}};
    if (d.use_ratios) info["shapes"]["ratio_y"] = interval_json(d.ratio_y), info["shapes"]["ratio_z"] = interval_json(d.ratio_z);
    else info["shapes"]["length"] = interval_json(d.length);
  }
  if (o.sizes) {
    info["sizes"] = {{"diameter_m", o.sizes->diameter}, {"percent_passing", o.sizes->passing},
                     {"basis", o.sizes->by_mass ? "mass" : "number"}};
  } else {
    info["diameter"] = o.diameter;
  }
  const ShapeIntervals intervals = o.shapes.intervals();
  const int width = std::max<int>(5, static_cast<int>(std::to_string(o.count).size()));
  for (std::size_t k = 0; k < o.count; ++k) {
    // Draw order is fixed (shape, then size) so that a change of size distribution leaves
    // the shapes of a seed unchanged.
    PolySuperellipsoid shape = PolySuperellipsoid::sphere(1.0);
    std::string source = "generated";
    if (o.resample_from) {
      const Particle& src = *pool[rng.index(pool.size())];
      shape = src.shape;
      source = "resampled:" + src.id;
    } else {
      shape = draw_shape(intervals, [&](const Interval& i) { return rng.in(i); });
    }
    const double target = o.sizes ? o.sizes->sample(rng.uniform()) : o.diameter;
    const double now = equivalent_diameter(mass_properties(shape).volume);
    const double f = target / now;
    auto r = shape.radii();
    for (double& v : r) v *= f;
    Particle p;
    std::string num = std::to_string(k + 1);
    p.id = o.id_prefix + std::string(static_cast<std::size_t>(std::max(0, width - static_cast<int>(num.size()))), '0') + num;
    p.source = source;
    // A library grains' own reader refuses must not be written: sizes times elongations can
    // leave the supported range even when each option is inside its own.
    try {
      validate::shape_params(r, shape.e1(), shape.e2(), "generate: particle " + p.id);
    } catch (const InputError& e) {
      throw LibraryError(e.what());
    }
    p.shape = PolySuperellipsoid(r, shape.e1(), shape.e2());
    p.properties = properties_of(p.shape);
    lib.particles.push_back(std::move(p));
  }
  return lib;
}

}  // namespace grains::library
