// `grains fit` exit codes for implausible fits: one grain -> 1 (nothing written), a batch ->
// 3 with the reason per grain and the library of the others.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "grains/fit/sample.h"
#include "grains/library/library.h"

namespace fs = std::filesystem;
using namespace grains;

namespace {

int run(const std::string& args, const std::string& log) {
  const std::string cmd = std::string(GRAINS_BINARY_DIR) + "/bin/grains " + args + " >" + log + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kScans = std::string(GRAINS_SHARED_DIR) + "/data/scans";

}  // namespace

TEST(FitCli, ImplausibleSingleFitFailsAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / "grains_fit_cli_single";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Half a grain, the other half missing: the free side's radius runs far beyond the points.
  fit::SampleOptions o;
  o.n = 2000;
  o.missing = 0.5;
  const auto pts = fit::sample_surface(PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.5}, 0.7, 1.2), Vec3(2, -1, 0.5),
                                       Eigen::Quaterniond::Identity(), o);
  {
    std::ofstream out(dir / "half.xyz");
    out.precision(17);
    for (const Vec3& p : pts) out << p.x() << " " << p.y() << " " << p.z() << "\n";
  }
  const fs::path log = dir / "log.txt";
  EXPECT_EQ(run("fit " + (dir / "half.xyz").string() + " -o " + (dir / "lib.json").string() + " -q", log.string()), 1)
      << slurp(log);
  EXPECT_FALSE(fs::exists(dir / "lib.json"));
  const std::string text = slurp(log);
  EXPECT_NE(text.find("half.xyz: implausible fit"), std::string::npos) << text;
  EXPECT_NE(text.find("extent"), std::string::npos) << text;
}

TEST(FitCli, InsideOutsideOnAAAFailsInABatch) {
  // The degenerate case: the inside-outside objective on ibois AAA puts a radius at
  // 7 m for a 0.2 m stone (384 x its volume). In a batch it is reported and the rest kept.
  if (!fs::exists(kScans)) GTEST_SKIP() << kScans << " missing";
  const fs::path dir = fs::temp_directory_path() / "grains_fit_cli_batch";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path log = dir / "log.txt", lib = dir / "lib.json";
  const std::string aaa = kScans + "/ibois_stones_MIT/ibois_stone_AAA_lowres_mesh.ply";
  const std::string needle = std::string(GRAINS_SOURCE_DIR) + "/data/scans/needle_1to8.xyz";
  EXPECT_EQ(run("fit " + aaa + " " + needle + " -o " + lib.string() + " --objective inside-outside --max-points 3000 -q",
                log.string()),
            3)
      << slurp(log);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("ibois_stone_AAA_lowres_mesh.ply: implausible fit (inside-outside objective): fitted volume"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("x the scan's closed mesh volume"), std::string::npos) << text;
  const library::Library l = library::read_library(lib.string());
  ASSERT_EQ(l.particles.size(), 1u);
  EXPECT_EQ(l.particles[0].id, "needle_1to8");
}
