// Scene sizes from a sieve curve: the sampled volume-equivalent diameters follow the
// shipped Ottawa 20-30 curve (data/gsd/ottawa_20_30.csv) by mass and by number, and a
// missing or malformed curve is an error naming the scene key and the CSV's line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "grains/scene/scene.h"
#include "grains/library/generate.h"

using namespace grains::dem;

namespace {

const std::filesystem::path kGsd = std::filesystem::path(GRAINS_SOURCE_DIR) / "data" / "gsd";

// 5000 grains so the Kolmogorov-Smirnov bound below is tight; overlapping random
// placement in a large box keeps the set-up fast (nothing is stepped).
std::string scene_text(const std::string& shape_sizes, int count = 5000) {
  return R"([domain]
min = [0, 0, 0]
max = [0.1, 0.1, 0.1]
[time]
dt = 1e-5
[[materials]]
name = "g"
kn = 1e5
[[particles]]
count = )" + std::to_string(count) +
         R"(
overlap = true
seed = 11
shape = { kind = "superellipsoid", e1 = [0.5, 1.4], e2 = [0.5, 1.4], lx = 1e-3, ly_ratio = [1.0, 1.5], lz_ratio = [1.0, 1.5], )" +
         shape_sizes + R"( }
[[stages]]
stop = { steps = 1 }
)";
}

std::vector<double> diameters(const Scene& s) {
  std::vector<double> d;
  const World& w = s.sim.world;
  for (std::size_t k = 0; k < w.particles().size(); ++k) d.push_back(2 * w.shape_of(k).equivalent_radius());
  std::sort(d.begin(), d.end());
  return d;
}

// sup |F_empirical - F| over the sorted sample, F the number CDF; and the same for the
// mass-weighted empirical CDF against the mass CDF.
double ks_number(const std::vector<double>& d, const grains::library::SieveCurve& c) {
  double D = 0;
  const double n = static_cast<double>(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double F = c.number_cdf(d[i]);
    D = std::max({D, std::abs(F - i / n), std::abs(F - (i + 1) / n)});
  }
  return D;
}
double ks_mass(const std::vector<double>& d, const grains::library::SieveCurve& c) {
  double total = 0;
  for (double x : d) total += x * x * x;
  double D = 0, below = 0;
  for (double x : d) {
    const double F = c.mass_cdf(x);
    D = std::max(D, std::abs(F - below / total));
    below += x * x * x;
    D = std::max(D, std::abs(F - below / total));
  }
  return D;
}

std::string error_of(const std::string& text, const std::string& base) {
  try {
    load_scene_text(text, "sieve.toml", base);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(DemSceneSieve, DiametersFollowTheOttawaCurveByMass) {
  const Scene s = load_scene_text(scene_text("sieve = \"ottawa_20_30.csv\""), "sieve.toml", kGsd.string());
  const auto d = diameters(s);
  ASSERT_EQ(d.size(), 5000u);
  const auto curve = grains::library::read_sieve_curve((kGsd / "ottawa_20_30.csv").string(), true);
  EXPECT_GE(d.front(), 0.60e-3 * (1 - 1e-9));
  EXPECT_LE(d.back(), 0.85e-3 * (1 + 1e-9));
  // 95 % KS critical value for n = 5000 is 1.36 / sqrt(n) = 0.019; the seed is fixed, so
  // this is deterministic, and a sampler that ignored the curve (uniform in d, or by
  // number instead of mass) would be off by > 0.05.
  EXPECT_LT(ks_number(d, curve), 1.36 / std::sqrt(5000.0));
  EXPECT_LT(ks_mass(d, curve), 0.03);  // mass-weighted: fewer effective samples
  // The curve's 50 % passing (by mass) lies between 0.70 and 0.75 mm (25 % and 55 %).
  double total = 0, below = 0, d50 = 0;
  for (double x : d) total += x * x * x;
  for (double x : d) {
    below += x * x * x;
    if (below >= 0.5 * total) {
      d50 = x;
      break;
    }
  }
  EXPECT_GT(d50, 0.70e-3);
  EXPECT_LT(d50, 0.75e-3);
  // By mass differs from by number: uniform-in-d sampling would fail this bound.
  const auto uniform = grains::library::SieveCurve{{0.60e-3, 0.85e-3}, {0, 100}, false};
  EXPECT_GT(ks_number(d, uniform), 0.05);
}

TEST(DemSceneSieve, ByNumberUsesThePercentagesAsGrainFractions) {
  const Scene s =
      load_scene_text(scene_text("sieve = \"ottawa_20_30.csv\", by_mass = false"), "sieve.toml", kGsd.string());
  const auto d = diameters(s);
  const auto by_number = grains::library::read_sieve_curve((kGsd / "ottawa_20_30.csv").string(), false);
  const auto by_mass = grains::library::read_sieve_curve((kGsd / "ottawa_20_30.csv").string(), true);
  EXPECT_LT(ks_number(d, by_number), 1.36 / std::sqrt(5000.0));
  EXPECT_GT(ks_number(d, by_mass), 0.03);
}

TEST(DemSceneSieve, BadCurvesAreNamedErrors) {
  const auto dir = std::filesystem::temp_directory_path() / ("grains_sieve_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "bad.csv") << "# a comment\ndiameter_mm,percent_passing\n0.6,0\n0.7,abc\n0.8,100\n";
    std::ofstream(dir / "down.csv") << "diameter_mm,percent_passing\n0.6,0\n0.7,60\n0.8,50\n0.9,100\n";
  }
  const std::string base = dir.string();
  std::string e = error_of(scene_text("sieve = \"missing.csv\"", 10), base);
  EXPECT_NE(e.find("sieve.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("sieve"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
  e = error_of(scene_text("sieve = \"bad.csv\"", 10), base);
  EXPECT_NE(e.find("bad.csv:4"), std::string::npos) << e;  // the CSV's line
  EXPECT_NE(e.find("abc"), std::string::npos) << e;
  e = error_of(scene_text("sieve = \"down.csv\"", 10), base);
  EXPECT_NE(e.find("down.csv:4"), std::string::npos) << e;
  EXPECT_NE(e.find("must not decrease"), std::string::npos) << e;
  e = error_of(scene_text("sieve = \"bad.csv\", diameter = 1e-3", 10), base);
  EXPECT_NE(e.find("either diameter or sieve"), std::string::npos) << e;
  e = error_of(scene_text("diameter = 1e-3, by_mass = false", 10), base);
  EXPECT_NE(e.find("by_mass"), std::string::npos) << e;
  e = error_of(scene_text("sieve = \"bad.csv\", by_mass = 3", 10), base);
  EXPECT_NE(e.find("by_mass"), std::string::npos) << e;
  std::filesystem::remove_all(dir);
}
