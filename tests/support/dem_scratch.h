// Small pieces the DEM tests share: a fresh, empty scratch folder under the build tree
// (build/test_output/AREA/NAME, so tests do not collide and a failing test's files stay
// for inspection), a whole file as bytes (byte-identity checks of resumed outputs), and
// the exception the resume tests throw from an observer to "kill" a run mid-stage.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace grains::testdem {

inline std::filesystem::path scratch_dir(const std::string& name, const std::string& area = "dem") {
  std::filesystem::path d = std::filesystem::path(GRAINS_BINARY_DIR) / "test_output" / area / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Killed : std::runtime_error {
  Killed() : std::runtime_error("killed") {}
};

}  // namespace grains::testdem
