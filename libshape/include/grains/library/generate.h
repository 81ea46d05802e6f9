// Random particle libraries: shapes from interval distributions like the seed paper's
// Table 1 and Table 2 (e1, e2; elongation; eccentricity by its eq. 37), sizes from a grain
// size distribution (a sieve curve), or shapes resampled from a fitted library.
// Reproducible: the same options and seed give the same library on every platform.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "grains/library/library.h"

namespace grains::library {

struct Interval {
  double lo = 0, hi = 0;
};

// The seed's eq. 37 generator, the one every random poly-superellipsoid comes from (the
// libraries here, the scene's [[particles]] shapes): per axis a full length l = r+ + r-
// and an eccentricity e, r+ = l e, r- = l (1 - e); e = 0.5 is symmetric.
struct ShapeIntervals {
  Interval e1{1, 1}, e2{1, 1};
  std::array<Interval, 3> length{{{1, 1}, {1, 1}, {1, 1}}};
  bool unit_x = false;                        // the x length is 1 and not drawn
  std::array<bool, 3> ratio{false, false, false};  // length[a] is a ratio to the x length (a = 1, 2)
  std::array<Interval, 3> eccentricity{{{0.5, 0.5}, {0.5, 0.5}, {0.5, 0.5}}};
};

// One shape: `draw` returns a value in the interval it is given, from the caller's random
// stream, and is called in a fixed order: e1, e2, the x, y, z lengths, the x, y, z
// eccentricities. The stream is the caller's so that each keeps its own sequence:
// generate_library's platform-exact uniforms (one draw per value), a scene's
// std::uniform_real_distribution (no draw for an interval of one value).
PolySuperellipsoid draw_shape(const ShapeIntervals& d, const std::function<double(const Interval&)>& draw);

struct ShapeDistribution {
  Interval e1{0.5, 1.4}, e2{0.5, 1.4};
  // Axis lengths l = r+ + r-. Ratios mode (Table 2): lx = 1, ly = lx*U(ratio_y), lz = lx*U(ratio_z).
  // Lengths mode (Table 1): lx, ly, lz each U(length). Sizes are rescaled afterwards anyway.
  bool use_ratios = true;
  Interval ratio_y{1.0, 1.5}, ratio_z{1.0, 1.5};
  Interval length{0.5, 2.0};
  // Eccentricity per axis (eq. 37): r+ = l e, r- = l (1 - e); e = 0.5 is symmetric.
  Interval eccentricity{0.25, 0.75};
  // Throws LibraryError naming the bad interval.
  void validate() const;
  // As the intervals draw_shape takes (ratios mode: the x length is 1, not drawn).
  ShapeIntervals intervals() const;
};

// Named distributions: "table1-poly", "table1-super", "table1-ellipsoid" (paper Table 1),
// "table2-poly", "table2-super", "table2-ellipsoid", "table2-sphere" (Table 2).
ShapeDistribution shape_preset(const std::string& name);
std::vector<std::string> shape_preset_names();

// A sieve curve: cumulative percent passing against equivalent diameter (metres).
struct SieveCurve {
  std::vector<double> diameter;  // strictly increasing, > 0
  std::vector<double> passing;   // non-decreasing, 0 at the first point, 100 at the last
  bool by_mass = true;           // percent by mass (sieve practice) or by number of grains
  // Number-based CDF at d (fraction of grains with a smaller equivalent diameter).
  double number_cdf(double d) const;
  // Mass-based CDF at d (fraction of the mass in grains with a smaller diameter).
  double mass_cdf(double d) const;
  // Inverse-transform sample of a grain's diameter from u in [0, 1).
  double sample(double u) const;
};

// Reads a CSV with a header whose first column is diameter_mm, diameter_m or diameter and
// whose second is percent_passing (or passing); '#' lines are comments. Throws LibraryError
// naming the file, line and problem.
SieveCurve read_sieve_curve(const std::string& path, bool by_mass = true);

struct GenerateOptions {
  std::size_t count = 100;
  std::uint64_t seed = 1;
  ShapeDistribution shapes;
  std::optional<SieveCurve> sizes;  // equivalent diameters; without it, `diameter` for all
  double diameter = 1.0;
  const Library* resample_from = nullptr;  // if set: shapes drawn from this library instead
  // Ids of resample_from's grains to leave out (a second scan of one stone, a partial scan);
  // each must name a grain there.
  std::vector<std::string> exclude;
  std::string id_prefix = "g";
};

// Pairs of grains (indices into lib.particles, first < second) that look like one stone
// fitted twice (two scans of it, or two resolutions): volumes within `tolerance` of each
// other and each principal moment of inertia, made shape-only by volume^(5/3), within
// `tolerance` as well. Both are invariant to the pose, the scan's offset and its
// resolution; the two duplicates in ../shared/data/scans differ by <= 2.3 % in both, the
// closest distinct stones there by 93 % in volume. Sorted by volume, so O(n log n) for
// libraries of distinct sizes. A hint, not proof: in a large library of one sand two
// grains can agree this closely by chance.
inline constexpr double kDuplicateTolerance = 0.05;
std::vector<std::pair<std::size_t, std::size_t>> likely_duplicates(const Library& lib,
                                                                   double tolerance = kDuplicateTolerance);

// Each particle has its sampled shape, scaled so that its equivalent-volume diameter is
// its sampled diameter; pose at the origin, identity rotation; source "generated" (or
// "resampled:<id>"). info records the options (with resampling: the grains drawn from, the
// ones excluded, and likely_duplicates among those drawn from). Throws LibraryError for
// invalid options (an excluded id not in the source names it).
Library generate_library(const GenerateOptions& options);

}  // namespace grains::library
