// libFuzzer: scene TOML (`grains run SCENE`), through the scene reader and world builder.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "support/scene_fuzz.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  grains::fuzz::write_seeds({grains::test::kSeed});
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  grains::fuzz::require(grains::test::check_scene_text(std::string(reinterpret_cast<const char*>(data), size)));
  return 0;
}
