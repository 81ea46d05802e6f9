#include "dem/atomic_file.h"

#include <fstream>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

namespace grains::dem::output {

namespace fs = std::filesystem;

AtomicPath::AtomicPath(fs::path target) : target_(std::move(target)) {
  // The pid keeps two processes writing the same series from clobbering each other's
  // temporaries; the folder stays the target's so the rename never crosses file systems.
  temp_ = target_;
  temp_ += ".tmp" + std::to_string(::getpid());
}

AtomicPath::~AtomicPath() {
  if (!done_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicPath::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec)
    throw std::runtime_error("cannot rename " + temp_.string() + " to " + target_.string() + ": " +
                             ec.message());
  done_ = true;
}

void write_text_atomically(const fs::path& path, const std::string& text) {
  AtomicPath tmp(path);
  {
    std::ofstream os(tmp.temp(), std::ios::binary | std::ios::trunc);
    if (!os) throw std::runtime_error("cannot open " + tmp.temp().string() + " for writing");
    os << text;
    os.flush();
    if (!os) throw std::runtime_error("cannot write " + tmp.temp().string());
  }
  tmp.commit();
}

}  // namespace grains::dem::output
