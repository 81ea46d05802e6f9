// `grains plot` scripts are relocatable: they name the CSV files relative to their own
// folder, so a committed or moved results folder still remakes its figures, from any
// working directory.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace fs = std::filesystem;

namespace {

bool is_png(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.gcount() == 8 && std::string(magic, 8) == std::string("\x89PNG\r\n\x1a\n", 8) && fs::file_size(p) > 100;
}

}  // namespace

TEST(PlotRelocate, ScriptsUseRelativePathsAndSurviveAMove) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path root = fs::path(GRAINS_BINARY_DIR) / "test_output" / "demio" / ("relocate_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const fs::path a = root / "a";
  fs::create_directories(a / "run1");
  {
    std::ofstream x(a / "run1" / "triaxial.csv");
    x << "step,axial_strain,q,p,volumetric_strain,mean_normal_force,coordination_number\n";
    for (int i = 0; i < 20; ++i)
      x << i << "," << 0.01 * i << "," << 1e5 * i / (2.0 + i) << ",1e5," << -0.001 * i << ",1," << 6 - 0.01 * i << "\n";
  }
  std::ostringstream c;  // (a stream: GCC 12 warns falsely on "'" + std::string temporaries)
  c << "'" << (fs::path(GRAINS_BINARY_DIR) / "bin" / "grains").string() << "' plot '" << (a / "run1").string()
    << "' -o '" << (a / "results" / "plots").string() << "' > /dev/null 2>&1";
  const std::string cmd = c.str();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const fs::path gp = a / "results" / "plots" / "fig25_stress_ratio_volumetric_strain.gp";
  std::stringstream s;
  s << std::ifstream(gp).rdbuf();
  EXPECT_EQ(s.str().find(root.string()), std::string::npos) << "absolute path in the script:\n" << s.str();
  EXPECT_NE(s.str().find("'../../run1/triaxial.csv'"), std::string::npos) << s.str();

  // Move the whole tree; remake from an unrelated folder, by the script's path alone.
  const fs::path b = root / "moved";
  fs::rename(a, b);
  const fs::path png = b / "results" / "plots" / "fig25_stress_ratio_volumetric_strain.png";
  fs::remove(png);
  std::ostringstream c2;
  c2 << "cd / && gnuplot '" << (b / "results" / "plots" / gp.filename()).string() << "' > /dev/null 2>&1";
  const std::string again = c2.str();
  ASSERT_EQ(std::system(again.c_str()), 0);
  EXPECT_TRUE(is_png(png));
  fs::remove_all(root);
}
