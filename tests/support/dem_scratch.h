// A fresh, empty scratch folder for a DEM test under the build tree
// (build/test_output/dem/NAME), so tests that write STL files or run outputs do not
// collide and leave their files where a failing test can be inspected.
#pragma once

#include <filesystem>
#include <string>

namespace grains::testdem {

inline std::filesystem::path scratch_dir(const std::string& name) {
  std::filesystem::path d = std::filesystem::path(GRAINS_BINARY_DIR) / "test_output" / "dem" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace grains::testdem
