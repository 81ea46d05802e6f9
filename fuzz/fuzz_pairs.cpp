// libFuzzer: pairs JSON lines (`grains contact --pairs`).
#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  grains::fuzz::write_seeds({grains::test::pairs_seed()});
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  grains::fuzz::require(grains::test::check_pairs_text(std::string(reinterpret_cast<const char*>(data), size)));
  return 0;
}
