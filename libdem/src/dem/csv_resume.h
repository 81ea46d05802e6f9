// What a resumed run does to each CSV it appends to (the run folder's series, the triaxial
// measurements). The rewrite goes through grains/shape/output_file.h, the one writer of
// every output: a reader (ParaView, a resumed run) never sees a half-written file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "grains/shape/output_file.h"

namespace grains::dem::output {

// Keeps the header line and the first data rows for which `keep(row_index, line)` holds
// (stopping at the first that does not, and at a last line without its newline: half
// written by a killed run), rewriting the file atomically when anything is cut. Returns
// the number of data rows kept; *last_row (if given) is the last one kept.
template <class Keep>
std::int64_t cut_csv(const std::filesystem::path& path, Keep keep, std::string* last_row = nullptr) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return 0;
  std::string line, kept;
  std::int64_t rows = 0;
  bool header = true, cut = false;
  while (std::getline(in, line)) {
    if (in.eof()) {
      cut = true;
      break;
    }
    if (header) {
      header = false;
    } else if (!keep(rows, line)) {
      cut = true;
      break;
    } else {
      ++rows;
      if (last_row) *last_row = line;
    }
    kept += line;
    kept += '\n';
  }
  in.close();
  if (cut) write_file_atomically(path.string(), kept);
  return rows;
}

}  // namespace grains::dem::output
