// grains/shape/validate.h and grains/shape/output_file.h: the supported ranges hold at their
// ends (every derived quantity finite, normal, positive where it must be), values just
// outside are refused naming the value and the range, counts and memory are refused before
// anything is allocated, and outputs are never half-written or written over an input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "grains/contact/contact.h"
#include "grains/shape/bounds.h"
#include "grains/shape/mass_properties.h"
#include "grains/shape/mesh.h"
#include "grains/shape/output_file.h"
#include "grains/shape/surface.h"
#include "grains/shape/validate.h"
#include "support/cli_run.h"

using namespace grains;
namespace fs = std::filesystem;
namespace v = grains::validate;

namespace {

bool positive_normal(double x) { return std::isnormal(x) && x > 0; }

// The shapes at the corners of the supported box: smallest and largest radii, the largest
// aspect ratio either way, both exponent ends, and r+ != r- (poly) everywhere.
std::vector<PolySuperellipsoid> corner_shapes() {
  std::vector<PolySuperellipsoid> out;
  for (double e1 : {v::kExponent.lo, v::kExponent.hi})
    for (double e2 : {v::kExponent.lo, v::kExponent.hi}) {
      const double lo = v::kRadius.lo, hi = v::kRadius.hi, a = v::kMaxAspect;
      for (const std::array<double, 6>& r :
           {std::array<double, 6>{lo, lo, lo, lo, lo, lo}, std::array<double, 6>{hi, hi, hi, hi, hi, hi},
            std::array<double, 6>{lo * a, lo, lo, lo * 2, lo, lo}, std::array<double, 6>{hi, hi / a, hi, hi, hi / 2, hi}}) {
        v::shape_params(r, e1, e2, "corner");  // inside the range by construction
        out.emplace_back(r, e1, e2);
      }
    }
  return out;
}

void expect_representable(const PolySuperellipsoid& s) {
  SCOPED_TRACE(::testing::Message() << "shape " << s.params()[0] << " " << s.params()[1] << " e " << s.e1() << " "
                                    << s.e2());
  for (double density : {v::kDensity.lo, 1.0, v::kDensity.hi}) {
    const MassProperties m = mass_properties(s, density);
    EXPECT_TRUE(positive_normal(m.volume));
    EXPECT_TRUE(positive_normal(m.mass)) << density;
    EXPECT_TRUE(m.mass_centre.allFinite());
    EXPECT_TRUE(m.inertia.allFinite());
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(positive_normal(m.principal_moments[i])) << m.principal_moments[i];
  }
  const MassProperties mp = mass_properties(s, 1.0);
  const double br = bounding_radius(s, mp.mass_centre);
  EXPECT_TRUE(positive_normal(br));
  EXPECT_GE(br, 0.5 * s.max_radius());
  // Representability, not accuracy, is the point here: a loose tolerance keeps it fast.
  SurfaceAreaOptions loose;
  loose.rel_tol = 1e-5;
  const SurfaceArea area = surface_area_estimate(s, loose);
  EXPECT_TRUE(positive_normal(area.area));
  for (const Vec3& n : {Vec3(1, 0, 0), Vec3(-1, 2, 3), Vec3(1e-300, -1, 1e300), Vec3(0, 0, -1)}) {
    const Vec3 x = s.support(n);
    EXPECT_TRUE(x.allFinite());
    EXPECT_GT(x.norm(), 0);
  }
  // Meshes are written as float32 STL: every vertex must survive the conversion.
  const TriangleMesh m = surface_mesh(s, 3);
  double vmax = 0;
  for (const Vec3& p : m.vertices)
    for (int k = 0; k < 3; ++k) {
      const float f = static_cast<float>(p[k]);
      ASSERT_TRUE(std::isfinite(f));
      vmax = std::max(vmax, static_cast<double>(std::abs(f)));
    }
  EXPECT_GT(vmax, 0);
  // Contacts: overlapping copies touch, separated copies do not.
  const double size = s.max_radius();
  const Quat q = Quat::Identity();
  const PosedShape a(s, mp.mass_centre, Vec3::Zero(), q);
  const Vec3 far(4 * size, 0, 0);
  const PosedShape b_far(s, mp.mass_centre, far, q);
  const Vec3 extent = aabb(s, Mat3::Identity(), mp.mass_centre).size();
  const PosedShape b_near(s, mp.mass_centre, Vec3(0.5 * extent.x(), 0, 0), q);
  EXPECT_TRUE(contact::collide(a, b_near).touching);
  EXPECT_FALSE(contact::collide(a, b_far).touching);
}

}  // namespace

TEST(SupportedRange, EveryDerivedQuantityIsRepresentableAtTheEnds) {
  for (const auto& s : corner_shapes()) expect_representable(s);
}

TEST(SupportedRange, JustOutsideIsRefusedNamingTheParameterValueAndRange) {
  const double below_r = std::nextafter(v::kRadius.lo, 0.0), above_r = std::nextafter(v::kRadius.hi, INFINITY);
  const double below_e = std::nextafter(v::kExponent.lo, 0.0), above_e = std::nextafter(v::kExponent.hi, INFINITY);
  struct Case {
    std::array<double, 8> p;
    const char* needle;
  };
  const Case cases[] = {
      {{below_r, 1e-30, 1e-30, 1e-30, 1e-30, 1e-30, 1, 1}, "rx+"},
      {{1, 1, 1, 1, 1, above_r, 1, 1}, "rz-"},
      {{1, 1, 1, 1, 1, 1, below_e, 1}, "e1"},
      {{1, 1, 1, 1, 1, 1, 1, above_e}, "e2"},
      {{1, 1, 1, 1, 1, 1, 1e-300, 1}, "e1"},
      {{1e300, 1, 1, 1, 1, 1, 1, 1}, "rx+"},
      {{1e-300, 1, 1, 1, 1, 1, 1, 1}, "rx+"},
      {{1, NAN, 1, 1, 1, 1, 1, 1}, "rx-"},
      {{1, 1, INFINITY, 1, 1, 1, 1, 1}, "ry+"},
      {{1, 1, 1, -1, 1, 1, 1, 1}, "ry-"},
      {{1, 1, 1, 1, 0, 1, 1, 1}, "rz+"},
      {{1, 1, 1, 1, 1, 1, 2, 1}, "e1"},
  };
  for (const auto& c : cases) {
    try {
      v::shape_params(c.p, "lib.json: particles[0]");
      ADD_FAILURE() << "accepted " << c.needle;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("lib.json: particles[0]"), std::string::npos) << m;
      EXPECT_NE(m.find(std::string("parameter ") + c.needle + " = "), std::string::npos) << m;
      EXPECT_TRUE(m.find("supported range [") != std::string::npos || m.find("not finite") != std::string::npos) << m;
    }
  }
  // The aspect ratio: exactly kMaxAspect is accepted, a little more is not.
  EXPECT_NO_THROW(v::shape_params({1e6, 1, 1, 1, 1, 1, 1, 1}, "x"));
  try {
    v::shape_params({1, 1, 1, 1, 1.000001e6, 1, 1, 1}, "x");
    ADD_FAILURE() << "aspect accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rz+"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1e+06"), std::string::npos) << e.what();
  }
  // The shortest spelling of the value is shown, as the user typed it.
  try {
    v::density(1e300, "--density");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--density = 1e+300 is outside the supported range [1e-30, 1e+30]");
  }
  EXPECT_THROW(v::parse_shape("1,1,1,1,1,1,1,1,1", "--shape"), InputError);
  EXPECT_THROW(v::parse_shape("1,1,1,1,1,1,1,x", "--shape"), InputError);
  EXPECT_EQ(v::parse_shape("1,2,1,1,1,1,0.5,1.5", "--shape").e1(), 0.5);
  EXPECT_THROW(v::coordinate(-2e30, "centre"), InputError);
  EXPECT_EQ(v::coordinate(-1e30, "centre"), -1e30);
}

TEST(SupportedRange, CountsAndMemoryAreRefusedBeforeAllocating) {
  const auto t0 = std::chrono::steady_clock::now();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {-5.0, 0.0, 1e12, 2.5, std::nan(""), inf, -inf}) {
    try {
      v::count(bad, 1, 1000000000, "--count");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--count = ", 0), 0u) << e.what();
    }
  }
  EXPECT_EQ(v::count(1e9, 1, 1000000000, "--count"), 1000000000u);
  EXPECT_GT(v::available_memory_bytes(), 0u);
  EXPECT_EQ(v::times(std::uint64_t{1} << 40, std::uint64_t{1} << 40), std::numeric_limits<std::uint64_t>::max());
  try {
    v::memory(v::times(6 * 1024, 1000000000000ULL), "key particles.count", "1000000000000");
    ADD_FAILURE();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("key particles.count = 1000000000000 needs about"), std::string::npos) << m;
    EXPECT_NE(m.find("GiB available"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(v::memory(1024, "x", "1"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

class OutputFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("grains_validate_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::size_t files_in_dir() const {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
    return n;
  }
  fs::path dir;
};

TEST_F(OutputFiles, AFailedWriteLeavesTheExistingFileAndNoTemporary) {
  const fs::path target = dir / "out.json";
  write_file_atomically(target.string(), "old contents\n");
  EXPECT_THROW(
      {
        AtomicFile f(target.string());
        f.write([](std::ostream& o) {
          o << "half";
          throw std::runtime_error("the writer failed");
        });
        f.commit();
      },
      std::runtime_error);
  EXPECT_EQ(test::read_file(target), "old contents\n");
  EXPECT_EQ(files_in_dir(), 1u);
  {
    AtomicFile f(target.string());
    f.write([](std::ostream& o) { o << "never committed"; });
  }
  EXPECT_EQ(test::read_file(target), "old contents\n");
  EXPECT_EQ(files_in_dir(), 1u);
  write_file_atomically(target.string(), "new\n");
  EXPECT_EQ(test::read_file(target), "new\n");
  EXPECT_THROW(write_file_atomically((dir / "no_such_dir" / "x").string(), "x"), OutputError);
}

// A resumed run removes what a killed writer left (is_temporary_name) and nothing else.
TEST_F(OutputFiles, TemporariesAreKnownByName) {
  const AtomicFile f((dir / "particles_000009.vtu").string());
  EXPECT_TRUE(is_temporary_name(fs::path(f.temp()).filename().string())) << f.temp();
  for (const char* old : {"series.csv.tmp1234", "checkpoint.bin.tmp"}) EXPECT_TRUE(is_temporary_name(old)) << old;
  for (const char* kept : {"series.csv", "x.tmp.12", "x.tmp.12.", "x.tmp.a.1", "x.tmpl", "tmp.csv"})
    EXPECT_FALSE(is_temporary_name(kept)) << kept;
}

TEST_F(OutputFiles, AnOutputThatIsAnInputIsRefusedByIdentity) {
  const fs::path a = dir / "a.json", b = dir / "b.json";
  write_file_atomically(a.string(), "a");
  write_file_atomically(b.string(), "b");
  fs::create_hard_link(a, dir / "hard.json");
  fs::create_symlink(a, dir / "sym.json");
  EXPECT_TRUE(same_file(a.string(), (dir / "." / "a.json").string()));
  EXPECT_TRUE(same_file(a.string(), (dir / "hard.json").string()));
  EXPECT_TRUE(same_file(a.string(), (dir / "sym.json").string()));
  EXPECT_FALSE(same_file(a.string(), b.string()));
  EXPECT_FALSE(same_file(a.string(), (dir / "missing").string()));
  EXPECT_NO_THROW(check_output_not_input((dir / "new.json").string(), {a.string(), b.string()}));
  try {
    check_output_not_input((dir / "sym.json").string(), {b.string(), a.string()}, "-o");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is also an input (" + a.string() + ")"), std::string::npos) << e.what();
  }
}

TEST_F(OutputFiles, InputFilesMustBeNonEmptyRegularFiles) {
  write_file_atomically((dir / "empty").string(), "");
  write_file_atomically((dir / "full").string(), "x");
  for (const auto& [p, needle] : {std::pair{dir, "is a directory"}, std::pair{dir / "empty", "file is empty"},
                                  std::pair{dir / "missing", "cannot open"}}) {
    try {
      v::input_file(p.string(), "--pairs");
      ADD_FAILURE() << p;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--pairs " + p.string() + ": ", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(v::input_file((dir / "full").string()));
}
