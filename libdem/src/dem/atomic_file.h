// Write-to-temporary-then-rename, so that a reader (ParaView, a resumed run) never sees a
// half-written file: rename() within one folder replaces the target atomically on POSIX.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace grains::dem::output {

class AtomicPath {
 public:
  explicit AtomicPath(std::filesystem::path target);
  ~AtomicPath();  // removes the temporary if commit() was not reached (e.g. on a throw)
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;
  const std::filesystem::path& temp() const { return temp_; }
  // Renames the temporary onto the target; throws std::runtime_error naming both paths.
  void commit();

 private:
  std::filesystem::path target_, temp_;
  bool done_ = false;
};

// Writes `text` to `path` atomically.
void write_text_atomically(const std::filesystem::path& path, const std::string& text);

// What a resumed run does to each CSV it appends to: keeps the header line and the first
// data rows for which `keep(row_index, line)` holds (stopping at the first that does not,
// and at a last line without its newline: half written by a killed run), rewriting the
// file atomically when anything is cut. Returns the number of data rows kept; *last_row
// (if given) is the last one kept.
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
  if (cut) write_text_atomically(path, kept);
  return rows;
}

}  // namespace grains::dem::output
