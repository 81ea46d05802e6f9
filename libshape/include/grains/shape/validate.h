// The one place where numbers that come from users are checked: command-line options,
// library JSON, pairs JSONL, scene TOML (libdem calls it too). Each check throws InputError
// whose one-line message names WHERE (a file:line, a key, an option), the value and the
// supported range; the CLI turns InputError into exit code 2.
//
// The supported ranges (docs/shape.md, "Supported ranges", derives them): every value finite,
//   radii            [1e-30, 1e30]     (degree 5 quantities: inertia = rho r^5)
//   max/min radius   <= 1e6            (the short axes' share of the inertia stays >> eps)
//   exponents e1,e2  [0.02, 1.98]      (surface area quadrature, support, bounds tested there)
//   density          [1e-30, 1e30]
//   coordinates      |x| <= 1e30       (positions, centres: squared distances representable)
// Inside them volume, mass centre, inertia, principal moments, bounding radius, surface area,
// support points and meshes (also float32 STL) are finite, normal and positive where they
// must be; tests/shape/test_validate.cpp checks every quantity at the ranges' ends.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "grains/shape/poly_superellipsoid.h"

namespace grains {

// Bad input from a user: exit code 2.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

namespace validate {

struct Range {
  double lo, hi;
};

inline constexpr Range kRadius{1e-30, 1e30};
inline constexpr double kMaxAspect = 1e6;  // largest / smallest of the six radii
inline constexpr Range kExponent{0.02, 1.98};
inline constexpr Range kDensity{1e-30, 1e30};
inline constexpr Range kCoordinate{-1e30, 1e30};
// An equivalent (or sieve) diameter: twice a radius.
inline constexpr Range kDiameter{2 * kRadius.lo, 2 * kRadius.hi};

// The shortest text that reads back as v ("1e+30", "0.1"): messages show what was given.
std::string format_value(double v);

// Throws InputError "WHERE = VALUE is not finite" or "WHERE = VALUE is outside the supported
// range [LO, HI]".
double number_in(double v, Range range, const std::string& where);

// Radii, exponents and the aspect ratio; `where` names the shape ("lib.json: particles[3]
// (id \"a\"): key shape"); the message names the parameter (rx+ ... e2).
void shape_params(const std::array<double, 6>& r, double e1, double e2, const std::string& where);
void shape_params(const std::array<double, 8>& p, const std::string& where);
// A checked shape: shape_params, then the constructor.
PolySuperellipsoid shape(const std::array<double, 8>& p, const std::string& where);
// PolySuperellipsoid::parse (syntax) followed by shape_params (range).
PolySuperellipsoid parse_shape(const std::string& text, const std::string& where);

double density(double rho, const std::string& where);
double coordinate(double x, const std::string& where);

// An input file that must exist, be a regular file (not a directory), be readable and not
// be empty. Throws InputError "LABEL PATH: REASON" (LABEL: "--pairs", or empty).
void input_file(const std::string& path, const std::string& label = "");

// A count (particles, points, ...) that sets how much is allocated: an integer in [lo, hi].
// Takes a double so that "-5", "1e12" and "2.5" all arrive here and are named in the error.
std::uint64_t count(double v, std::uint64_t lo, std::uint64_t hi, const std::string& where);

// Memory this process may still use: MemAvailable from /proc/meminfo, else free physical
// pages from sysconf; capped by RLIMIT_AS when that is set. 0 when unknown.
std::uint64_t available_memory_bytes();
// Refuses (InputError, before anything is allocated) work whose estimated peak memory,
// `bytes`, exceeds what is available: "WHERE = VALUE needs about X GiB of memory, the
// machine has Y GiB available". Accepts when the available memory cannot be determined.
void memory(std::uint64_t bytes, const std::string& where, const std::string& value);
// bytes_each * n with saturation (no wrap-around for absurd counts).
std::uint64_t times(std::uint64_t bytes_each, std::uint64_t n);

}  // namespace validate
}  // namespace grains
