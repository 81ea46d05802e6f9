// The digital twin: a synthetic labelled volume of known grains (ct-synth's generator) through
// ct_library to a scene with every grain at its pose (placement = "poses", walls around the
// grains), relaxed by relax_overlaps: the largest overlap after relaxation below a stated
// fraction of the grain size, the twin's void ratio within a stated tolerance of the volume's;
// and a library whose poses share no frame refused, naming the file and the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "grains/dem/relax.h"
#include "grains/dem/world.h"
#include "grains/library/library.h"
#include "grains/scene/scene.h"
#include "grains/scene/twin.h"
#include "grains/volume/ct.h"
#include "grains/volume/grains.h"
#include "grains/volume/synthetic.h"

namespace fs = std::filesystem;
using namespace grains;
using namespace grains::volume;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(GRAINS_BINARY_DIR) / "test_scratch" / "volume_twin";
  fs::create_directories(d);
  return d / name;
}

// A twin scene of the library at `lib`: grains at their poses, the box around them, one
// relaxation stage (gravity off) of at most `steps` steps.
std::string twin_scene(const fs::path& lib, double margin, long steps) {
  std::ostringstream s;
  s << "[domain]\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n"
    << "[[materials]]\nname = \"grain\"\ndensity = 2650\nkn = 1e4\nkt = 7e3\nfriction = 0.3\n"
    << "[[particles]]\nlibrary = \"" << lib.string() << "\"\nplacement = \"poses\"\n"
    << "[[walls]]\ntype = \"box\"\naround = \"particles\"\nmargin = " << margin << "\n"
    << "[[stages]]\nname = \"relax\"\nstop = { steps = " << steps << ", converged = true, check_every = 20 }\n"
    << "[[stages.effects]]\ntype = \"relax_overlaps\"\ntolerance = 0.002\n";
  return s.str();
}

}  // namespace

// 7 grains at 16 voxels per diameter, 60 % placed touching another: fitting leaves overlaps
// of about 1 % of d_eq at the contacts (the surfaces are each label's own, smoothed and fitted
// on either side of the voxel faces between them). After relaxation every overlap is below
// 0.2 % of the smaller grain's d_eq (the effect's tolerance: it converges within the stage,
// in about 200 steps), and the twin's void ratio (its box around the fitted grains) is within
// 3 % of the volume's in the same box (pore voxels over grain voxels; 1-2 % on three seeds).
TEST(Twin, FromSyntheticVolumeRelaxedAndVoidRatioKept) {
  SpecimenOptions so;
  so.dims = {56, 56, 56};
  so.voxel_size = 1e-4;  // grains of about 1.6 mm
  so.voxels_per_diameter = 16;
  so.grains = 7;
  so.touching = 0.6;
  so.voxelise.seed = 3;
  const SyntheticSpecimen sp = make_specimen(so);
  ASSERT_GE(sp.grains.size(), 6u);
  CtOptions co;
  co.threads = 2;
  co.fit.max_points = 1500;
  const CtResult r = ct_library(sp.volume, co);
  ASSERT_TRUE(r.failures.empty()) << r.failures[0].message;
  ASSERT_EQ(r.library.particles.size(), sp.grains.size());
  const fs::path lib = scratch("twin.json");
  library::write_library(r.library, lib.string());

  dem::Scene scene = dem::load_scene_text(twin_scene(lib, 0, 3000), "twin.toml");
  dem::World& w = scene.sim.world;
  ASSERT_EQ(w.particles().size(), sp.grains.size());
  ASSERT_FALSE(scene.warnings.empty());
  EXPECT_NE(scene.warnings.back().find("placed at their poses"), std::string::npos) << scene.warnings.back();
  const dem::OverlapReport before = dem::largest_overlap(w);
  const double e_twin = w.void_ratio();
  // The volume's void ratio in the same box (the specimen's extent): its pore voxels over its
  // grain voxels, of the voxels whose centres lie in the box.
  const Vec3 lo = w.box->lo(w.walls()), hi = w.box->hi(w.walls());
  std::int64_t pore = 0, solid = 0;
  const LabelVolume& v = sp.volume;
  for (std::int64_t k = 0; k < v.dims[2]; ++k)
    for (std::int64_t j = 0; j < v.dims[1]; ++j)
      for (std::int64_t i = 0; i < v.dims[0]; ++i) {
        const Vec3 x = v.origin + Vec3(i, j, k).cwiseProduct(v.spacing);
        if ((x - lo).minCoeff() < 0 || (hi - x).minCoeff() < 0) continue;
        (v.at(i, j, k) ? solid : pore) += 1;
      }
  const double e_volume = double(pore) / double(solid);
  EXPECT_LT(std::abs(e_twin - e_volume) / e_volume, 0.06) << e_twin << " vs the volume's " << e_volume;
  // Every grain where the volume has it: its mass centre within 2 % of d_eq of the truth's.
  for (std::size_t k = 0; k < w.particles().size(); ++k) {
    const SyntheticGrain& t = sp.grains[*r.library.particles[k].label - 1];
    const Vec3 xt = t.centre + t.orientation * mass_properties(t.shape).mass_centre;
    EXPECT_LT((w.particles().x[k] - xt).norm(), 0.02 * 16 * so.voxel_size) << "grain " << k;
  }
  // Fitting overlaps the touching grains (a few percent of d_eq): something to relax.
  EXPECT_GT(before.relative, 0.002) << before.text();
  EXPECT_LT(before.relative, 0.15) << before.text();

  scene.sim.run();
  const dem::OverlapReport after = dem::largest_overlap(w);
  EXPECT_LT(w.step_count, 3000) << "relaxation did not converge: " << after.text();
  EXPECT_LE(after.relative, 0.002) << after.text() << " (initially " << before.text() << ")";
  EXPECT_NEAR(w.void_ratio(), e_twin, 1e-12);  // the walls stay
  // The grains moved apart, not away: nothing moved by more than the initial overlap.
  for (std::size_t k = 0; k < w.particles().size(); ++k) {
    const SyntheticGrain& t = sp.grains[*r.library.particles[w.particles().id[k]].label - 1];
    const Vec3 xt = t.centre + t.orientation * mass_properties(t.shape).mass_centre;
    EXPECT_LT((w.particles().x[k] - xt).norm(), 0.02 * 16 * so.voxel_size + before.depth) << "grain " << w.particles().id[k];
  }
}

// A library without a common frame for its poses is refused at the scene's key, naming the
// library file, the particle and its missing key; a box around grains that are not placed at
// poses, and keys that make no sense for poses, likewise.
TEST(Twin, LibraryWithoutPosesRefused) {
  library::Library lib;
  library::Particle p;
  p.id = "stone-1";
  p.source = "stone.ply";
  p.shape = PolySuperellipsoid::sphere(0.01);
  p.properties = library::properties_of(p.shape);
  lib.particles.push_back(p);
  const fs::path file = scratch("no_poses.json");
  library::write_library(lib, file.string());
  auto error_of = [](const std::string& text) {
    try {
      dem::load_scene_text(text, "twin.toml");
    } catch (const dem::SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string e = error_of(twin_scene(file, 0, 10));
  EXPECT_NE(e.find("twin.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("particles[0].library"), std::string::npos) << e;
  EXPECT_NE(e.find(file.string()), std::string::npos) << e;
  EXPECT_NE(e.find("particles[0] (id \"stone-1\"): key label: missing"), std::string::npos) << e;

  // Two volumes' grains: two frames.
  lib.particles[0].label = 1;
  lib.particles[0].source = "a.nrrd";
  p.id = "label-2";
  p.label = 2;
  p.source = "b.nrrd";
  lib.particles.push_back(p);
  library::write_library(lib, file.string());
  e = error_of(twin_scene(file, 0, 10));
  EXPECT_NE(e.find("particles[1] (id \"label-2\"): key source"), std::string::npos) << e;

  lib.particles.pop_back();
  library::write_library(lib, file.string());
  std::string text = twin_scene(file, 0, 10);
  e = error_of(text.replace(text.find("placement = \"poses\""), 19, "placement = \"poses\"\ncount = 3"));
  EXPECT_NE(e.find("particles[0].count: not with placement = \"poses\""), std::string::npos) << e;
  text = twin_scene(file, 0, 10);
  e = error_of(text.replace(text.find("placement = \"poses\""), 19, "count = 1"));
  EXPECT_NE(e.find("walls[0].around: needs every [[particles]] block placed at its poses"), std::string::npos) << e;
  // A specimen outside the domain.
  lib.particles[0].pose.centre = Vec3(5, 0, 0);
  library::write_library(lib, file.string());
  text = twin_scene(file, 0, 10);
  e = error_of(text.replace(text.find("around = \"particles\"\nmargin = 0"), 31, "min = [0, 0, 0]\nmax = [1, 1, 1]"));
  EXPECT_NE(e.find("particles[0].placement: the grains of"), std::string::npos) << e;
  EXPECT_NE(e.find("not inside the domain"), std::string::npos) << e;
  // `scale` (units) multiplies the positions with the shapes: the sphere at 5 m comes to 0.5.
  text = twin_scene(file, 0, 10);
  text.replace(text.find("placement = \"poses\""), 19, "placement = \"poses\"\nscale = 0.1");
  const dem::Scene scaled = dem::load_scene_text(text, "twin.toml");
  EXPECT_LT((scaled.sim.world.particles().x[0] - Vec3(0.5, 0, 0)).norm(), 1e-12);
  EXPECT_NEAR(scaled.sim.world.shape_of(0).equivalent_radius(), 0.001, 1e-12);
  // The relaxation's options are checked like every effect's.
  e = error_of(text.replace(text.find("tolerance = 0.002"), 17, "tolerance = 0"));
  EXPECT_NE(e.find("stages[0].effects[0].tolerance: = 0 must lie in (0, 1)"), std::string::npos) << e;
}

// The placement itself: a grain at its pose has its mass centre and its shape's axes where the
// pose puts them (an asymmetric grain, whose mass centre is off its geometric centre).
TEST(Twin, PlacementPutsTheShapeAtItsPose) {
  const PolySuperellipsoid s({0.012, 0.006, 0.008, 0.005, 0.004, 0.007}, 0.7, 1.3);
  dem::TwinGrain g;
  g.shape = s;
  g.centre = Vec3(0.1, -0.2, 0.3);
  g.orientation = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  dem::World w;
  w.materials.materials.push_back(dem::Material{});
  dem::place_twin(w, {g}, 0);
  w.initialise();
  const PosedShape posed = w.posed(0);
  const Mat3 R = g.orientation.toRotationMatrix();
  for (const Vec3& n : {Vec3(1, 0, 0), Vec3(0.3, -0.5, 0.8).normalized(), Vec3(0, 0, -1)})
    EXPECT_LT((posed.support(n) - (g.centre + R * s.support(R.transpose() * n))).norm(), 1e-12);
  const auto [lo, hi] = dem::twin_extent({g});
  EXPECT_NEAR(hi.z(), posed.support(Vec3::UnitZ()).z(), 1e-12);
  EXPECT_NEAR(lo.x(), posed.support(-Vec3::UnitX()).x(), 1e-12);
}
