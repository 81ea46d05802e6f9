// Random libraries: reproducible, and matching the requested shape and size distributions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <unistd.h>

#include "grains/library/generate.h"

using namespace grains;
using namespace grains::library;
namespace fs = std::filesystem;

namespace {

const std::string kOttawa = std::string(GRAINS_SOURCE_DIR) + "/data/gsd/ottawa_20_30.csv";

// Recover l and the eccentricity of axis a from the radii (eq. 37 inverted).
void axis_of(const PolySuperellipsoid& s, int a, double& l, double& e) {
  const double rp = s.radii()[2 * a], rm = s.radii()[2 * a + 1];
  l = rp + rm;
  e = rp / l;
}

}  // namespace

TEST(LibraryGenerate, SameSeedSameLibraryOtherSeedOther) {
  GenerateOptions o;
  o.count = 50;
  o.seed = 7;
  o.shapes = shape_preset("table2-poly");
  const Library a = generate_library(o), b = generate_library(o);
  EXPECT_EQ(to_json(a).dump(), to_json(b).dump());
  o.seed = 8;
  const Library c = generate_library(o);
  EXPECT_NE(to_json(a).dump(), to_json(c).dump());
  EXPECT_EQ(a.particles[0].id, "g00001");
  EXPECT_EQ(a.particles[0].source, "generated");
}

TEST(LibraryGenerate, Table2PolyMatchesItsIntervals) {
  GenerateOptions o;
  o.count = 2000;
  o.shapes = shape_preset("table2-poly");
  o.diameter = 1e-3;
  const Library lib = generate_library(o);
  ASSERT_EQ(lib.particles.size(), 2000u);
  double mean_e1 = 0, mean_ecc = 0, min_ry = 9, max_ry = 0;
  for (const auto& p : lib.particles) {
    const auto& s = p.shape;
    EXPECT_GE(s.e1(), 0.5);
    EXPECT_LE(s.e1(), 1.4);
    EXPECT_GE(s.e2(), 0.5);
    EXPECT_LE(s.e2(), 1.4);
    double l[3], e[3];
    for (int a = 0; a < 3; ++a) {
      axis_of(s, a, l[a], e[a]);
      EXPECT_GE(e[a], 0.25 - 1e-12);
      EXPECT_LE(e[a], 0.75 + 1e-12);
      mean_ecc += e[a] / 3;
    }
    const double ry = l[1] / l[0], rz = l[2] / l[0];
    EXPECT_GE(ry, 1.0 - 1e-12);
    EXPECT_LE(ry, 1.5 + 1e-12);
    EXPECT_GE(rz, 1.0 - 1e-12);
    EXPECT_LE(rz, 1.5 + 1e-12);
    min_ry = std::min(min_ry, ry), max_ry = std::max(max_ry, ry);
    mean_e1 += s.e1();
    EXPECT_NEAR(equivalent_diameter(p.properties.volume), 1e-3, 1e-12);
  }
  const double n = static_cast<double>(lib.particles.size());
  // Uniform draws: means at the interval centres (3 sigma of the mean ~ 0.02 and 0.006).
  EXPECT_NEAR(mean_e1 / n, 0.95, 0.02);
  EXPECT_NEAR(mean_ecc / n, 0.5, 0.01);
  EXPECT_LT(min_ry, 1.01);
  EXPECT_GT(max_ry, 1.49);
}

TEST(LibraryGenerate, PresetsAreThePapersTables) {
  const auto t1 = shape_preset("table1-poly");
  EXPECT_FALSE(t1.use_ratios);
  EXPECT_EQ(t1.length.lo, 0.5);
  EXPECT_EQ(t1.length.hi, 2.0);
  EXPECT_EQ(t1.eccentricity.lo, 0.2);
  EXPECT_EQ(t1.e1.hi, 1.6);
  GenerateOptions o;
  o.count = 20;
  o.shapes = shape_preset("table2-sphere");
  for (const auto& p : generate_library(o).particles) EXPECT_EQ(p.shape.kind(), ShapeKind::Sphere);
  o.shapes = shape_preset("table2-ellipsoid");
  for (const auto& p : generate_library(o).particles) {
    EXPECT_EQ(p.shape.e1(), 1.0);
    EXPECT_NEAR(p.shape.radii()[0], p.shape.radii()[1], 1e-15);
  }
  EXPECT_THROW(shape_preset("table3"), LibraryError);
}

TEST(LibraryGenerate, SizesFollowTheOttawaSieveCurve) {
  const SieveCurve c = read_sieve_curve(kOttawa);
  EXPECT_NEAR(c.diameter.front(), 0.6e-3, 1e-12);
  EXPECT_NEAR(c.diameter.back(), 0.85e-3, 1e-12);
  GenerateOptions o;
  o.count = 4000;
  o.seed = 3;
  o.sizes = c;
  const Library lib = generate_library(o);
  std::vector<double> d, m;
  double total = 0;
  for (const auto& p : lib.particles) {
    d.push_back(equivalent_diameter(p.properties.volume));
    m.push_back(p.properties.volume);
    total += p.properties.volume;
    EXPECT_GE(d.back(), 0.6e-3 * (1 - 1e-9));
    EXPECT_LE(d.back(), 0.85e-3 * (1 + 1e-9));
  }
  // Mass passing each sieve of the curve, measured on the sample, against the curve.
  for (std::size_t k = 1; k + 1 < c.diameter.size(); ++k) {
    double below = 0;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (d[i] < c.diameter[k]) below += m[i];
    EXPECT_NEAR(100.0 * below / total, c.passing[k], 3.0) << "sieve " << c.diameter[k];
  }
  // The number CDF is consistent with the mass CDF (finer grains are more numerous).
  EXPECT_GT(c.number_cdf(0.7e-3), c.mass_cdf(0.7e-3));
}

TEST(LibraryGenerate, ResamplesShapesFromALibraryToTheTargetSizes) {
  Library src;
  for (int i = 0; i < 3; ++i) {
    Particle p;
    p.id = "stone" + std::to_string(i);
    p.shape = PolySuperellipsoid({0.1 + 0.02 * i, 0.08, 0.05, 0.06, 0.03, 0.04}, 0.6 + 0.2 * i, 1.1);
    p.properties = properties_of(p.shape);
    src.particles.push_back(p);
  }
  GenerateOptions o;
  o.count = 300;
  o.resample_from = &src;
  o.sizes = read_sieve_curve(kOttawa);
  const Library lib = generate_library(o);
  int used[3] = {0, 0, 0};
  for (const auto& p : lib.particles) {
    ASSERT_EQ(p.source.rfind("resampled:stone", 0), 0u);
    const int k = p.source.back() - '0';
    ++used[k];
    // Same shape up to scale: radii ratios and exponents kept.
    const auto& a = p.shape.radii();
    const auto& b = src.particles[k].shape.radii();
    for (int i = 1; i < 6; ++i) EXPECT_NEAR(a[i] / a[0], b[i] / b[0], 1e-12);
    EXPECT_EQ(p.shape.e1(), src.particles[k].shape.e1());
    const double d = equivalent_diameter(p.properties.volume);
    EXPECT_GE(d, 0.6e-3 * (1 - 1e-9));
    EXPECT_LE(d, 0.85e-3 * (1 + 1e-9));
  }
  for (int k : used) EXPECT_GT(k, 50);
}

// One stone fitted twice (two resolutions: a hair different), two other stones, and one of
// the size of the first but another shape.
Library stones_with_a_duplicate() {
  Library src;
  auto add = [&](const std::string& id, const std::array<double, 6>& r, double e1, double e2) {
    Particle p;
    p.id = id;
    p.shape = PolySuperellipsoid(r, e1, e2);
    p.properties = properties_of(p.shape);
    src.particles.push_back(p);
  };
  add("lowres", {0.10, 0.08, 0.05, 0.06, 0.03, 0.04}, 0.6, 1.1);
  add("other", {0.2, 0.2, 0.1, 0.1, 0.05, 0.05}, 1.0, 1.0);
  add("highres", {0.101, 0.079, 0.0505, 0.06, 0.0302, 0.0398}, 0.61, 1.1);
  add("other_small", {0.05, 0.04, 0.03, 0.03, 0.02, 0.02}, 0.8, 0.9);
  // About the volume of "lowres" but elongated: a different stone.
  add("same_size_other_shape", {0.16, 0.16, 0.035, 0.035, 0.031, 0.031}, 0.6, 1.1);
  return src;
}

TEST(LibraryGenerate, FindsOneStoneFittedTwice) {
  const Library src = stones_with_a_duplicate();
  ASSERT_NEAR(src.particles[4].properties.volume / src.particles[0].properties.volume, 1.0, 0.05);
  const auto d = likely_duplicates(src);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], std::make_pair(std::size_t{0}, std::size_t{2}));
  // Pose-free: the same shapes reordered give the same pair.
  Library rev = src;
  std::reverse(rev.particles.begin(), rev.particles.end());
  const auto r = likely_duplicates(rev);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(rev.particles[r[0].first].id, "highres");
  EXPECT_EQ(rev.particles[r[0].second].id, "lowres");
  // A tighter tolerance than the two fits' difference finds none.
  EXPECT_TRUE(likely_duplicates(src, 1e-3).empty());
}

TEST(LibraryGenerate, ExcludedGrainsAreNotDrawnAndDuplicatesAreRecorded) {
  const Library src = stones_with_a_duplicate();
  GenerateOptions o;
  o.count = 200;
  o.resample_from = &src;
  o.diameter = 1e-3;
  const Library all = generate_library(o);
  ASSERT_TRUE(all.info.contains("likely_duplicates"));
  EXPECT_EQ(all.info["likely_duplicates"], nlohmann::json::parse(R"([["lowres", "highres"]])"));
  EXPECT_EQ(all.info["resampled_from"], 5);
  o.exclude = {"lowres", "other_small"};
  const Library lib = generate_library(o);
  EXPECT_FALSE(lib.info.contains("likely_duplicates"));
  EXPECT_EQ(lib.info["resampled_from"], 3);
  EXPECT_EQ(lib.info["excluded"], nlohmann::json::parse(R"(["lowres", "other_small"])"));
  std::map<std::string, int> used;
  for (const auto& p : lib.particles) ++used[p.source];
  EXPECT_EQ(used.count("resampled:lowres"), 0u);
  EXPECT_EQ(used.count("resampled:other_small"), 0u);
  for (const char* id : {"resampled:highres", "resampled:other", "resampled:same_size_other_shape"}) EXPECT_GT(used[id], 40) << id;
  // An id not in the source, or nothing left: errors that say so.
  o.exclude = {"highres", "nosuch"};
  try {
    generate_library(o);
    FAIL() << "expected LibraryError";
  } catch (const LibraryError& e) {
    EXPECT_NE(std::string(e.what()).find("\"nosuch\": no grain with this id"), std::string::npos) << e.what();
  }
  o.exclude.clear();
  for (const auto& p : src.particles) o.exclude.push_back(p.id);
  EXPECT_THROW(generate_library(o), LibraryError);
}

TEST(LibraryGenerate, BadOptionsAndCurvesAreNamed) {
  GenerateOptions o;
  o.shapes.e1 = {0.5, 2.5};
  try {
    generate_library(o);
    FAIL();
  } catch (const LibraryError& e) {
    EXPECT_NE(std::string(e.what()).find("e1"), std::string::npos) << e.what();
  }
  const fs::path dir = fs::temp_directory_path() / ("grains_gsd_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto err = [&](const std::string& text) {
    std::ofstream(dir / "c.csv") << text;
    try {
      read_sieve_curve((dir / "c.csv").string());
    } catch (const LibraryError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("size,pass\n1,0\n2,100\n").find("c.csv:1"), std::string::npos);
  EXPECT_NE(err("diameter_mm,percent_passing\n1,0\n0.5,100\n").find("c.csv:3: diameters must increase"), std::string::npos);
  EXPECT_NE(err("diameter_mm,percent_passing\n1,0\n2,x\n").find("not a number"), std::string::npos);
  EXPECT_NE(err("diameter_mm,percent_passing\n1,10\n2,100\n").find("start at 0"), std::string::npos);
  EXPECT_NE(err("diameter_mm,percent_passing\n1,0\n2,50\n3,40\n").find("must not decrease"), std::string::npos);
}

// The one eq. 37 generator (the libraries' and the scenes'): its fixed draw order, ratios
// and r+ = l e, r- = l (1 - e).
TEST(LibraryGenerate, DrawShapeFollowsItsOrderAndEq37) {
  ShapeIntervals d;
  d.ratio[1] = true;
  const std::vector<double> values{0.7, 1.1, 2.0, 1.5, 0.5, 0.25, 0.5, 0.75};
  std::size_t next = 0;
  const PolySuperellipsoid s = draw_shape(d, [&](const Interval&) { return values.at(next++); });
  EXPECT_EQ(next, values.size());
  const std::array<double, 6> want{0.5, 1.5, 1.5, 1.5, 0.375, 0.125};
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(s.radii()[k], want[k]) << k;
  EXPECT_EQ(s.e1(), 0.7);
  EXPECT_EQ(s.e2(), 1.1);
  d.unit_x = true;  // the ratios mode of ShapeDistribution: no draw for the x length
  int draws = 0;
  (void)draw_shape(d, [&](const Interval& i) { return ++draws, i.lo; });
  EXPECT_EQ(draws, 7);
}
