#include "grains/shape/validate.h"

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

namespace grains::validate {
namespace {

const char* const kParamNames[8] = {"rx+", "rx-", "ry+", "ry-", "rz+", "rz-", "e1", "e2"};

// Built by appending: GCC 12 warns (-Wrestrict, a false positive) on "[" + std::string.
std::string range_text(Range r) {
  std::string s(1, '[');
  s += format_value(r.lo);
  s += ", ";
  s += format_value(r.hi);
  s += ']';
  return s;
}

std::string gib(std::uint64_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g GiB", static_cast<double>(bytes) / (1024.0 * 1024.0 * 1024.0));
  return buf;
}

}  // namespace

std::string format_value(double v) {
  // Shortest text that reads back as v: "1e+300" for 1e300, not "1.0000000000000001e+300".
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

double number_in(double v, Range range, const std::string& where) {
  if (!std::isfinite(v)) throw InputError(where + " = " + format_value(v) + " is not finite");
  if (!(v >= range.lo && v <= range.hi))
    throw InputError(where + " = " + format_value(v) + " is outside the supported range " + range_text(range));
  return v;
}

void shape_params(const std::array<double, 6>& r, double e1, double e2, const std::string& where) {
  const std::string prefix = where.empty() ? "shape parameter " : where + ": shape parameter ";
  for (int i = 0; i < 6; ++i) number_in(r[i], kRadius, prefix + kParamNames[i]);
  number_in(e1, kExponent, prefix + "e1");
  number_in(e2, kExponent, prefix + "e2");
  const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
  if (*hi > kMaxAspect * *lo)
    throw InputError((where.empty() ? std::string("shape") : where) + ": radii " + format_value(*lo) + " (" +
                     kParamNames[lo - r.begin()] + ") and " + format_value(*hi) + " (" + kParamNames[hi - r.begin()] +
                     ") differ by a factor " + format_value(*hi / *lo) + ", more than the supported " +
                     format_value(kMaxAspect));
}

void shape_params(const std::array<double, 8>& p, const std::string& where) {
  shape_params({p[0], p[1], p[2], p[3], p[4], p[5]}, p[6], p[7], where);
}

PolySuperellipsoid shape(const std::array<double, 8>& p, const std::string& where) {
  shape_params(p, where);
  return PolySuperellipsoid::from_params(p);
}

PolySuperellipsoid parse_shape(const std::string& text, const std::string& where) {
  PolySuperellipsoid s = [&] {
    try {
      return PolySuperellipsoid::parse(text);
    } catch (const ShapeError& e) {
      throw InputError(where + ": " + e.what());
    }
  }();
  shape_params(s.params(), where + " \"" + text + "\"");
  return s;
}

double density(double rho, const std::string& where) { return number_in(rho, kDensity, where); }
double coordinate(double x, const std::string& where) { return number_in(x, kCoordinate, where); }

void input_file(const std::string& path, const std::string& label) {
  const std::string who = (label.empty() ? "" : label + " ") + path + ": ";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(who + "cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(who + "is a directory, not a file");
  if (!S_ISREG(st.st_mode)) throw InputError(who + "is not a regular file");
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw InputError(who + "cannot open: " + std::strerror(errno));
  if (st.st_size == 0) throw InputError(who + "file is empty");
}

std::uint64_t count(double v, std::uint64_t lo, std::uint64_t hi, const std::string& where) {
  if (!std::isfinite(v)) throw InputError(where + " = " + format_value(v) + " is not finite");
  std::string range(1, '[');
  range += std::to_string(lo);
  range += ", ";
  range += std::to_string(hi);
  range += ']';
  if (v != std::floor(v)) throw InputError(where + " = " + format_value(v) + " is not a whole number");
  if (!(v >= static_cast<double>(lo) && v <= static_cast<double>(hi)))
    throw InputError(where + " = " + format_value(v) + " is outside the supported range " + range);
  return static_cast<std::uint64_t>(v);
}

std::uint64_t available_memory_bytes() {
  std::uint64_t avail = 0;
  {
    std::ifstream in("/proc/meminfo");
    std::string key;
    std::uint64_t kb = 0;
    std::string unit;
    while (in >> key >> kb >> unit)
      if (key == "MemAvailable:") {
        avail = kb * 1024;
        break;
      }
  }
  if (avail == 0) {
    const long pages = ::sysconf(_SC_AVPHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0) avail = static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
  }
  rlimit lim{};
  if (::getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    const auto cap = static_cast<std::uint64_t>(lim.rlim_cur);
    avail = avail ? std::min(avail, cap) : cap;
  }
  return avail;
}

void memory(std::uint64_t bytes, const std::string& where, const std::string& value) {
  const std::uint64_t avail = available_memory_bytes();
  if (avail == 0 || bytes <= avail) return;
  throw InputError(where + " = " + value + " needs about " + gib(bytes) + " of memory; this machine has " + gib(avail) +
                   " available");
}

std::uint64_t times(std::uint64_t bytes_each, std::uint64_t n) {
  if (n != 0 && bytes_each > std::numeric_limits<std::uint64_t>::max() / n)
    return std::numeric_limits<std::uint64_t>::max();
  return bytes_each * n;
}

}  // namespace grains::validate
