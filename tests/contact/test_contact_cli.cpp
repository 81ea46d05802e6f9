// `grains contact` CLI contract: JSON lines in, one JSON line per pair out, --warm, bad
// lines exit 2 naming the line. Skipped where the grains program is not built (the light
// sanitizer build has no CLI).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "grains/contact/contact.h"
#include "grains/contact/validation.h"

using namespace grains;
using namespace grains::contact;

namespace {

const std::filesystem::path kGrains = std::filesystem::path(GRAINS_BINARY_DIR) / "bin" / "grains";

struct CliRun {
  int rc;
  std::string out, err;
};

CliRun run(const std::string& args, const std::filesystem::path& dir) {
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  // Built with appends: GCC 12 warns falsely (-Wrestrict) on a chain of operator+ here.
  std::string cmd = "'";
  cmd.append(kGrains.string()).append("' contact ").append(args).append(" > '").append(out.string());
  cmd.append("' 2> '").append(err.string()).append("'");
  const int status = std::system(cmd.c_str());
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  return {WEXITSTATUS(status), slurp(out), slurp(err)};
}

class ContactCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kGrains)) GTEST_SKIP() << "grains not built at " << kGrains;
    dir = std::filesystem::temp_directory_path() / ("grains_contact_cli_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
  }
  void TearDown() override {
    if (!dir.empty()) std::filesystem::remove_all(dir);
  }
  std::filesystem::path dir;
};

}  // namespace

TEST_F(ContactCli, PairsInResultsOutWarmAndBadLines) {
  const auto cases = validation::random_cases(validation::Group::PolySuperellipsoid, 20, 0.0, 0.01, 5);
  const auto far = validation::random_cases(validation::Group::Ellipsoid, 5, -0.2, -0.05, 6);
  {
    std::ofstream f(dir / "pairs.jsonl");
    for (const auto& k : cases) f << pair_json(k.a(), k.b()) << "\n";
    for (const auto& k : far) f << pair_json(k.a(), k.b()) << "\n";
  }
  const CliRun r = run("--pairs '" + (dir / "pairs.jsonl").string() + "'", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::size_t i = 0;
  std::ofstream prev(dir / "prev.jsonl");
  while (std::getline(lines, line)) {
    prev << line << "\n";
    const auto j = nlohmann::json::parse(line);
    for (const char* key : {"touching", "depth", "normal", "point_a", "point_b", "iterations", "support_calls", "method", "status"})
      ASSERT_TRUE(j.contains(key)) << key << " in " << line;
    if (i < cases.size()) {
      EXPECT_TRUE(j["touching"].get<bool>()) << i;
      EXPECT_NEAR(j["depth"].get<double>(), cases[i].depth, 1e-3 * cases[i].depth + 1e-12) << i;
    } else {
      EXPECT_FALSE(j["touching"].get<bool>()) << i;
    }
    ++i;
  }
  prev.close();
  EXPECT_EQ(i, cases.size() + far.size());

  // Warm from its own output: same answers, far fewer support calls.
  const CliRun w = run("--pairs '" + (dir / "pairs.jsonl").string() + "' --warm '" + (dir / "prev.jsonl").string() + "'", dir);
  ASSERT_EQ(w.rc, 0) << w.err;
  std::istringstream wl(w.out);
  int calls = 0;
  for (i = 0; std::getline(wl, line) && i < cases.size(); ++i) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_NEAR(j["depth"].get<double>(), cases[i].depth, 1e-3 * cases[i].depth + 1e-12) << i;
    calls += j["support_calls"].get<int>();
  }
  EXPECT_LE(calls, 3 * int(cases.size()));

  for (const char* m : {"lm", "gjk"}) {
    const CliRun x = run("--pairs '" + (dir / "pairs.jsonl").string() + "' --method " + m + " --eps-c 1e-9", dir);
    EXPECT_EQ(x.rc, 0) << m << x.err;
  }

  // --single-start: the same contacts with fewer support calls (the default starts again
  // from the axes on cold pairs of pointed shapes, which some of these are).
  {
    auto total_calls = [](const std::string& out) {
      std::istringstream in(out);
      std::string l;
      int n = 0;
      while (std::getline(in, l)) n += nlohmann::json::parse(l)["support_calls"].get<int>();
      return n;
    };
    const CliRun s1 = run("--pairs '" + (dir / "pairs.jsonl").string() + "' --single-start", dir);
    ASSERT_EQ(s1.rc, 0) << s1.err;
    EXPECT_LT(total_calls(s1.out), total_calls(r.out));
    std::istringstream a(s1.out), b(r.out);
    std::string la, lb;
    while (std::getline(a, la) && std::getline(b, lb))
      EXPECT_EQ(nlohmann::json::parse(la)["touching"], nlohmann::json::parse(lb)["touching"]);
  }

  // Bad line 3: the error names the file and line, exit 2, nothing on stdout.
  {
    std::ofstream f(dir / "bad.jsonl");
    f << pair_json(cases[0].a(), cases[0].b()) << "\n\n";
    f << "{\"a\": {\"shape\": {\"r\": [1, 1, 1], \"eps\": [1, 1]}, \"position\": [0, 0, 0], \"orientation\": [1, 0, 0, 0]}, \"b\": {}}\n";
  }
  const CliRun b = run("--pairs '" + (dir / "bad.jsonl").string() + "'", dir);
  EXPECT_EQ(b.rc, 2);
  EXPECT_NE(b.err.find("bad.jsonl:3"), std::string::npos) << b.err;
  EXPECT_TRUE(b.out.empty());
  EXPECT_EQ(run("--pairs '" + (dir / "pairs.jsonl").string() + "' --eps-l 2", dir).rc, 2);
  EXPECT_EQ(run("--pairs '" + (dir / "pairs.jsonl").string() + "' --method newton", dir).rc, 2);
  EXPECT_EQ(run("--pairs '" + (dir / "missing.jsonl").string() + "'", dir).rc, 2);
}
