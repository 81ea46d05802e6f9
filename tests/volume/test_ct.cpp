// A labelled volume to a fitted library: synthetic specimens at 20 voxels per diameter with
// blur, noise and touching grains, recovered within stated tolerances; and `grains ct` itself
// (files written and read back, exit codes for bad input).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "grains/library/library.h"
#include "grains/volume/ct.h"
#include "grains/volume/synthetic.h"

namespace fs = std::filesystem;
using namespace grains;
using namespace grains::volume;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(GRAINS_BINARY_DIR) / "test_scratch" / "volume_ct";
  fs::create_directories(d);
  return d / name;
}

int run(const std::string& args, const std::string& log = "/dev/null") {
  const std::string cmd = std::string(GRAINS_BINARY_DIR) + "/bin/grains " + args + " >" + log + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

// The tolerances at 20 voxels per diameter (blur 0.7 voxel, noise 0.08, 60 % touching):
// |volume error| <= 4 %, IoU >= 0.95, mass-centre error <= 2 % of d_eq, major-axis error
// <= 5 degrees where the axis is defined; bench/ct.md gives the distributions.
TEST(CtRecovery, SyntheticSpecimenAt20VoxelsPerDiameter) {
  SpecimenOptions so;
  so.dims = {70, 70, 70};
  so.voxels_per_diameter = 20;
  so.grains = 7;
  so.touching = 0.6;
  so.voxelise.seed = 5;
  const SyntheticSpecimen sp = make_specimen(so);
  ASSERT_GE(sp.grains.size(), 6u);
  CtOptions co;
  co.threads = 2;
  co.fit.max_points = 3000;
  const CtResult r = ct_library(sp.volume, co);
  EXPECT_EQ(r.labels, sp.grains.size());
  EXPECT_EQ(r.cut, 0u);
  EXPECT_EQ(r.small, 0u);
  ASSERT_TRUE(r.failures.empty()) << r.failures[0].message;
  ASSERT_EQ(r.library.particles.size(), sp.grains.size());
  double worst_iou = 1;
  for (const auto& p : r.library.particles) {
    ASSERT_TRUE(p.label);
    const SyntheticGrain& t = sp.grains[*p.label - 1];
    const RecoveryScore s = score_recovery(t, p);
    SCOPED_TRACE("label " + std::to_string(*p.label));
    EXPECT_LT(std::abs(s.volume_error), 0.04);
    EXPECT_GT(s.iou, 0.95);
    EXPECT_LT(s.centre_error, 0.02);
    if (std::isfinite(s.axis_error_deg)) {
      EXPECT_LT(s.axis_error_deg, 5.0);
    }
    worst_iou = std::min(worst_iou, s.iou);
    // The pose is in the specimen frame: the fitted centre is where the grain is.
    EXPECT_LT((p.pose.centre - t.centre).norm(), 0.1 * so.voxels_per_diameter);
    EXPECT_TRUE(p.fit);
    EXPECT_TRUE(p.descriptors.contains("voxels"));
    EXPECT_TRUE(p.descriptors.contains("scan"));
    EXPECT_TRUE(p.descriptors.contains("fitted"));
  }
  // A wrong pose or shape scores low: the score can fail.
  library::Particle moved = r.library.particles[0];
  moved.pose.centre.x() += 0.3 * so.voxels_per_diameter;
  EXPECT_LT(score_recovery(sp.grains[*moved.label - 1], moved).iou, 0.8);
  RecordProperty("worst_iou", std::to_string(worst_iou));
}

TEST(CtCli, VolumeToLibraryAndBadInput) {
  const fs::path vol = scratch("spec.nrrd"), truth = scratch("truth.json"), lib = scratch("lib.json"),
                 log = scratch("log.txt");
  fs::remove(lib);
  ASSERT_EQ(run("ct-synth -o " + vol.string() + " --truth " + truth.string() +
                    " --dims 48 --voxels-per-diameter 14 --grains 3 --touching 1 --seed 3 --gzip",
                log.string()), 0) << slurp(log);
  ASSERT_EQ(run("ct " + vol.string() + " -o " + lib.string() + " --voxel-size 0.5 --origin 10,20,30 -q --starts 1",
                log.string()), 0) << slurp(log);
  const library::Library L = library::read_library(lib.string());
  const library::Library T = library::read_library(truth.string());
  ASSERT_EQ(L.particles.size(), T.particles.size());
  EXPECT_EQ(L.info.at("generator"), "grains ct");
  EXPECT_EQ(L.info.at("voxel_size")[0], 0.5);
  for (const auto& p : L.particles) {
    ASSERT_TRUE(p.label);
    const library::Particle* t = T.find("label-" + std::to_string(*p.label));
    ASSERT_NE(t, nullptr);
    // --voxel-size and --origin put the specimen frame at origin + 0.5 x index.
    const Vec3 expect = Vec3(10, 20, 30) + 0.5 * t->pose.centre;
    EXPECT_LT((p.pose.centre - expect).norm(), 0.5) << "label " << *p.label;
    EXPECT_EQ(p.source, vol.string());
  }
  ASSERT_EQ(run("ct-score " + truth.string() + " " + truth.string(), log.string()), 0);
  EXPECT_NE(slurp(log).find("\"matched\": 3"), std::string::npos) << slurp(log);

  // Bad input: exit 2, one line naming the file; the existing library is untouched.
  const auto before = slurp(lib);
  const fs::path bad = scratch("bad.nrrd");
  {
    std::ofstream out(bad, std::ios::binary);
    out << "NRRD0004\ntype: double\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\n" << std::string(64, '\0');
  }
  EXPECT_EQ(run("ct " + bad.string() + " -o " + lib.string(), log.string()), 2);
  EXPECT_NE(slurp(log).find("bad.nrrd:2: key \"type\""), std::string::npos) << slurp(log);
  fs::resize_file(vol, fs::file_size(vol) / 2);
  EXPECT_EQ(run("ct " + vol.string() + " -o " + lib.string(), log.string()), 2);
  EXPECT_NE(slurp(log).find("truncated"), std::string::npos) << slurp(log);
  EXPECT_EQ(run("ct " + scratch("missing.tif").string() + " -o " + lib.string(), log.string()), 2);
  EXPECT_EQ(run("ct " + bad.string() + " -o " + lib.string() + " --voxel-size 0,1,1", log.string()), 2);
  EXPECT_NE(slurp(log).find("--voxel-size"), std::string::npos) << slurp(log);
  EXPECT_EQ(slurp(lib), before);
}

TEST(CtLibrary, LabelKeyIsValidated) {
  nlohmann::json j = {{"format", "grains-library"},
                      {"version", 1},
                      {"particles", {{{"id", "g"}, {"label", 12}, {"shape", {{"r", {1, 1, 1, 1, 1, 1}}, {"eps", {1, 1}}}}}}}};
  EXPECT_EQ(*library::library_from_json(j, "lib.json").particles[0].label, 12);
  EXPECT_EQ(library::to_json(library::library_from_json(j, "lib.json")).at("particles")[0].at("label"), 12);
  j["particles"][0]["label"] = -3;
  try {
    library::library_from_json(j, "lib.json");
    FAIL() << "a negative label was accepted";
  } catch (const library::LibraryError& e) {
    EXPECT_NE(std::string(e.what()).find("lib.json: particles[0] (id \"g\"): key label"), std::string::npos) << e.what();
  }
  j["particles"][0].erase("label");
  EXPECT_FALSE(library::library_from_json(j, "lib.json").particles[0].label);
}
