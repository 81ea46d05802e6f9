// `grains plot` end to end: synthetic run folders in, PNG files (checked by their magic
// bytes) and remakeable .gp scripts out; bad input exits 2 with a message naming the problem.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace fs = std::filesystem;

namespace {

const fs::path kGrains = fs::path(GRAINS_BINARY_DIR) / "bin" / "grains";

// A shell-quoted path (the test folders have no quotes in them).
std::string q(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += "'";
  return s;
}

bool have_gnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

struct Result {
  int rc;
  std::string out;
};

Result run(const std::string& args, const std::string& env = "") {
  const fs::path log = fs::path(GRAINS_BINARY_DIR) / "test_output" / "demio" / ("plot_log_" + std::to_string(::getpid()));
  fs::create_directories(log.parent_path());
  const std::string cmd = env + " '" + kGrains.string() + "' plot " + args + " > '" + log.string() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, ss.str()};
}

fs::path fresh(const std::string& name) {
  fs::path d = fs::path(GRAINS_BINARY_DIR) / "test_output" / "demio" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_run(const fs::path& dir, double k) {
  fs::create_directories(dir);
  std::ofstream e(dir / "energy.csv");
  e << "# written by a test\ntime,kinetic,potential,total,coordination_mean,void_ratio,wall_top_stress,wall_top_z\n";
  for (int i = 0; i < 50; ++i) {
    const double t = 0.01 * i, ke = std::exp(-20 * k * t) + 1e-12;
    e << t << "," << ke << "," << 10 - t << "," << 10 - t + ke << "," << 6 * (1 - std::exp(-t)) << "," << 0.8 - 0.1 * t
      << "," << 1e3 * t << "," << 4 - t << "\n";
  }
  std::ofstream x(dir / "triaxial.csv");
  x << "step,axial_strain,q,p,volumetric_strain,mean_normal_force,coordination_number\n";
  for (int i = 0; i < 40; ++i) {
    const double ea = 0.01 * i;
    x << i << "," << ea << "," << 1e5 * k * ea / (0.02 + ea) << ",1e5," << -0.01 * ea + 0.05 * ea * ea << "," << 1 + ea
      << "," << 6 - ea << "\n";
  }
}

bool is_png(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.gcount() == 8 && std::string(magic, 8) == std::string("\x89PNG\r\n\x1a\n", 8) && fs::file_size(p) > 100;
}

}  // namespace

TEST(Plot, TwoRunsGiveTriaxialAndSeriesFigures) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path d = fresh("plot_runs");
  write_run(d / "dense", 1.0);
  write_run(d / "loose", 0.7);
  const fs::path out = d / "figs";
  const Result r = run(q(d / "dense") + " " + q(d / "loose") + " -o " + q(out));
  ASSERT_EQ(r.rc, 0) << r.out;
  for (const char* name : {"fig25_stress_ratio_volumetric_strain", "fig26_normal_force_coordination", "energy_energy",
                           "energy_coordination", "energy_void_ratio", "energy_stress", "energy_walls", "triaxial_q"}) {
    EXPECT_TRUE(is_png(out / (std::string(name) + ".png"))) << name << "\n" << r.out;
    EXPECT_TRUE(fs::exists(out / (std::string(name) + ".gp"))) << name;
  }
  // both runs are in the legend of the triaxial figure
  std::ifstream gp(out / "fig25_stress_ratio_volumetric_strain.gp");
  std::stringstream s;
  s << gp.rdbuf();
  EXPECT_NE(s.str().find("title 'dense'"), std::string::npos) << s.str();
  EXPECT_NE(s.str().find("title 'loose'"), std::string::npos) << s.str();
  // no temporaries left
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  // the script alone remakes the figure
  const fs::path again = d / "again.png";
  const std::string cmd = "cd '" + out.string() + "' && gnuplot -e \"outfile='" + again.string() +
                          "'\" fig26_normal_force_coordination.gp > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(is_png(again));
}

TEST(Plot, RunsOfTheSameNameAreLabelledByTheirParentFolder) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path d = fresh("plot_same_names");
  write_run(d / "before" / "spheres", 1.0);
  write_run(d / "after" / "spheres", 0.7);
  write_run(d / "after" / "poly", 0.8);
  const fs::path out = d / "figs";
  const Result r = run(q(d / "before" / "spheres") + " " + q(d / "after" / "spheres") + " " + q(d / "after" / "poly") +
                       " -o " + q(out));
  ASSERT_EQ(r.rc, 0) << r.out;
  std::ifstream gp(out / "fig25_stress_ratio_volumetric_strain.gp");
  std::stringstream s;
  s << gp.rdbuf();
  EXPECT_NE(s.str().find("title 'before/spheres'"), std::string::npos) << s.str();
  EXPECT_NE(s.str().find("title 'after/spheres'"), std::string::npos) << s.str();
  EXPECT_NE(s.str().find("title 'poly'"), std::string::npos) << s.str();  // unique: its own name
  EXPECT_EQ(s.str().find("#2"), std::string::npos) << s.str();
}

TEST(Plot, OneRunDefaultsToItsPlotsFolderAndSelectedColumns) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path d = fresh("plot_one");
  write_run(d / "run", 1.0);
  Result r = run(q(d / "run"));
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_TRUE(is_png(d / "run" / "plots" / "energy_energy.png"));
  r = run(q(d / "run") + " -c q -c p -o " + q(d / "sel"));
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_TRUE(is_png(d / "sel" / "triaxial_selected.png"));
  EXPECT_FALSE(fs::exists(d / "sel" / "energy_energy.png"));
}

TEST(Plot, PerStageDistributionsBecomeOneHistogram) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path d = fresh("plot_hist");
  fs::create_directories(d / "run");
  {
    std::ofstream h(d / "run" / "coordination.csv");
    h << "coordination,stage,count,fraction\n";
    for (int st = 0; st < 2; ++st)
      for (int z = 0; z < 12; ++z) h << z << "," << st << "," << 10 * z << "," << 0.01 * z << "\n";
  }
  const Result r = run(q(d / "run") + " -o " + q(d / "out"));
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_TRUE(is_png(d / "out" / "coordination_histogram.png"));
  EXPECT_FALSE(fs::exists(d / "out" / "coordination_count.png"));  // not plotted as series
  std::ifstream gp(d / "out" / "coordination_histogram.gp");
  std::stringstream s;
  s << gp.rdbuf();
  EXPECT_NE(s.str().find("title 'stage 0'"), std::string::npos) << s.str();
  EXPECT_NE(s.str().find("title 'stage 1'"), std::string::npos) << s.str();
}

TEST(Plot, BadInputExitsTwoWithANamedError) {
  const fs::path d = fresh("plot_bad");
  Result r = run(q(d / "missing"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("no such run folder"), std::string::npos) << r.out;

  fs::create_directories(d / "empty");
  r = run(q(d / "empty"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("no .csv"), std::string::npos) << r.out;

  fs::create_directories(d / "ragged");
  std::ofstream(d / "ragged" / "bad.csv") << "time,a,b\n0,1,2\n1,2\n";
  r = run(q(d / "ragged"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("bad.csv:3: 2 fields, the header has 3"), std::string::npos) << r.out;

  fs::create_directories(d / "text");
  std::ofstream(d / "text" / "bad.csv") << "# c\ntime,a\n0,1\n1,oops\n";
  r = run(q(d / "text"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("bad.csv:4: column 'a': 'oops' is not a number"), std::string::npos) << r.out;

  fs::create_directories(d / "noheader");
  std::ofstream(d / "noheader" / "bad.csv") << "0,1\n1,2\n";
  r = run(q(d / "noheader"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("bad.csv:1: the first line must be a header"), std::string::npos) << r.out;

  write_run(d / "a", 1);
  write_run(d / "b", 1);
  r = run(q(d / "a") + " " + q(d / "b"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("-o OUT_DIR"), std::string::npos) << r.out;
}

TEST(Plot, MissingGnuplotIsAClearError) {
  const fs::path d = fresh("plot_nognuplot");
  write_run(d / "run", 1.0);
  const Result r = run(q(d / "run"), "GRAINS_GNUPLOT=/nonexistent/gnuplot");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.out.find("gnuplot not found"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gnuplot-nox"), std::string::npos) << r.out;
}
