// Hostile scene TOML (issue 23): seeded mutations of a small scene that uses every section
// (walls, materials, particles by count and by lattice, effects, stages, output) must either
// be refused with a SceneError naming what is wrong, or build a world whose state is finite.
// Any other exception, a crash or a sanitizer report (this folder runs under ASan/UBSan in
// `make test-asan`) is a bug. The mutations replace values with the classes users get
// wrong: zero, negative, huge, tiny, non-finite, fractional counts, wrong types; and cut,
// duplicate or drop lines.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "grains/scene/scene.h"
#include "support/scene_fuzz.h"

using namespace grains::dem;

using grains::test::check_scene_text;
using grains::test::kSeed;
using grains::test::mutate;
using grains::test::value_spans;

TEST(SceneFuzz, SeedIsValid) {
  EXPECT_EQ(check_scene_text(kSeed), "");
  Scene sc = load_scene_text(kSeed, "fuzz.toml");
  EXPECT_EQ(sc.sim.world.particles().size(), 10u);
  EXPECT_GE(value_spans(kSeed).size(), 30u);
}

TEST(SceneFuzz, MutatedScenesAreRefusedOrValid) {
  std::mt19937_64 rng(23);
  int refused = 0;
  const int n = 1500;
  for (int i = 0; i < n; ++i) {
    const std::string text = mutate(rng, kSeed);
    bool r = false;
    EXPECT_EQ(check_scene_text(text, &r), "") << "mutation " << i << ":\n" << text;
    refused += r;
  }
  // Both branches are exercised: most mutations are refused, some still build.
  EXPECT_GT(refused, n / 4);
  EXPECT_LT(refused, n);
}
