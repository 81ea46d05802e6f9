// libFuzzer: scan files. The first byte picks the extension (the reader), the rest is the file.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"

namespace {
const char* const kExt[] = {".ply", ".off", ".obj", ".stl", ".pcd", ".xyz"};
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::vector<std::string> seeds;
  for (const auto& [ext, bytes] : grains::test::scan_seeds())
    for (std::size_t k = 0; k < std::size(kExt); ++k)
      if (ext == kExt[k]) seeds.push_back(std::string(1, static_cast<char>(k)) + bytes);
  grains::fuzz::write_seeds(seeds);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string ext = kExt[data[0] % std::size(kExt)];
  grains::fuzz::require(grains::test::check_scan_bytes(std::string(reinterpret_cast<const char*>(data) + 1, size - 1), ext));
  return 0;
}
