// The library file format: round trip, atomic writes, and named errors for bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "grains/library/library.h"

using namespace grains;
using namespace grains::library;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("grains_library_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

Library sample_library() {
  Library lib;
  lib.info = {{"generator", "test"}};
  Particle a;
  a.id = "a";
  a.source = "scan,with \"comma\".ply";
  a.shape = PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4);
  a.pose.centre = Vec3(326.1, -137.2, 381.3);
  a.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  a.properties = properties_of(a.shape);
  a.descriptors = {{"sphericity", 0.8}, {"zingg", "disc"}, {"axes", {{"L", 1.0}, {"I", 0.5}}}};
  fit::FitReport r;
  r.solver = "ceres";
  r.objective = "radial";
  r.status = "CONVERGENCE";
  r.converged = true;
  r.iterations = 17;
  r.rms_distance = 0.001;
  r.max_distance = 0.004;
  r.fitted_volume = a.properties.volume;
  r.mesh_volume = 4.5;
  r.notes = {"hello"};
  a.fit = r;
  Particle b;
  b.id = "b";
  b.source = "generated";
  b.shape = PolySuperellipsoid::sphere(0.3);
  b.properties = properties_of(b.shape);
  lib.particles = {a, b};
  return lib;
}

std::string error_of(const fs::path& p) {
  try {
    read_library(p.string());
  } catch (const LibraryError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(LibraryFormat, RoundTripIsExact) {
  const auto dir = temp_dir();
  const Library lib = sample_library();
  const auto path = (dir / "lib.json").string();
  write_library(lib, path);
  const Library back = read_library(path);
  ASSERT_EQ(back.particles.size(), 2u);
  const Particle& a = back.particles[0];
  EXPECT_EQ(a.id, "a");
  EXPECT_EQ(a.source, lib.particles[0].source);
  EXPECT_TRUE(a.shape == lib.particles[0].shape);  // 17 digits: bit-exact
  EXPECT_EQ(a.pose.centre, lib.particles[0].pose.centre);
  EXPECT_NEAR(a.pose.orientation.angularDistance(lib.particles[0].pose.orientation), 0.0, 1e-15);
  EXPECT_EQ(a.properties.inertia, lib.particles[0].properties.inertia);
  EXPECT_EQ(a.descriptors, lib.particles[0].descriptors);
  ASSERT_TRUE(a.fit.has_value());
  EXPECT_EQ(a.fit->iterations, 17);
  EXPECT_EQ(a.fit->rms_distance, 0.001);
  EXPECT_EQ(*a.fit->mesh_volume, 4.5);
  EXPECT_FALSE(a.fit->hull_volume.has_value());
  EXPECT_EQ(a.fit->notes, std::vector<std::string>{"hello"});
  EXPECT_FALSE(back.particles[1].fit.has_value());
  EXPECT_EQ(back.info["generator"], "test");
  EXPECT_NE(back.find("b"), nullptr);
  EXPECT_EQ(back.find("zz"), nullptr);
  // Writing what was read gives the same file.
  const auto path2 = (dir / "lib2.json").string();
  write_library(back, path2);
  std::ifstream f1(path), f2(path2);
  std::stringstream s1, s2;
  s1 << f1.rdbuf();
  s2 << f2.rdbuf();
  EXPECT_EQ(s1.str(), s2.str());
  // No temporary file is left behind.
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos);
}

TEST(LibraryFormat, MinimalParticleGetsPropertiesComputed) {
  const auto dir = temp_dir();
  write_text(dir / "min.json", R"({"format":"grains-library","version":1,"particles":[
    {"id":"s","shape":{"r":[1,1,1,1,1,1],"eps":[1,1]}}]})");
  const Library lib = read_library((dir / "min.json").string());
  ASSERT_EQ(lib.particles.size(), 1u);
  EXPECT_NEAR(lib.particles[0].properties.volume, 4.0 * M_PI / 3.0, 1e-12);
  EXPECT_NEAR(equivalent_diameter(lib.particles[0].properties.volume), 2.0, 1e-12);
}

TEST(LibraryFormat, BadFilesGiveNamedErrors) {
  const auto dir = temp_dir();
  const std::string ok_particle = R"({"id":"p0","shape":{"r":[1,1,1,1,1,1],"eps":[1,1]}})";
  struct Case {
    std::string name, text;
    std::vector<std::string> expect;  // substrings of the message
  };
  const std::vector<Case> cases = {
      {"empty.json", "", {"empty.json", "empty"}},
      {"syntax.json", "{\n\"format\": \"grains-library\",\n\"version\": 1,,\n}", {"syntax.json:3", "not valid JSON"}},
      {"format.json", R"({"format":"other","version":1,"particles":[]})", {"format.json", "key format", "other"}},
      {"version.json", R"({"format":"grains-library","version":2,"particles":[]})", {"key version", "unsupported version 2"}},
      {"noparticles.json", R"({"format":"grains-library","version":1})", {"missing key \"particles\""}},
      {"eps.json", R"({"format":"grains-library","version":1,"particles":[)" + ok_particle +
                       R"(,{"id":"bad","shape":{"r":[1,1,1,1,1,1],"eps":[1,2.5]}}]})",
       {"eps.json", "particles[1]", "id \"bad\"", "key shape", "e2"}},
      {"r.json", R"({"format":"grains-library","version":1,"particles":[{"id":"x","shape":{"r":[1,1,1,1,1],"eps":[1,1]}}]})",
       {"particles[0]", "key shape.r", "6 numbers"}},
      {"rstr.json", R"({"format":"grains-library","version":1,"particles":[{"id":"x","shape":{"r":[1,1,"a",1,1,1],"eps":[1,1]}}]})",
       {"key shape.r[2]", "expected a number"}},
      {"dup.json", R"({"format":"grains-library","version":1,"particles":[)" + ok_particle + "," + ok_particle + "]}",
       {"particles[1]", "duplicate id \"p0\""}},
      {"quat.json", R"({"format":"grains-library","version":1,"particles":[{"id":"q","shape":{"r":[1,1,1,1,1,1],"eps":[1,1]},"pose":{"centre":[0,0,0],"quaternion":[1,1,0,0]}}]})",
       {"key pose.quaternion", "unit quaternion"}},
      {"noid.json", R"({"format":"grains-library","version":1,"particles":[{"shape":{"r":[1,1,1,1,1,1],"eps":[1,1]}}]})",
       {"particles[0]", "missing key \"id\""}},
      {"fit.json", R"({"format":"grains-library","version":1,"particles":[{"id":"f","shape":{"r":[1,1,1,1,1,1],"eps":[1,1]},"fit":{"rms_distance":0.1}}]})",
       {"key fit", "missing key \"max_distance\""}},
  };
  for (const auto& c : cases) {
    write_text(dir / c.name, c.text);
    const std::string msg = error_of(dir / c.name);
    ASSERT_FALSE(msg.empty()) << c.name << " was accepted";
    for (const auto& s : c.expect) EXPECT_NE(msg.find(s), std::string::npos) << c.name << ": \"" << msg << "\" lacks \"" << s << "\"";
  }
  const std::string missing = error_of(dir / "does_not_exist.json");
  EXPECT_NE(missing.find("cannot open"), std::string::npos) << missing;
}

TEST(LibraryFormat, FailedWriteLeavesOldFile) {
  const auto dir = temp_dir();
  const auto path = (dir / "keep.json").string();
  write_library(sample_library(), path);
  EXPECT_THROW(write_library(sample_library(), (dir / "no_such_dir" / "x.json").string()), LibraryError);
  EXPECT_NO_THROW(read_library(path));
}

TEST(LibraryFormat, CsvHasHeaderRowsAndDescriptorColumns) {
  const std::string csv = to_csv(sample_library());
  std::istringstream in(csv);
  std::string header, row1, row2, extra;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header.rfind("id,source,rx+,rx-", 0), 0u);
  EXPECT_NE(header.find("descriptor.sphericity"), std::string::npos);
  EXPECT_NE(header.find("descriptor.axes.L"), std::string::npos);
  EXPECT_EQ(row1.rfind("a,\"scan,with \"\"comma\"\".ply\",1,0.5,0.5,2.5", 0), 0u) << row1;
  EXPECT_EQ(row2.rfind("b,generated,0.3", 0), 0u) << row2;
}
