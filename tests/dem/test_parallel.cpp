// OpenMP: a step with 2 threads gives bit-identical results to 1 thread (forces per contact,
// summed per particle in a fixed order), with particle pairs, plane and facet walls all
// above the parallel thresholds (World::par_min() particles). Also the scene the ThreadSanitizer
// run (bench/dem.md) uses to exercise every parallel loop.
#include <omp.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "grains/dem/mesh_wall.h"
#include "grains/scene/scene.h"

namespace fs = std::filesystem;
using namespace grains::dem;
using grains::Vec3;

namespace {

Scene crowded(const fs::path& dir) {
  // 14 x 14 x 13 spheres of radius 0.0145 on a 0.0286 lattice: every neighbour overlaps a
  // little from the start; the lowest layer starts pressed into a two-facet STL floor
  // (overlap = true: placement would otherwise skip those sites).
  write_stl((dir / "floor.stl").string(), {{Vec3(0, 0, 0.02), Vec3(0.4, 0, 0.02), Vec3(0.4, 0.4, 0.02)},
                                           {Vec3(0, 0, 0.02), Vec3(0.4, 0.4, 0.02), Vec3(0, 0.4, 0.02)}});
  const std::string text = R"([domain]
min = [0, 0, 0]
max = [0.4, 0.4, 0.5]
[time]
dt = 2e-5
[[materials]]
name = "g"
kn = 2e4
kt = 1.5e4
friction = 0.3
restitution = 0.5
[[walls]]
type = "box"
min = [0, 0, 0]
max = [0.4, 0.4, 0.5]
[[walls]]
type = "mesh"
file = "floor.stl"
[[particles]]
placement = "lattice"
lattice = [14, 14, 13]
overlap = true
region = { min = [0, 0, 0.02], max = [0.4, 0.4, 0.3918] }
shape = { kind = "sphere", radius = 0.0145 }
[[effects]]
type = "gravity"
[[stages]]
stop = { steps = 20 }
)";
  return load_scene_text(text, "crowded.toml", dir.string());
}

}  // namespace

TEST(DemParallel, TwoThreadsMatchOneBitForBit) {
  const fs::path d = fs::path(GRAINS_BINARY_DIR) / "test_output" / "dem" / "parallel";
  fs::create_directories(d);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  Scene one = crowded(d);
  one.sim.run();
  omp_set_num_threads(2);
  Scene two = crowded(d);
  two.sim.run();
  omp_set_num_threads(before);
  const World &a = one.sim.world, &b = two.sim.world;
  ASSERT_GT(a.particles().size(), static_cast<std::size_t>(a.par_min()));
  ASSERT_GT(a.pairs().size(), static_cast<std::size_t>(a.par_min_pairs()));
  EXPECT_GT(a.stats.touching_pairs, 1000);
  EXPECT_GT(a.walls().back().contacts, 100);  // the facet floor carries the lowest layer
  for (std::size_t k = 0; k < a.particles().size(); ++k) {
    ASSERT_EQ(a.particles().x[k], b.particles().x[k]) << k;
    ASSERT_EQ(a.particles().omega[k], b.particles().omega[k]) << k;
  }
  // Every wall's sums (the plane walls' come from the threads' lists of touching entries).
  ASSERT_EQ(a.walls().size(), b.walls().size());
  for (std::size_t w = 0; w < a.walls().size(); ++w) {
    EXPECT_EQ(a.wall(w).force, b.wall(w).force) << w;
    EXPECT_EQ(a.wall(w).stiffness_sum, b.wall(w).stiffness_sum) << w;
    EXPECT_EQ(a.wall(w).contacts, b.wall(w).contacts) << w;
  }
  int plane = 0;
  for (std::size_t w = 0; w + 1 < a.walls().size(); ++w) plane += a.wall(w).contacts;
  EXPECT_GT(plane, 100);  // the box's side walls touch the lattice's outer grains
}

TEST(DemParallel, NonSphericalTwoThreadsMatchOneBitForBit) {
  // The general path: 2197 blocky, eccentric poly-superellipsoids (one shape, random
  // orientations) packed tightly on a lattice, so the warm-started solver, the prefilter,
  // the proven gaps and the motion bounds all run in the parallel loops.
  const std::string text = R"([domain]
min = [0, 0, 0]
max = [0.4, 0.4, 0.5]
[time]
dt = 2e-5
[[materials]]
name = "g"
kn = 2e4
kt = 1.5e4
friction = 0.3
restitution = 0.5
[[walls]]
type = "box"
min = [0, 0, 0]
max = [0.4, 0.4, 0.5]
[[particles]]
placement = "lattice"
lattice = [13, 13, 13]
overlap = true
orientation = "random"
seed = 3
region = { min = [0, 0, 0], max = [0.4, 0.4, 0.4] }
shape = { kind = "poly_superellipsoid", e1 = 0.6, e2 = 1.3, lx = 0.034, ly = 0.026, lz = 0.03, ex = 0.4, ey = 0.6, ez = 0.45 }
[[effects]]
type = "gravity"
[[stages]]
stop = { steps = 40 }
)";
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  Scene one = load_scene_text(text, "poly.toml", ".");
  one.sim.run();
  omp_set_num_threads(2);
  Scene two = load_scene_text(text, "poly.toml", ".");
  two.sim.run();
  omp_set_num_threads(before);
  const World &a = one.sim.world, &b = two.sim.world;
  ASSERT_GT(a.particles().size(), static_cast<std::size_t>(a.par_min()));
  ASSERT_GT(a.pairs().size(), static_cast<std::size_t>(a.par_min_pairs()));
  EXPECT_GT(a.stats.touching_pairs, 500);
  std::size_t gaps = 0;
  for (std::size_t k = 0; k < a.pairs().size(); ++k) gaps += a.pairs().gap[k] > 0;
  EXPECT_GT(gaps, 100u) << "proven gaps in use";
  ASSERT_EQ(a.pairs().size(), b.pairs().size());
  for (std::size_t k = 0; k < a.pairs().size(); ++k) ASSERT_EQ(a.pairs().gap[k], b.pairs().gap[k]) << k;
  EXPECT_GT(a.carry.carried, 1000) << "carried contacts (the default) in the parallel loop";
  EXPECT_EQ(a.carry.carried, b.carry.carried);
  for (std::size_t k = 0; k < a.particles().size(); ++k) {
    ASSERT_EQ(a.particles().x[k], b.particles().x[k]) << k;
    ASSERT_EQ(a.particles().omega[k], b.particles().omega[k]) << k;
  }
  for (std::size_t w = 0; w < a.walls().size(); ++w) {
    EXPECT_EQ(a.wall(w).force, b.wall(w).force) << w;
    EXPECT_EQ(a.wall(w).stiffness_sum, b.wall(w).stiffness_sum) << w;
    EXPECT_EQ(a.wall(w).contacts, b.wall(w).contacts) << w;
  }
}
