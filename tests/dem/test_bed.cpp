// The bed's void ratio below its free surface (grains/dem/bed.h): a simple cubic lattice of
// spheres three layers deep with one grain far above it (in flight, or perched).
#include <gtest/gtest.h>

#include <cmath>

#include "grains/dem/bed.h"
#include "grains/dem/world.h"
#include "grains/scene/scene.h"

using namespace grains;

namespace {
const char* kBed = R"(
[domain]
min = [0, 0, 0]
max = [1, 1, 10]
[[materials]]
name = "m"
[[walls]]
type = "box"
min = [0, 0, 0]
max = [1, 1, 10]
[[particles]]
shape = { kind = "sphere", radius = 0.125 }
placement = "lattice"
lattice = [4, 4, 3]
region = { min = [0, 0, 0], max = [1, 1, 0.75] }
[[particles]]
shape = { kind = "sphere", radius = 0.125 }
count = 1
region = { min = [0, 0, 5], max = [0.26, 0.26, 5.26] }
[[stages]]
stop = { steps = 1 }
)";
}  // namespace

// 48 spheres of d = 0.25 in a simple cubic lattice fill a 1 x 1 x 0.75 bed (void ratio
// 6/pi - 1); the 49th, at z = 5, raises one of the 2 x 2 columns (two mean diameters wide)
// and the median ignores it: the surface is the lattice's top, the container's void ratio
// counts all ten metres of the box.
TEST(Bed, SurfaceIsTheMedianColumnTopAndIgnoresAStrayGrain) {
  dem::Scene s = dem::load_scene_text(kBed, "bed.toml");
  const dem::World& w = s.sim.world;
  ASSERT_EQ(w.particles().size(), 49u);
  const dem::BedMeasure b = dem::bed_measure(w);
  EXPECT_EQ(b.columns, 4);
  EXPECT_NEAR(b.floor, 0, 1e-15);
  EXPECT_NEAR(b.surface, 0.75, 1e-12);
  EXPECT_NEAR(b.void_ratio, 6 / M_PI - 1, 1e-9);
  const double v = 4.0 / 3.0 * M_PI * std::pow(0.125, 3);
  EXPECT_NEAR(w.void_ratio(), 10 / (49 * v) - 1, 1e-9);
  // Without the top layer's upper halves: the surface through the top layer's centres counts
  // half of each of its spheres (the volume-equivalent sphere's cap below the surface).
  dem::Scene half = dem::load_scene_text(kBed, "bed.toml", ".", {"particles[0].count=40"});
  const dem::BedMeasure h = dem::bed_measure(half.sim.world);
  // 32 spheres in two full layers and 8 of the top layer, all in the two columns at y < 0.5
  // (the stray grain's among them): the column tops are {0.5, 0.5, 0.75, about 5.13}, median 0.625.
  EXPECT_NEAR(h.surface, 0.625, 1e-12);
  // Below z = 0.625: the 32 spheres of the lower layers whole, the 8 top ones (centres at 0.625) half.
  EXPECT_NEAR(h.void_ratio, 0.625 / ((32 + 4) * v) - 1, 1e-9);
}
