// The engine's placement (grains/dem/placement.h) on its own, without a scene: lattice
// sites, random placement without overlap across blocks, and the option named when a
// placement cannot be made.
#include <gtest/gtest.h>

#include <random>

#include "grains/dem/placement.h"

using namespace grains;
using namespace grains::dem;

namespace {

std::vector<PolySuperellipsoid> spheres(std::size_t n, double r) { return std::vector<PolySuperellipsoid>(n, PolySuperellipsoid::sphere(r)); }

PlacementOptions region(const Vec3& lo, const Vec3& hi) {
  PlacementOptions o;
  o.lo = lo;
  o.hi = hi;
  return o;
}

}  // namespace

TEST(DemPlacement, LatticeFillsSitesXFastest) {
  World w;
  PlacementOptions o = region(Vec3::Zero(), Vec3(1, 2, 4));
  o.layout = PlacementOptions::Layout::Lattice;
  o.lattice = {2, 2, 2};
  o.random_orientation = false;
  o.velocity = Vec3(0, 0, -1);
  std::mt19937_64 rng(1);
  Placer().place(w, spheres(5, 0.1), o, rng);
  ASSERT_EQ(w.particles().size(), 5u);
  EXPECT_TRUE(w.particles().x[0].isApprox(Vec3(0.25, 0.5, 1)));
  EXPECT_TRUE(w.particles().x[1].isApprox(Vec3(0.75, 0.5, 1)));
  EXPECT_TRUE(w.particles().x[2].isApprox(Vec3(0.25, 1.5, 1)));
  EXPECT_TRUE(w.particles().x[4].isApprox(Vec3(0.25, 0.5, 3)));
  EXPECT_EQ(w.particles().v[3], Vec3(0, 0, -1));
  EXPECT_EQ(w.shapes().size(), 1u);  // identical shapes share one entry
}

TEST(DemPlacement, RandomBlocksDoNotOverlapAndRepeatWithTheSeed) {
  auto place = [] {
    World w;
    Placer placer;
    std::mt19937_64 rng(3);
    placer.place(w, spheres(20, 0.05), region(Vec3::Zero(), Vec3::Ones()), rng);
    placer.place(w, spheres(20, 0.03), region(Vec3::Zero(), Vec3::Ones()), rng);
    return w;
  };
  const World w = place();
  ASSERT_EQ(w.particles().size(), 40u);
  for (std::size_t i = 0; i < 40; ++i) {
    const double ri = i < 20 ? 0.05 : 0.03;
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(w.particles().x[i][c] >= ri && w.particles().x[i][c] <= 1 - ri);
    for (std::size_t j = i + 1; j < 40; ++j)
      EXPECT_GE((w.particles().x[i] - w.particles().x[j]).norm(), ri + (j < 20 ? 0.05 : 0.03)) << i << " " << j;
  }
  const World again = place();
  for (std::size_t i = 0; i < 40; ++i) EXPECT_EQ(w.particles().x[i], again.particles().x[i]);
}

TEST(DemPlacement, NamesTheOptionThatCannotBeMet) {
  auto option_of = [](const PlacementOptions& o, std::size_t n, double r) {
    World w;
    std::mt19937_64 rng(1);
    try {
      Placer().place(w, spheres(n, r), o, rng);
    } catch (const PlacementError& e) {
      return e.option();
    }
    return std::string("placed");
  };
  PlacementOptions o = region(Vec3::Zero(), Vec3::Ones());
  o.attempts = 50;
  EXPECT_EQ(option_of(o, 200, 0.2), "placement");
  EXPECT_EQ(option_of(o, 1, 0.6), "region");
  o.inside = "silo";
  EXPECT_EQ(option_of(o, 1, 0.1), "inside");
  o.inside.clear();
  o.layout = PlacementOptions::Layout::Lattice;
  o.lattice = {1, 1, 1};
  EXPECT_EQ(option_of(o, 1, 0.1), "placed");
  // Two grains need two sites; the lattice check is the caller's, a mesh may reject sites.
  EXPECT_EQ(option_of(o, 2, 0.1), "lattice");
}
