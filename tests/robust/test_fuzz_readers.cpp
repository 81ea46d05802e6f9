// Seeded fuzz and property tests of every reader of user files: the scan formats (PLY ascii
// and binary, OFF, OBJ, STL binary and ASCII, PCD ascii and binary, XYZ), library JSON and
// pairs JSONL. A few hundred mutants each (a few seconds in all); the same checks run for
// hours under libFuzzer with `make fuzz` (fuzz/).
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "support/reader_fuzz.h"

using namespace grains;
using namespace grains::test;

namespace {

// GRAINS_FUZZ_SCALE=N runs N times as many mutants, with other seeds (a longer local run
// without libFuzzer); `make test` runs the default, 1.
int scale() {
  const char* s = std::getenv("GRAINS_FUZZ_SCALE");
  return s && std::atoi(s) > 0 ? std::atoi(s) : 1;
}

// The seeds whose header declares counts, and where their data starts.
std::size_t data_start(const std::string& ext, const std::string& bytes) {
  if (ext == ".ply") return bytes.find("end_header\n") + 11;
  if (ext == ".pcd") return bytes.find('\n', bytes.find("DATA")) + 1;
  if (ext == ".off") return bytes.find('\n', bytes.find('\n') + 1) + 1;
  if (ext == ".stl" && bytes.rfind("solid", 0) != 0) return 84;
  return std::string::npos;  // OBJ, ASCII STL and XYZ declare no counts
}

}  // namespace

TEST(FuzzReaders, SeedsAreValid) {
  for (const auto& [ext, bytes] : scan_seeds()) {
    EXPECT_EQ(check_scan_bytes(bytes, ext), "") << ext;
    EXPECT_NO_THROW(io::read_scan(scratch_file(ext))) << ext;
  }
  EXPECT_EQ(check_library_text(library_seed()), "");
  EXPECT_NO_THROW(library::read_library(scratch_file(".json")));
  std::istringstream pairs(pairs_seed());
  EXPECT_EQ(library::read_pairs(pairs, "p").size(), 2u);
}

TEST(FuzzReaders, ScanReadersRefuseOrReturnValidScans) {
  int k = 0;
  for (const auto& [ext, bytes] : scan_seeds()) {
    Mutator mutate(1000 * scale() + k++);
    for (int i = 0; i < 120 * scale(); ++i) {
      const std::string m = mutate(bytes);
      ASSERT_EQ(check_scan_bytes(m, ext), "") << ext << " seed " << k << " mutant " << i;
    }
  }
}

// A file whose data lost whole lines or records, or gained some, is never read as a smaller
// or larger grain: wherever the header declares counts, the reader refuses it.
TEST(FuzzReaders, TruncatedOrExtendedDataIsRefused) {
  std::mt19937_64 g(7);
  for (const auto& [ext, bytes] : scan_seeds()) {
    const std::size_t start = data_start(ext, bytes);
    if (start == std::string::npos) continue;
    const bool binary = bytes.find("binary") != std::string::npos || ext == ".stl";
    for (int i = 0; i < 25; ++i) {
      std::string cut;
      if (binary) {
        cut = bytes.substr(0, start + g() % (bytes.size() - start));  // any byte short
      } else {
        // Drop at least one whole line: cut at a line end before the last line.
        std::size_t at = start + g() % (bytes.size() - start - 1);
        at = bytes.rfind('\n', at);
        if (at == std::string::npos || at + 1 < start) at = start - 1;
        cut = bytes.substr(0, at + 1);
      }
      SCOPED_TRACE(ext + " cut to " + std::to_string(cut.size()) + " of " + std::to_string(bytes.size()));
      put_file(scratch_file(ext), cut);
      EXPECT_THROW(io::read_scan(scratch_file(ext)), io::ScanError);
    }
    // One record too many.
    const std::string extra = binary ? bytes + std::string(ext == ".stl" ? 50 : 12, '\1')
                                     : bytes + bytes.substr(bytes.rfind('\n', bytes.size() - 2) + 1);
    put_file(scratch_file(ext), extra);
    EXPECT_THROW(io::read_scan(scratch_file(ext)), io::ScanError) << ext << " with extra data";
  }
}

TEST(FuzzReaders, LibraryReaderRefusesOrReturnsValidShapes) {
  Mutator mutate(2 * scale());
  const std::string seed = library_seed();
  for (int i = 0; i < 400 * scale(); ++i) ASSERT_EQ(check_library_text(mutate(seed)), "") << "mutant " << i;
}

TEST(FuzzReaders, PairsReaderRefusesOrReturnsValidPairs) {
  Mutator mutate(3 * scale() + 1);
  const std::string seed = pairs_seed();
  for (int i = 0; i < 400 * scale(); ++i) ASSERT_EQ(check_pairs_text(mutate(seed)), "") << "mutant " << i;
}
