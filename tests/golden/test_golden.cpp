// Golden tests: every shipped scene (data/scenes/*.toml), shortened, run on one thread, its
// end state compared with the values stored in tests/golden/expected/<scene>.txt. A change
// of physics (a force law, an integrator step, an effect's law, placement) shows as these
// tests failing; a refactor that keeps results bit-identical keeps them passing.
//
// An expected file holds, one per line ('#' starts a comment):
//   set PATH=VALUE          an override as `grains run --set` takes it (fewer particles, a few
//                           hundred steps per stage); applied in order before the scene is read
//   NAME TOL V [V V]        a measured quantity, the largest allowed |measured - V| and its
//                           value(s) (a position has three)
// The driver is generic: a new shipped scene needs only its expected file. To write or
// refresh the values (after an intended change of results; say why in the commit):
//   GRAINS_GOLDEN_UPDATE=1 build/bin/test_golden [--gtest_filter=*SCENE*]
// which keeps each file's `set` lines (a missing file gets one `stages[i].stop.steps` per
// stage; add particle counts by hand, then run it again) and rewrites the values with
// their tolerances (relative 1e-6 of the quantity's scale: the runs are deterministic, so
// any difference beyond rounding is a change of results).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "grains/scene/scene.h"

namespace fs = std::filesystem;
using namespace grains::dem;

namespace {

const fs::path kScenes = fs::path(GRAINS_SOURCE_DIR) / "data" / "scenes";
const fs::path kExpected = fs::path(GRAINS_SOURCE_DIR) / "tests" / "golden" / "expected";
constexpr double kRelTol = 1e-6;

struct Quantity {
  std::string name;
  std::vector<double> v;
  double scale = 0;  // for the tolerance written on update: kRelTol x max(|v|, scale)
  double tol = 0;
};

struct Expected {
  std::vector<std::string> sets;
  std::vector<Quantity> values;
};

std::vector<std::string> shipped_scenes() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(kScenes))
    if (e.path().extension() == ".toml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

Expected read_expected(const fs::path& file) {
  Expected ex;
  std::ifstream in(file);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (const auto h = line.find('#'); h != std::string::npos) line.erase(h);
    std::istringstream ls(line);
    std::string head;
    if (!(ls >> head)) continue;
    if (head == "set") {
      std::string s;
      ls >> s;
      ex.sets.push_back(s);
      continue;
    }
    Quantity q;
    q.name = head;
    if (!(ls >> q.tol)) throw std::runtime_error(file.string() + ":" + std::to_string(n) + ": expected NAME TOL V...");
    for (double v; ls >> v;) q.v.push_back(v);
    if (q.v.empty()) throw std::runtime_error(file.string() + ":" + std::to_string(n) + ": no value");
    ex.values.push_back(q);
  }
  return ex;
}

// The end state of a run: energies, contacts, coordination, three grains' positions (by
// stable id) and every wall's position.
std::vector<Quantity> measure(const Simulation& sim) {
  const World& w = sim.world;
  std::vector<Quantity> out;
  const double ek = w.kinetic_translational(), er = w.kinetic_rotational(), ee = w.elastic_energy();
  double ep = 0;
  for (const auto& e : sim.global_effects) ep += e->potential_energy(w);
  const double escale = std::max({std::abs(ek), std::abs(er), std::abs(ee), std::abs(ep)});
  const double size = (w.domain_hi - w.domain_lo).norm();
  out.push_back({"steps", {double(w.step_count)}, 0});
  out.push_back({"time", {w.time}, 1e-300});  // rounding of the summed steps
  out.push_back({"stage", {double(sim.stage_index)}, 0});
  out.push_back({"kinetic_translational", {ek}, escale});
  out.push_back({"kinetic_rotational", {er}, escale});
  out.push_back({"elastic", {ee}, escale});
  out.push_back({"potential", {ep}, escale});
  int touching = 0;
  for (std::size_t k = 0; k < w.pairs().size(); ++k) touching += w.pairs().touching[k] ? 1 : 0;
  out.push_back({"contacts", {double(touching)}, 0});
  out.push_back({"coordination", {w.mean_coordination()}, 1});
  const std::size_t n = w.particles().size();
  out.push_back({"particles", {double(n)}, 0});
  for (std::int64_t id : {std::int64_t(0), std::int64_t(n / 2), std::int64_t(n) - 1})
    for (std::size_t k = 0; k < n; ++k)
      if (w.particles().id[k] == id) {
        out.push_back({"x[id=" + std::to_string(id) + "]", {w.particles().x[k].x(), w.particles().x[k].y(), w.particles().x[k].z()}, size});
        break;
      }
  for (const Wall& W : w.walls()) out.push_back({"wall[" + W.name + "]", {W.point.x(), W.point.y(), W.point.z()}, size});
  return out;
}

void write_expected(const fs::path& file, const std::string& scene, const std::vector<std::string>& sets,
                    const std::vector<Quantity>& got) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream o(tmp);
    o << "# Golden values of data/scenes/" << scene << ".toml (tests/golden/test_golden.cpp).\n"
      << "# Regenerate: GRAINS_GOLDEN_UPDATE=1 build/bin/test_golden --gtest_filter='*" << scene << "'\n";
    for (const std::string& s : sets) o << "set " << s << "\n";
    o << std::setprecision(17);
    for (const Quantity& q : got) {
      double m = q.scale;
      for (double v : q.v) m = std::max(m, std::abs(v));
      o << q.name << " " << std::setprecision(3) << (q.scale == 0 ? 0.0 : kRelTol * m) << std::setprecision(17);
      for (double v : q.v) o << " " << v;
      o << "\n";
    }
  }
  fs::rename(tmp, file);
}

class Golden : public ::testing::TestWithParam<std::string> {};

TEST_P(Golden, EndStateMatchesExpected) {
  const std::string scene = GetParam();
  const fs::path file = kExpected / (scene + ".txt");
  const bool update = std::getenv("GRAINS_GOLDEN_UPDATE") != nullptr;
  Expected ex;
  if (fs::exists(file)) {
    ex = read_expected(file);
  } else if (!update) {
    FAIL() << "no " << file << ": a shipped scene needs its golden values; write the file with its `set` lines "
           << "(see tests/golden/test_golden.cpp) and run GRAINS_GOLDEN_UPDATE=1 build/bin/test_golden";
  }
  omp_set_num_threads(1);
  Scene sc = load_scene((kScenes / (scene + ".toml")).string(), ex.sets);
  if (!fs::exists(file))
    for (std::size_t k = 0; k < sc.sim.stages.size(); ++k) ex.sets.push_back("stages[" + std::to_string(k) + "].stop.steps=400");
  if (!fs::exists(file)) sc = load_scene((kScenes / (scene + ".toml")).string(), ex.sets);
  // Effects that write files (triaxial_measure) write into a scratch folder, not the cwd.
  const fs::path out = fs::temp_directory_path() / ("grains_golden_" + scene + "_" + std::to_string(::getpid()));
  fs::create_directories(out);
  for (const auto& e : sc.sim.global_effects) e->set_output_dir(out.string());
  for (Stage& s : sc.sim.stages)
    for (const auto& e : s.effects) e->set_output_dir(out.string());
  sc.sim.run();
  fs::remove_all(out);
  const std::vector<Quantity> got = measure(sc.sim);
  if (update) {
    write_expected(file, scene, ex.sets, got);
    GTEST_SKIP() << "wrote " << file;
  }
  std::map<std::string, const Quantity*> by_name;
  for (const Quantity& q : got) by_name[q.name] = &q;
  for (const Quantity& want : ex.values) {
    auto it = by_name.find(want.name);
    if (it == by_name.end()) {
      ADD_FAILURE() << scene << ": " << want.name << " not measured";
      continue;
    }
    ASSERT_EQ(it->second->v.size(), want.v.size()) << scene << ": " << want.name;
    for (std::size_t c = 0; c < want.v.size(); ++c)
      EXPECT_NEAR(it->second->v[c], want.v[c], want.tol) << scene << ": " << want.name << "[" << c << "]";
  }
  EXPECT_EQ(ex.values.size(), got.size()) << scene << ": the expected file lists other quantities than are measured";
}

INSTANTIATE_TEST_SUITE_P(Scenes, Golden, ::testing::ValuesIn(shipped_scenes()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

// Every expected file belongs to a shipped scene (a renamed scene leaves none behind).
TEST(GoldenFiles, EachBelongsToAShippedScene) {
  const std::vector<std::string> scenes = shipped_scenes();
  for (const auto& e : fs::directory_iterator(kExpected))
    EXPECT_TRUE(std::find(scenes.begin(), scenes.end(), e.path().stem().string()) != scenes.end()) << e.path();
}

}  // namespace
