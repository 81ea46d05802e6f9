// Every file grains writes goes through here (tools/, libshape, libdem's run folder,
// checkpoints and renders; a CSV a resumed run appends to is rewritten through it when cut),
// so that
//   - nothing is ever half-written: the bytes go to a temporary file beside the target,
//     renamed over it only once complete (rename() within one folder is atomic on POSIX);
//   - a failed command never touches an existing output: until commit() the target is
//     untouched, and an AtomicFile that is destroyed uncommitted removes its temporary;
//   - an output that is one of the command's inputs is refused before anything is read or
//     written (exit 2), by file identity (device and inode), not by spelling.
#pragma once

#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

namespace grains {

// A file could not be written (exit code 1); what() names the file and the reason.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class AtomicFile {
 public:
  // Nothing is created yet; temp() is unique per process and per object.
  explicit AtomicFile(std::string target);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  AtomicFile(AtomicFile&&) noexcept;
  const std::string& target() const { return target_; }
  const std::string& temp() const { return temp_; }
  // Opens temp() and calls fill(stream); throws OutputError if it cannot be opened or any
  // write failed (the disk full included). May be called once, before commit().
  void write(const std::function<void(std::ostream&)>& fill);
  // Renames temp() over target(); throws OutputError naming both.
  void commit();

 private:
  std::string target_, temp_;
  bool done_ = false;
};

// True when `name` (a file name, no folder) is an AtomicFile temporary ("TARGET.tmp.PID.N"),
// or one of the earlier writers' ("TARGET.tmpPID", "TARGET.tmp"): left only by a process
// killed while writing, never complete, safe to remove.
bool is_temporary_name(const std::string& name);

// write + commit of one text or binary string.
void write_file_atomically(const std::string& path, const std::string& bytes);

// True when a and b name the same existing file (same device and inode); false when either
// does not exist.
bool same_file(const std::string& a, const std::string& b);

// Throws InputError "OPTION OUTPUT is also an input (INPUT): refusing to overwrite it" when
// `output` is the same file as any of `inputs`.
void check_output_not_input(const std::string& output, const std::vector<std::string>& inputs,
                            const std::string& option = "-o");

}  // namespace grains
