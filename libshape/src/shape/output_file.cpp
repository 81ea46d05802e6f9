#include "grains/shape/output_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "grains/shape/validate.h"

namespace grains {

AtomicFile::AtomicFile(std::string target) : target_(std::move(target)) {
  // pid + a process-wide counter: two processes, or two threads, writing beside the same
  // target never share a temporary; the folder stays the target's so rename() never
  // crosses file systems.
  static std::atomic<unsigned> counter{0};
  temp_ = target_ + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

AtomicFile::AtomicFile(AtomicFile&& o) noexcept
    : target_(std::move(o.target_)), temp_(std::move(o.temp_)), done_(o.done_) {
  o.done_ = true;
}

AtomicFile::~AtomicFile() {
  if (!done_) std::remove(temp_.c_str());
}

void AtomicFile::write(const std::function<void(std::ostream&)>& fill) {
  std::ofstream out(temp_, std::ios::binary | std::ios::trunc);
  if (!out) throw OutputError(target_ + ": cannot write (temporary " + temp_ + "): " + std::strerror(errno));
  fill(out);
  out.flush();
  if (!out) throw OutputError(target_ + ": write failed (disk full?)");
  out.close();
  if (!out) throw OutputError(target_ + ": write failed on close (disk full?)");
}

void AtomicFile::commit() {
  if (std::rename(temp_.c_str(), target_.c_str()) != 0)
    throw OutputError(target_ + ": cannot rename " + temp_ + " into place: " + std::strerror(errno));
  done_ = true;
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  AtomicFile f(path);
  f.write([&](std::ostream& o) { o.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
  f.commit();
}

bool is_temporary_name(const std::string& name) {
  const auto t = name.rfind(".tmp");
  if (t == std::string::npos) return false;
  const std::string rest = name.substr(t + 4);
  // "", "PID" (earlier writers) or ".PID.N" (AtomicFile).
  if (rest.find_first_not_of("0123456789") == std::string::npos) return true;
  const auto dot = rest.find('.', 1);
  return rest[0] == '.' && dot != std::string::npos && dot > 1 && dot + 1 < rest.size() &&
         rest.find_first_not_of("0123456789", 1) == dot && rest.find_first_not_of("0123456789", dot + 1) == std::string::npos;
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void check_output_not_input(const std::string& output, const std::vector<std::string>& inputs,
                            const std::string& option) {
  for (const auto& in : inputs)
    if (!in.empty() && same_file(output, in))
      throw InputError(option + " " + output + " is also an input (" + in + "): refusing to overwrite it");
}

}  // namespace grains
