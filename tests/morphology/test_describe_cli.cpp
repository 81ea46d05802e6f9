// `grains describe` end to end: exit codes of a batch (0 all good, 3 some failed, 2 all
// failed), JSON with nulls for an open scan, and a particle library's shapes.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "grains/library/library.h"
#include "support/io_meshes.h"

namespace fs = std::filesystem;

namespace {

const std::string kGrains = std::string(GRAINS_BINARY_DIR) + "/bin/grains";
const std::string kScans = std::string(GRAINS_SHARED_DIR) + "/data/scans";

int run(const std::string& args) {
  const int status = std::system((kGrains + " describe " + args + " 2>/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(DescribeCli, BatchExitCodesAndJson) {
  if (!fs::exists(kGrains)) GTEST_SKIP() << "grains not built: " << kGrains;
  grains::testmesh::TempDir dir("describe");
  const std::string good = kScans + "/geotaichi_GPL3/geotaichi_sand_250f_ascii.stl";
  const std::string open = kScans + "/eesd_stones_GPL3/eesd_stoneB_iphone_lidar_OPEN_mesh.stl";
  const std::string out = dir.file("d.json");
  EXPECT_EQ(run(good + " " + open + " --json -o " + out), 0);
  const nlohmann::json j = read_json(out);
  ASSERT_EQ(j["grains"].size(), 2u);
  const auto& o = j["grains"][0]["descriptors"];  // inputs are sorted: eesd_ before geotaichi_
  EXPECT_EQ(o["source"], "open mesh");
  EXPECT_TRUE(o["volume"].is_null());
  EXPECT_TRUE(o["undefined"]["volume"].is_string());
  EXPECT_GT(j["grains"][1]["descriptors"]["wadell_sphericity"].get<double>(), 0.8);

  // The same inputs on 1 or 2 threads give the same bytes (hull order is canonical).
  const std::string one = dir.file("t1.json"), two = dir.file("t2.json");
  const std::string cloud = kScans + "/eesd_stones_GPL3/eesd_stone15_scan_pointcloud_normals.ply";
  ASSERT_EQ(run(good + " " + cloud + " " + open + " --json --threads 1 -o " + one), 0);
  ASSERT_EQ(run(good + " " + cloud + " " + open + " --json --threads 2 -o " + two), 0);
  EXPECT_EQ(read_json(one).dump(), read_json(two).dump());

  grains::testmesh::write_text(dir.file("bad.xyz"), "1 2 nan\n");
  EXPECT_EQ(run(good + " " + dir.file("bad.xyz") + " --json -o " + out), 3);
  const nlohmann::json partial = read_json(out);
  EXPECT_EQ(partial["grains"].size(), 1u);
  ASSERT_EQ(partial["failures"].size(), 1u);
  EXPECT_NE(partial["failures"][0]["error"].get<std::string>().find("line 1: non-finite"), std::string::npos);
  EXPECT_EQ(run(dir.file("bad.xyz") + " " + dir.file("missing.ply")), 2);
  EXPECT_EQ(run(dir.file("*.nothing")), 2);  // pattern matching nothing: bad input
}

TEST(DescribeCli, LibraryShapes) {
  if (!fs::exists(kGrains)) GTEST_SKIP() << "grains not built: " << kGrains;
  grains::testmesh::TempDir dir("describe");
  grains::library::Library lib;
  grains::library::Particle p;
  p.id = "g1";
  p.source = "generated";
  p.shape = grains::PolySuperellipsoid({1.0, 0.5, 0.8, 0.8, 0.6, 0.6}, 1.0, 1.0);
  p.properties = grains::library::properties_of(p.shape);
  lib.particles.push_back(p);
  const std::string path = dir.file("lib.json");
  grains::library::write_library(lib, path);
  const std::string out = dir.file("d.json");
  ASSERT_EQ(run(path + " --json -o " + out), 0);
  const nlohmann::json j = read_json(out);
  ASSERT_EQ(j["grains"].size(), 1u);
  EXPECT_EQ(j["grains"][0]["id"], "g1");
  const auto& d = j["grains"][0]["descriptors"];
  EXPECT_EQ(d["source"], "poly-superellipsoid");
  EXPECT_NEAR(d["asymmetry"][0].get<double>(), 0.5 / 1.5, 1e-12);
  EXPECT_NEAR(d["angularity"]["index"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(d["convexity"].get<double>(), 1.0, 0);
}
