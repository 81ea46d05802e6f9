// Write-to-temporary-then-rename, so that a reader (ParaView, a resumed run) never sees a
// half-written file: rename() within one folder replaces the target atomically on POSIX.
#pragma once

#include <filesystem>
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

}  // namespace grains::dem::output
