// The library's commands: `grains mesh --library LIB --id ID` writes the fitted grain posed
// in its scan's frame; `grains library generate --from` warns of a stone fitted twice and
// leaves out the grains --exclude names.
#include <gtest/gtest.h>

#include <array>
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

int run(const std::string& args, const std::string& log = "/dev/null") {
  const std::string cmd = std::string(GRAINS_BINARY_DIR) + "/bin/grains " + args + " >" + log + " 2>&1";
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

TEST(LibraryGenerateCli, WarnsOfAStoneFittedTwiceAndExcludesByName) {
  const fs::path dir = fs::temp_directory_path() / "grains_library_generate_cli";
  fs::create_directories(dir);
  library::Library src;
  auto add = [&](const std::string& id, const std::array<double, 6>& r) {
    library::Particle p;
    p.id = id;
    p.shape = PolySuperellipsoid(r, 0.7, 1.1);
    p.properties = library::properties_of(p.shape);
    src.particles.push_back(p);
  };
  add("coarse", {0.10, 0.08, 0.05, 0.06, 0.03, 0.04});
  add("fine", {0.1005, 0.0798, 0.0502, 0.06, 0.0301, 0.0399});
  add("other", {0.2, 0.2, 0.1, 0.1, 0.05, 0.05});
  const std::string from = (dir / "fitted.json").string(), out = (dir / "lib.json").string();
  const std::string log = (dir / "log.txt").string();
  library::write_library(src, from);
  auto slurp = [](const std::string& f) {
    std::ifstream in(f);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  ASSERT_EQ(run("library generate --from " + from + " -n 20 -o " + out, log), 0);
  EXPECT_NE(slurp(log).find("grains coarse and fine look like one stone fitted twice"), std::string::npos) << slurp(log);
  ASSERT_EQ(run("library generate --from " + from + " -n 20 --exclude coarse -o " + out, log), 0);
  EXPECT_EQ(slurp(log).find("warning"), std::string::npos) << slurp(log);
  for (const auto& p : library::read_library(out).particles) EXPECT_NE(p.source, "resampled:coarse");
  // A name not in the source: a usage error naming it, and the library left as it was.
  const std::string before = slurp(out);
  EXPECT_EQ(run("library generate --from " + from + " -n 20 --exclude coarse,nosuch -o " + out, log), 2);
  EXPECT_NE(slurp(log).find("\"nosuch\": no grain with this id"), std::string::npos) << slurp(log);
  EXPECT_EQ(slurp(out), before);
  EXPECT_EQ(run("library generate -n 20 --exclude coarse -o " + out, log), 2);
  EXPECT_NE(slurp(log).find("--exclude needs --from"), std::string::npos) << slurp(log);
  fs::remove_all(dir);
}
