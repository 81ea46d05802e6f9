// Shared by the libFuzzer targets: seeds written into the corpus folder on start-up (when
// GRAINS_FUZZ_SEEDS names it), and a failed property reported as a crash.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "support/reader_fuzz.h"

namespace grains::fuzz {

inline void write_seeds(const std::vector<std::string>& seeds) {
  const char* dir = std::getenv("GRAINS_FUZZ_SEEDS");
  if (!dir) return;
  std::filesystem::create_directories(dir);
  for (std::size_t i = 0; i < seeds.size(); ++i)
    test::put_file((std::filesystem::path(dir) / ("seed" + std::to_string(i))).string(), seeds[i]);
}

inline void require(const std::string& problem) {
  if (problem.empty()) return;
  std::fprintf(stderr, "reader property broken: %s\n", problem.c_str());
  std::abort();
}

}  // namespace grains::fuzz
