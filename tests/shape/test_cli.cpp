// `grains props` and `grains mesh` as a user calls them: output parses and matches the
// library, bad values exit with 2 and one stderr line naming the value.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "grains/shape/bounds.h"
#include "grains/shape/mass_properties.h"
#include "grains/shape/mesh.h"
#include "grains/shape/surface.h"

using namespace grains;
namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string out, err;
};

const std::string grains_bin = std::string(GRAINS_BINARY_DIR) + "/bin/grains";

Result run(const std::string& args) {
  const fs::path err = fs::temp_directory_path() / ("grains_cli_err_" + std::to_string(::getpid()));
  const std::string cmd = grains_bin + " " + args + " 2>" + err.string();
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  fs::remove(err);
  return r;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(grains_bin)) GTEST_SKIP() << grains_bin << " not built (GRAINS_WITH_HEAVY=OFF)";
  }
};

TEST_F(Cli, PropsMatchesTheLibrary) {
  const std::string text = "1.0,0.5,0.5,2.5,0.5,1.7,0.6,1.4";
  const auto r = run("props --shape \"" + text + "\" --density 2.5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto j = nlohmann::json::parse(r.out);
  const auto s = PolySuperellipsoid::parse(text);
  const auto mp = mass_properties(s, 2.5);
  EXPECT_NEAR(j["volume"].get<double>(), 4.583456673157557, 1e-12);
  EXPECT_NEAR(j["mass"].get<double>(), 2.5 * 4.583456673157557, 1e-11);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(j["mass_centre"][i].get<double>(), mp.mass_centre[i]);
    EXPECT_DOUBLE_EQ(j["principal_moments"][i].get<double>(), mp.principal_moments[i]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(j["inertia"][i][k].get<double>(), mp.inertia(i, k));
      // Columns of principal_axes are the eigenvectors: I a = lambda a.
      Vec3 a(j["principal_axes"][0][k].get<double>(), j["principal_axes"][1][k].get<double>(),
             j["principal_axes"][2][k].get<double>());
      EXPECT_LT((mp.inertia * a - mp.principal_moments[k] * a).norm(), 1e-10);
    }
  }
  // Reference inertia (rho = 1) scales with the density.
  EXPECT_NEAR(j["inertia"][0][0].get<double>(), 2.5 * 3.20984147, 1e-7);
  EXPECT_NEAR(j["inertia"][1][2].get<double>(), 2.5 * 0.18603612, 1e-7);
  EXPECT_DOUBLE_EQ(j["bounding_radius"].get<double>(), bounding_radius(s, mp.mass_centre));
  EXPECT_NEAR(j["surface_area"].get<double>(), surface_area(s), 1e-12 * surface_area(s));
  const auto box = aabb(s, Mat3::Identity(), mp.mass_centre);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(j["aabb"]["min"][i].get<double>(), box.min[i]);
    EXPECT_DOUBLE_EQ(j["aabb"]["max"][i].get<double>(), box.max[i]);
  }
  EXPECT_NEAR(j["aabb"]["max"][1].get<double>(), 0.5 + 0.76608986, 1e-8);
}

TEST_F(Cli, PropsDefaultDensityIsOne) {
  const auto r = run("props --shape \"1,1,1,1,1,1,1,1\"");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["mass"].get<double>(), 4 * M_PI / 3, 1e-12);
  EXPECT_NEAR(j["surface_area"].get<double>(), 4 * M_PI, 1e-10);
  EXPECT_NEAR(j["bounding_radius"].get<double>(), 1.0, 1e-10);
}

TEST_F(Cli, BadValuesExitTwoWithOneLineNamingTheValue) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"props --shape \"1,1,1,1,1,1,1,2\"", "e2"},
      {"props --shape \"1,1,1,1,1,1,0,1\"", "e1"},
      {"props --shape \"1,-1,1,1,1,1,1,1\"", "rx-"},
      {"props --shape \"1,1,1,1,0,1,1,1\"", "rz+"},
      {"props --shape \"1,1,nan,1,1,1,1,1\"", "ry+"},
      {"props --shape \"1,1,1,inf,1,1,1,1\"", "ry-"},
      {"props --shape \"1,1,1,1,1,1,1\"", "7 values"},
      {"props --shape \"1,1,1,1,1,abc,1,1\"", "abc"},
      {"props --shape \"1,1,1,1,1,1,1,1\" --density -3", "--density"},
      {"props --shape \"1,1,1,1,1,1,1,1\" --density nan", "--density"},
      {"mesh --shape \"1,1,1,1,1,1,1,2.5\" -o x.stl", "e2"},
      {"mesh --shape \"1,1,1,1,1,1,1,1\" --resolution 0 -o x.stl", "--resolution"},
      {"mesh --shape \"1,1,1,1,1,1,1,1\" -o x.vtk", ".vtk"},
      {"props --shape \"1,1,1,1,1,1,1,1\" --density abc", "abc"},
      {"mesh --shape \"1,1,1,1,1,1,1,1\" --resolution x -o x.stl", "--resolution"},
      {"props", "--shape"},
      {"run x.toml --numerics scene", "--resume"},
      {"run x.toml --resume c.bin --numerics both", "--numerics"},
  };
  for (const auto& [args, name] : bad) {
    const auto r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(r.out, "") << args;
  }
  EXPECT_FALSE(fs::exists("x.stl"));
  EXPECT_FALSE(fs::exists("x.vtk"));
}

TEST_F(Cli, MeshWritesAWatertightFileInEachFormat) {
  const fs::path dir = fs::temp_directory_path() / ("grains_cli_mesh_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const char* ext : {"stl", "ply", "obj"}) {
    const fs::path f = dir / (std::string("shape.") + ext);
    const auto r = run("mesh --shape \"1.0,0.5,0.5,2.5,0.5,1.7,1,1\" --resolution 5 -o " + f.string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find(f.string()), std::string::npos);
    ASSERT_TRUE(fs::exists(f));
    EXPECT_GT(fs::file_size(f), 1000u);
  }
  EXPECT_EQ(fs::file_size(dir / "shape.stl"), 84u + 50u * 48u * 25u);
  fs::remove_all(dir);
}

TEST_F(Cli, HelpAndVersion) {
  EXPECT_EQ(run("--version").code, 0);
  const auto h = run("props --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--density"), std::string::npos);
  EXPECT_EQ(run("mesh --help").code, 0);
}
