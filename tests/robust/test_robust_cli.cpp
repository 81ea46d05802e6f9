// Hostile input through the `grains` program, one test per class of issue 23: values outside
// the supported ranges, counts that would allocate without bound, outputs that are inputs or
// that a failed command would damage, readers that must not stop early or succeed on nothing.
// Each exits 2 with one stderr line naming the file/line/key/option, the value and the range,
// fast, and leaves existing files byte-identical.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "grains/library/generate.h"
#include "grains/library/library.h"
#include "support/cli_run.h"

using namespace grains;
using grains::test::read_file;
using grains::test::run_grains;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& p, const std::string& text) {
  std::ofstream o(p, std::ios::binary);
  o << text;
}

}  // namespace

class Robust : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(test::grains_binary())) GTEST_SKIP() << "grains not built";
    dir = fs::temp_directory_path() / ("grains_robust_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    library::GenerateOptions o;
    o.count = 3;
    lib = (dir / "lib.json").string();
    library::write_library(library::generate_library(o), lib);
  }
  void TearDown() override { fs::remove_all(dir); }
  // A copy of lib.json with particle 0's shape replaced and its (derived) properties dropped.
  std::string library_with(const std::array<double, 6>& r, double e1, double e2, const std::string& name) {
    auto j = nlohmann::json::parse(read_file(lib));
    j["particles"][0]["shape"] = {{"r", r}, {"eps", {e1, e2}}};
    j["particles"][0].erase("properties");
    const std::string p = (dir / name).string();
    write(p, j.dump(1));
    return p;
  }
  // Exit 2 and one stderr line holding every needle (a batch adds its summary line).
  static void expect_bad(const test::CliResult& r, std::initializer_list<std::string> needles) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
    const std::string first = r.err.substr(0, r.err.find('\n'));
    for (const auto& n : needles) EXPECT_NE(first.find(n), std::string::npos) << "missing '" << n << "' in " << r.err;
  }
  fs::path dir;
  std::string lib;
};

// Class 1: shape values out of range are refused wherever they come from, naming the
// file/key or option, the value and the range; no SIGFPE, no nulls, no inf vertices.
TEST_F(Robust, ShapeValuesOutsideTheSupportedRangeExit2Everywhere) {
  const auto huge = library_with({1e308, 1, 1, 1, 1, 1}, 1, 1, "huge.json");
  expect_bad(run_grains("describe " + huge + " --json"),
             {"huge.json: particles[0]", "key shape", "rx+ = 1e+308", "[1e-30, 1e+30]"});
  const auto tiny_e = library_with({1, 1, 1, 1, 1, 1}, 1e-300, 1, "tiny_e.json");
  expect_bad(run_grains("mesh --library " + tiny_e + " --id g00001 -o " + (dir / "m.stl").string()),
             {"tiny_e.json", "e1 = 1e-300", "[0.02, 1.98]"});
  EXPECT_FALSE(fs::exists(dir / "m.stl"));
  const auto tiny_r = library_with({1e-300, 1, 1, 1, 1, 1}, 1, 1, "tiny_r.json");
  expect_bad(run_grains("library export " + tiny_r + " -o " + (dir / "t.csv").string()), {"rx+ = 1e-300"});
  expect_bad(run_grains("props --shape 1e300,1e300,1e300,1e300,1e300,1e300,1,1"), {"--shape", "rx+ = 1e+300"});
  expect_bad(run_grains("mesh --shape 1,1,1,1,1,1,1,1e-300 -o " + (dir / "m.stl").string()), {"e2 = 1e-300"});
  expect_bad(run_grains("props --shape 1,1,1,1,1,1,1,1 --density 0"), {"--density = 0"});
  expect_bad(run_grains("sample --shape 1,1,1,1,1e7,1,1,1 -o " + (dir / "s.xyz").string()), {"differ by a factor"});
  for (const std::string d : {"0", "-1", "nan", "inf", "1e300"})
    expect_bad(run_grains("library generate -n 2 --diameter " + d + " -o " + (dir / "g.json").string()),
               {"--diameter = "});
  expect_bad(run_grains("library generate -n 2 --e1 0.001,1 -o " + (dir / "g.json").string()), {"e1 interval"});
  expect_bad(run_grains("fit " + lib + " --e-min 0 -o " + (dir / "f.json").string()), {"--e-min = 0"});
  EXPECT_FALSE(fs::exists(dir / "g.json"));
  // Pairs: FILE:LINE and the body's key.
  const std::string good = R"({"shape":{"r":[1,1,1,1,1,1],"eps":[1,1]},"position":[0,0,0],"orientation":[1,0,0,0]})";
  write(dir / "p.jsonl", "{\"a\":" + good + ",\"b\":" + good + "}\n{\"a\":" + good +
                             R"(,"b":{"shape":{"r":[1e300,1e300,1e300,1e300,1e300,1e300],"eps":[1,1]},"position":[1,0,0],"orientation":[1,0,0,0]}})" +
                             "\n");
  expect_bad(run_grains("contact --pairs " + (dir / "p.jsonl").string()), {"p.jsonl:2: b.shape", "rx+ = 1e+300"});
  write(dir / "q.jsonl", "{\"a\":" + good + R"(,"b":{"shape":{"r":[1,1,1,1,1,1],"eps":[1,1]},"position":[1e300,0,0],"orientation":[1,0,0,0]}})" + "\n");
  expect_bad(run_grains("contact --pairs " + (dir / "q.jsonl").string()), {"q.jsonl:1: b.position[0] = 1e+300"});
  // Stored properties that are not the shape's are refused, not passed on.
  auto j = nlohmann::json::parse(read_file(lib));
  j["particles"][1]["properties"]["volume"] = 1e300;
  write(dir / "vol.json", j.dump());
  expect_bad(run_grains("describe " + (dir / "vol.json").string()), {"properties.volume", "is not the shape's volume"});
}

// Class 2: counts are refused before anything is allocated, in well under a second.
TEST_F(Robust, CountsAreRefusedBeforeAllocating) {
  for (const std::string n : {"-5", "0", "1000000000000", "2.5", "nan"}) {
    const auto t0 = std::chrono::steady_clock::now();
    expect_bad(run_grains("library generate -n " + n + " -o " + (dir / "g.json").string()), {"--count = "});
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0) << n;
  }
  // Inside the range but beyond the machine's memory: the estimate refuses it.
  const auto r = run_grains("library generate -n 1000000000 -o " + (dir / "g.json").string());
  expect_bad(r, {"--count = 1000000000 needs about", "GiB available"});
  expect_bad(run_grains("sample --shape 1,1,1,1,1,1,1,1 -n -5 -o " + (dir / "s.xyz").string()), {"--points = -5"});
  expect_bad(run_grains("fit " + lib + " --max-points -5 -o " + (dir / "f.json").string()), {"--max-points = -5"});
  EXPECT_FALSE(fs::exists(dir / "g.json"));
}

// Class 3: a failed command leaves existing outputs byte-identical; an output that is an
// input (by identity: symlinks, other spellings) is refused.
TEST_F(Robust, OutputsAreNeverDamaged) {
  const fs::path existing = dir / "existing.json";
  write(existing, "precious\n");
  const auto bad_lib = library_with({1e308, 1, 1, 1, 1, 1}, 1, 1, "bad.json");
  EXPECT_EQ(run_grains("describe " + bad_lib + " --json -o " + existing.string()).code, 2);
  EXPECT_EQ(read_file(existing), "precious\n");
  const std::string before = read_file(lib);
  fs::create_symlink(lib, dir / "alias.json");
  const std::string other_spelling = (dir / "." / "lib.json").string();
  expect_bad(run_grains("library export " + lib + " -o " + lib), {"is also an input"});
  expect_bad(run_grains("library export " + lib + " -o " + (dir / "alias.json").string()), {"is also an input"});
  expect_bad(run_grains("library generate -n 2 --from " + lib + " -o " + other_spelling), {"is also an input"});
  expect_bad(run_grains("describe " + lib + " --json -o " + other_spelling), {"is also an input"});
  fs::create_symlink(lib, dir / "alias.stl");  // a mesh name that is the library itself
  expect_bad(run_grains("mesh --library " + lib + " --id g00001 -o " + (dir / "alias.stl").string()),
             {"is also an input"});
  write(dir / "scan.xyz", "0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 0\n1 0 1\n0 1 1\n1 1 1\n0.5 0.5 0.5\n0.2 0.9 0.1\n0.7 0.1 0.3\n");
  const std::string scan_before = read_file(dir / "scan.xyz");
  expect_bad(run_grains("fit " + (dir / "scan.xyz").string() + " -q -o " + (dir / "." / "scan.xyz").string()),
             {"is also an input"});
  EXPECT_EQ(read_file(dir / "scan.xyz"), scan_before);
  EXPECT_EQ(read_file(lib), before);
  // A write that cannot happen leaves no temporary behind and exits 1.
  const auto w = run_grains("library export " + lib + " -o " + (dir / "no_such_dir" / "x.csv").string());
  EXPECT_EQ(w.code, 1) << w.err;
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 6u);  // lib, bad, existing, both aliases and scan.xyz: no temporaries
}

// Class 4: readers refuse what they would otherwise read as something else or as nothing.
TEST_F(Robust, ReadersRefuseMismatchedCountsAndEmptyInputs) {
  std::string body;
  for (int i = 0; i < 40; ++i)
    body += std::to_string(std::cos(i * 0.7) * std::sin(i * 0.3 + 0.2)) + " " +
            std::to_string(std::sin(i * 0.7) * std::sin(i * 0.3 + 0.2)) + " " + std::to_string(std::cos(i * 0.3 + 0.2)) +
            "\n";
  auto ply = [&](int declared) {
    return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(declared) +
           "\nproperty double x\nproperty double y\nproperty double z\nend_header\n" + body;
  };
  write(dir / "ok.ply", ply(40));
  write(dir / "fewer.ply", ply(30));
  write(dir / "more.ply", ply(50));
  EXPECT_EQ(run_grains("describe " + (dir / "ok.ply").string()).code, 0);
  expect_bad(run_grains("describe " + (dir / "fewer.ply").string()),
             {"fewer.ply", "declares 30 vertices", "goes on after them"});
  expect_bad(run_grains("describe " + (dir / "more.ply").string()),
             {"more.ply", "declares 50 vertices", "ends after 40 vertices"});
  fs::create_directories(dir / "pairs_dir");
  write(dir / "empty.jsonl", "");
  write(dir / "blank.jsonl", "\n  \n");
  expect_bad(run_grains("contact --pairs " + (dir / "pairs_dir").string()), {"is a directory"});
  expect_bad(run_grains("contact --pairs " + (dir / "empty.jsonl").string()), {"file is empty"});
  expect_bad(run_grains("contact --pairs " + (dir / "blank.jsonl").string()), {"no pairs"});
  expect_bad(run_grains("contact --pairs " + (dir / "missing.jsonl").string()), {"cannot open"});
}
