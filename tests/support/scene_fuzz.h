// One hostile scene TOML through the scene reader, and what must hold afterwards: refused
// with a SceneError, or a world whose state is finite. A seed scene that uses every section
// and a seeded mutator of its values and lines. Shared by the seeded test (tests/dem, in
// `make test` and, light, under ASan/UBSan in `make test-asan`) and the libFuzzer target
// (fuzz/fuzz_scene.cpp, `make fuzz`), so both check the same property.
#pragma once

#include <cctype>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "grains/scene/scene.h"

namespace grains::test {

using dem::Scene;
using dem::SceneError;
using dem::World;
using dem::load_scene_text;

inline const char* kSeed = R"([domain]
min = [0, 0, 0]
max = [0.2, 0.2, 0.4]
[time]
dt = 1e-5
[[materials]]
name = "g"
kn = 1e4
kt = 5e3
friction = 0.4
restitution = 0.5
[contact]
carry_steps = 4
[[walls]]
type = "box"
min = [0, 0, 0]
max = [0.2, 0.2, 0.4]
[[particles]]
count = 6
region = { min = [0.02, 0.02, 0.02], max = [0.18, 0.18, 0.2] }
shape = { kind = "poly_superellipsoid", e1 = [0.6, 1.2], e2 = 1.0, lx = 0.02, ly = 0.015, lz = 0.012, ex = 0.5, ey = 0.4, ez = 0.6 }
[[particles]]
placement = "lattice"
lattice = [2, 2, 1]
region = { min = [0.02, 0.02, 0.25], max = [0.18, 0.18, 0.35] }
shape = { kind = "sphere", radius = [0.01, 0.015] }
[[stages]]
stop = { steps = 5 }
[[stages.effects]]
type = "gravity"
[[stages.effects]]
type = "local_damping"
alpha = 0.3
[[stages]]
stop = { steps = 5, converged = true, check_every = 5 }
[[stages.effects]]
type = "servo_walls"
walls = "box"
stress = 1000.0
[output]
csv_every = 2
)";

inline const std::vector<std::string> kValues = {"0",      "-1",    "1e308", "-1e308", "1e-308", "nan", "inf", "-inf",
                                          "2.5",    "1e12",  "-5",    "\"x\"",  "[]",     "{}",  "true", "[1e308, 0, 1]",
                                          "[-1, -1, -1]", "9223372036854775807", "[0.5, 0.1]"};

// The positions of every value (the text after "= " up to the line's end) in the scene.
inline std::vector<std::pair<std::size_t, std::size_t>> value_spans(const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> v;
  for (std::size_t p = s.find("= "); p != std::string::npos; p = s.find("= ", p + 2)) {
    const std::size_t end = s.find('\n', p);
    v.emplace_back(p + 2, end);
  }
  return v;
}

inline std::string mutate(std::mt19937_64& rng, std::string s) {
  const int n = 1 + static_cast<int>(rng() % 3);
  for (int m = 0; m < n; ++m) {
    const auto spans = value_spans(s);
    if (spans.empty() || s.size() < 2) break;
    switch (rng() % 6) {
      case 0:
      case 1:
      case 2: {  // a value replaced, or one number inside an array or inline table
        const auto [b, e] = spans[rng() % spans.size()];
        std::string val = s.substr(b, e - b);
        std::vector<std::size_t> nums;
        for (std::size_t i = 0; i < val.size(); ++i)
          if ((std::isdigit(static_cast<unsigned char>(val[i])) || val[i] == '-') &&
              (i == 0 || !std::isalnum(static_cast<unsigned char>(val[i - 1])) && val[i - 1] != '.' && val[i - 1] != '-'))
            nums.push_back(i);
        const std::string& with = kValues[rng() % kValues.size()];
        if (!nums.empty() && rng() % 2) {
          const std::size_t i = nums[rng() % nums.size()];
          std::size_t j = i + 1;
          while (j < val.size() && (std::isalnum(static_cast<unsigned char>(val[j])) || val[j] == '.' || val[j] == '-' ||
                                    val[j] == '+'))
            ++j;
          val.replace(i, j - i, with);
        } else {
          val = with;
        }
        s.replace(b, e - b, val);
        break;
      }
      case 3: {  // a line dropped
        std::size_t b = rng() % s.size();
        b = s.rfind('\n', b);
        b = b == std::string::npos ? 0 : b + 1;
        const std::size_t e = s.find('\n', b);
        s.erase(b, e == std::string::npos ? std::string::npos : e - b + 1);
        break;
      }
      case 4: {  // a line duplicated
        std::size_t b = s.rfind('\n', rng() % s.size());
        b = b == std::string::npos ? 0 : b + 1;
        const std::size_t e = s.find('\n', b);
        s.insert(b, s.substr(b, e - b + 1));
        break;
      }
      default:  // cut short
        s.resize(rng() % s.size());
    }
    if (s.empty()) break;
  }
  return s;
}

// "" when the reader behaved; otherwise what went wrong. *refused: it threw SceneError.
inline std::string check_scene_text(const std::string& text, bool* refused = nullptr) {
  if (refused) *refused = false;
  try {
    Scene sc = load_scene_text(text, "fuzz.toml");
    const World& w = sc.sim.world;
    for (std::size_t k = 0; k < w.particles().size(); ++k)
      if (!w.particles().x[k].allFinite() || !w.particles().v[k].allFinite() || !std::isfinite(w.particles().mass[k]) || !(w.particles().mass[k] > 0))
        return "accepted a scene whose particle " + std::to_string(k) + " is not finite";
    if (!(w.opt.dt > 0) || !std::isfinite(w.opt.dt)) return "accepted a scene with time step " + std::to_string(w.opt.dt);
  } catch (const SceneError&) {
    if (refused) *refused = true;
  } catch (const std::exception& e) {
    return std::string("threw something other than SceneError: ") + e.what();
  }
  return "";
}

}  // namespace grains::test
