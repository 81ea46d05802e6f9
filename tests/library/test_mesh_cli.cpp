// `grains mesh --library LIB --id ID` writes the fitted grain posed in its scan's frame.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "grains/library/library.h"
#include "grains/shape/mass_properties.h"

namespace fs = std::filesystem;
using namespace grains;

namespace {

int run(const std::string& args) {
  const std::string cmd = std::string(GRAINS_BINARY_DIR) + "/bin/grains " + args + " >/dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST(MeshLibraryCli, GrainIsPosedInItsScanFrame) {
  const fs::path dir = fs::temp_directory_path() / "grains_mesh_library_cli";
  fs::create_directories(dir);
  library::Library lib;
  library::Particle p;
  p.id = "stone-1";
  p.source = "synthetic";
  p.shape = PolySuperellipsoid({1.0, 0.5, 0.8, 0.6, 0.4, 0.7}, 0.7, 1.2);
  p.pose.centre = Vec3(300.0, -120.0, 40.0);
  p.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Vec3(1, 2, 3).normalized()));
  p.properties = library::properties_of(p.shape);
  lib.particles.push_back(p);
  const std::string path = (dir / "lib.json").string(), out = (dir / "grain.obj").string();
  library::write_library(lib, path);

  ASSERT_EQ(run("mesh --library " + path + " --id stone-1 --resolution 8 -o " + out), 0);
  // The mesh's vertices are the shape's surface mapped by the pose: check each lies on the
  // surface once mapped back (F = 1) and that the mesh is not left at the origin.
  std::ifstream in(out);
  std::string line;
  int n = 0;
  const Mat3 r = p.pose.orientation.toRotationMatrix();
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream s(line.substr(2));
    Vec3 v;
    s >> v.x() >> v.y() >> v.z();
    const Vec3 local = r.transpose() * (v - p.pose.centre);
    EXPECT_NEAR(p.shape.inside_outside(local), 1.0, 1e-6);
    ++n;
  }
  EXPECT_GT(n, 100);

  EXPECT_EQ(run("mesh --library " + path + " --id nope -o " + out), 2);
  EXPECT_EQ(run("mesh --library " + path + " -o " + out), 2);
  EXPECT_EQ(run("mesh --library " + (dir / "missing.json").string() + " --id stone-1 -o " + out), 2);
  fs::remove_all(dir);
}
