// `grains render` end to end: a tiny run folder made by a short `grains run` (60 grains, 400
// steps), rendered offscreen with no display or a dead one (a private Xvfb) and on xvfb-run's, the
// PNG read back and checked by coarse statistics; bad input exits 2 naming the problem and
// leaves an existing picture untouched. ParaViewRoute runs tests/render/paraview_check.py in
// Debian's pvpython when one is there (`make paraview-test`), and is skipped otherwise.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "grains/render/render.h"
#include "support/dem_scratch.h"

namespace fs = std::filesystem;

namespace {

const fs::path kGrains = fs::path(GRAINS_BINARY_DIR) / "bin" / "grains";
const fs::path kOut = fs::path(GRAINS_BINARY_DIR) / "test_output" / "render";

struct Result {
  int rc;
  std::string out;
};

Result sh(const std::string& cmd) {
  fs::create_directories(kOut);
  const fs::path log = kOut / ("log_" + std::to_string(::getpid()));  // per process: tests run side by side
  const int st = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, ss.str()};
}

Result render(const std::string& args, const std::string& env = "env -u DISPLAY") {
  return sh(env + " '" + kGrains.string() + "' render " + args);
}

// The run folder, made once per test program (about a second), named after the test: ctest
// runs each test in its own process, side by side.
const fs::path& run_dir() {
  static const fs::path dir = [] {
    const fs::path d = kOut / (std::string("run_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(d);
    fs::create_directories(kOut);
    // The dem tests' box of dropped blocky-to-sharp grains, falling for 400 steps.
    std::ofstream(d.string() + ".toml")
        << grains::testdem::settling_grains_scene("[[stages]]\nname = \"drop\"\nstop = { steps = 400 }\n")
        << "[output]\ncsv_every = 100\nvtk_every = 200\nprogress = false\n";
    const Result r = sh("'" + kGrains.string() + "' run '" + d.string() + ".toml" + "' -o '" + d.string() +
                        "' --threads 1 --no-progress");
    if (r.rc != 0) ADD_FAILURE() << "grains run failed: " << r.out;
    return d;
  }();
  return dir;
}

struct Stats {
  double foreground = 0;  // fraction of pixels unlike the background (the top-left corner)
  double saturated = 0;   // fraction of coloured pixels (grains; walls and text are grey)
  double mean[3] = {0, 0, 0};
  std::size_t colours = 0;  // distinct colours among the saturated pixels (coarse: 4 bits)
};

Stats stats(const grains::render::Image& im) {
  Stats s;
  const std::size_t n = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height);
  // Rows are bottom to top: the corner at the top left is the last row's first pixel.
  const unsigned char* bg = &im.rgb[3 * (n - static_cast<std::size_t>(im.width))];
  std::set<int> cols;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* p = &im.rgb[3 * i];
    int d = 0;
    for (int c = 0; c < 3; ++c) {
      d = std::max(d, std::abs(p[c] - bg[c]));
      s.mean[c] += p[c];
    }
    if (d > 24) s.foreground += 1;
    const int sat = std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]});
    if (sat > 60) {
      s.saturated += 1;
      cols.insert((p[0] >> 4) << 8 | (p[1] >> 4) << 4 | (p[2] >> 4));
    }
  }
  for (double& m : s.mean) m /= static_cast<double>(n);
  s.foreground /= static_cast<double>(n);
  s.saturated /= static_cast<double>(n);
  s.colours = cols.size();
  return s;
}


TEST(Render, NoDisplayDrawsTheGrainsAtTheAskedSize) {
  const fs::path png = kOut / "id.png";
  fs::remove(png);
  const Result r = render("'" + run_dir().string() + "' -o '" + png.string() + "' --size 320x240");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("frame 2 of 3"), std::string::npos) << r.out;  // the last by default
  EXPECT_NE(r.out.find("60 grains"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(Xvfb)"), std::string::npos) << r.out;
  const auto im = grains::render::read_png(png);
  EXPECT_EQ(im.width, 320);
  EXPECT_EQ(im.height, 240);
  const Stats s = stats(im);
  EXPECT_GT(s.foreground, 0.2) << "mostly background";
  EXPECT_GT(s.saturated, 0.05) << "no coloured grains";
  EXPECT_GT(s.colours, 20u) << "by id every grain has its own colour";
  for (const auto& f : fs::directory_iterator(kOut))
    EXPECT_EQ(f.path().filename().string().find("id.png.tmp"), std::string::npos) << "temporary left: " << f.path();
}

TEST(Render, RepeatsItselfAndTheColourFollowsTheArray) {
  const fs::path a = kOut / "vel_a.png", b = kOut / "vel_b.png", c = kOut / "coord.png";
  ASSERT_EQ(render("'" + run_dir().string() + "' -o '" + a.string() + "' --size 200x150 --color-by velocity").rc, 0);
  // A working $DISPLAY is used as it is: xvfb-run's server, which resets when its last client
  // leaves (render must keep its probe connection open while VTK connects).
  const Result rb = render("'" + run_dir().string() + "' -o '" + b.string() + "' --size 200x150 --color-by velocity",
                           "xvfb-run -a -s '-screen 0 640x480x24'");
  ASSERT_EQ(rb.rc, 0) << rb.out;
  EXPECT_EQ(rb.out.find("(Xvfb)"), std::string::npos) << rb.out;
  // A dead $DISPLAY falls back to a private Xvfb.
  const Result rc = render("'" + run_dir().string() + "' -o '" + c.string() + "' --size 200x150 --color-by velocity:z --frame 0",
                           "env DISPLAY=:987");
  ASSERT_EQ(rc.rc, 0) << rc.out;
  EXPECT_NE(rc.out.find("(Xvfb)"), std::string::npos) << rc.out;
  const Stats sa = stats(grains::render::read_png(a)), sb = stats(grains::render::read_png(b)),
              sc = stats(grains::render::read_png(c));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(sa.mean[k], sb.mean[k], 1.0) << "channel " << k;
  EXPECT_NEAR(sa.foreground, sb.foreground, 0.005);
  // Frame 0 is the start: the grains are higher and all at rest, one colour.
  EXPECT_GT(std::abs(sa.mean[0] - sc.mean[0]) + std::abs(sa.mean[1] - sc.mean[1]) + std::abs(sa.mean[2] - sc.mean[2]), 2.0);
}

TEST(Render, BadInputExitsTwoAndTouchesNothing) {
  const fs::path png = kOut / "keep.png";
  std::ofstream(png) << "not overwritten";
  const std::string run = "'" + run_dir().string() + "'";
  const std::string o = " -o '" + png.string() + "'";
  struct Case {
    std::string args, says;
  };
  fs::create_directories(kOut / "empty");
  fs::create_directories(kOut / "no_frames" / "vtk");
  std::ofstream(kOut / "no_frames" / "vtk" / "particles.pvd")
      << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n  </Collection>\n</VTKFile>\n";
  for (const Case& c : {Case{"'" + (kOut / "nowhere").string() + "'" + o, "no such run folder"},
                        Case{"'" + (kOut / "empty").string() + "'" + o, "no VTK frames"},
                        Case{"'" + (kOut / "no_frames").string() + "'" + o, "lists no frames"},
                        Case{run + o + " --frame 3", "has 3 frame(s), 0 to 2"},
                        Case{run + o + " --frame -4", "--frame -4"},
                        Case{run + o + " --color-by pressure", "no point array 'pressure' (it has: id,"},
                        Case{run + o + " --color-by velocity:w", "'w' is none of them"},
                        Case{run + o + " --color-by shape", "pick one as shape:N"},
                        Case{run + o + " --size 10x10", "16 to 4096"},
                        Case{run + o + " --size big", "WIDTHxHEIGHT"},
                        Case{run + " -o '" + (run_dir() / "vtk" / "particles_000002.vtu").string() + "'", "must be a .png"}}) {
    const Result r = render(c.args);
    EXPECT_EQ(r.rc, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << "\n" << r.out;
  }
  EXPECT_EQ(grains::testdem::slurp(png), "not overwritten");
  EXPECT_GT(fs::file_size(run_dir() / "vtk" / "particles_000002.vtu"), 1000u);
}

// docs/output.md's ParaView route, in ParaView itself. pvpython: $GRAINS_PVPYTHON, else the
// one `make paraview-test` extracts into the build folder, else pvpython on PATH.
TEST(ParaViewRoute, ProgrammableFilterDrawsTheShapes) {
  std::string pv, site;
  const fs::path extracted = fs::path(GRAINS_BINARY_DIR) / "paraview" / "usr";
  if (const char* e = std::getenv("GRAINS_PVPYTHON"); e && *e) {
    pv = e;
  } else if (fs::exists(extracted / "bin" / "pvpython")) {
    pv = (extracted / "bin" / "pvpython").string();
    site = (extracted / "lib" / "python3" / "dist-packages").string();
  } else if (sh("command -v pvpython").rc == 0) {
    pv = "pvpython";
  }
  if (pv.empty()) GTEST_SKIP() << "no pvpython (Debian's ParaView): `make paraview-test` installs it and runs this check";
  if (sh("command -v xvfb-run").rc != 0) GTEST_SKIP() << "no xvfb-run (apt-get install xvfb)";
  // -noreset: pvpython probes the display, disconnects and connects again; xvfb-run's server
  // resets when its last client leaves, and the second connection fails ("bad X server
  // connection ... Aborting").
  const Result r = sh("GRAINS_PARAVIEW_SITE='" + site + "' xvfb-run -a -s '-noreset -screen 0 1280x1024x24' '" + pv + "' '" +
                      GRAINS_SOURCE_DIR "/tests/render/paraview_check.py' '" + run_dir().string() + "' '" +
                      GRAINS_SOURCE_DIR "/docs/paraview_shapes.py' '" + (kOut / "paraview").string() + "'");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("paraview route OK"), std::string::npos) << r.out;
  std::cout << r.out.substr(0, r.out.find("paraview route OK")) << "\n";
}

}  // namespace
