// One hostile input through one reader, and what must hold afterwards: the input is either
// refused with the reader's documented error type (ScanError, LibraryError, InputError), or
// accepted with a result that satisfies every invariant the rest of grains relies on
// (finite values inside the supported ranges, valid indices, at least 10 points, unit
// quaternions). Shared by the seeded fuzz tests (tests/robust, in `make test`) and the
// libFuzzer targets (fuzz/, `make fuzz`), so both check the same properties.
#pragma once

#include <unistd.h>

#include <array>
#include <cmath>
#include <cctype>
#include <iterator>
#include <utility>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "grains/io/scan.h"
#include "grains/library/library.h"
#include "grains/library/pairs.h"
#include "grains/shape/validate.h"

namespace grains::test {

inline std::string shape_violation(const PolySuperellipsoid& s) {
  try {
    validate::shape_params(s.params(), "");
  } catch (const InputError& e) {
    return std::string("accepted a shape outside the supported range: ") + e.what();
  }
  return "";
}

inline bool in_coordinate_range(const Vec3& p) {
  return p.allFinite() && p.cwiseAbs().maxCoeff() <= validate::kCoordinate.hi;
}

// A scratch file per process for the readers that take a path.
inline std::string scratch_file(const std::string& ext) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("grains_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return (dir / ("input" + ext)).string();
}

inline void put_file(const std::string& path, const std::string& bytes) {
  std::ofstream o(path, std::ios::binary | std::ios::trunc);
  o.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// "" when the reader behaved; otherwise what went wrong.
inline std::string check_scan_bytes(const std::string& bytes, const std::string& ext) {
  const std::string path = scratch_file(ext);
  put_file(path, bytes);
  io::Scan s;
  try {
    s = io::read_scan(path);
  } catch (const io::ScanError& e) {
    const std::string m = e.what();
    return m.rfind(path, 0) == 0 ? "" : "ScanError without the file name: " + m;
  } catch (const std::exception& e) {
    return std::string("undocumented exception: ") + e.what();
  }
  if (s.points.size() < 10) return "accepted fewer than 10 points";
  for (const Vec3& p : s.points)
    if (!in_coordinate_range(p)) return "accepted a point outside the coordinate range";
  if (!in_coordinate_range(s.offset)) return "offset outside the coordinate range";
  for (const auto& t : s.triangles)
    for (int v : t)
      if (v < 0 || static_cast<std::size_t>(v) >= s.points.size()) return "triangle index out of range";
  return "";
}

inline std::string check_library_text(const std::string& text) {
  const std::string path = scratch_file(".json");
  put_file(path, text);
  library::Library lib;
  try {
    lib = library::read_library(path);
  } catch (const library::LibraryError& e) {
    const std::string m = e.what();
    return m.rfind(path, 0) == 0 ? "" : "LibraryError without the file name: " + m;
  } catch (const std::exception& e) {
    return std::string("undocumented exception: ") + e.what();
  }
  for (const auto& p : lib.particles) {
    if (const auto v = shape_violation(p.shape); !v.empty()) return v;
    if (!(std::isfinite(p.properties.volume) && p.properties.volume > 0)) return "accepted a bad volume";
    if (!p.properties.inertia.allFinite() || !p.properties.mass_centre.allFinite()) return "accepted non-finite properties";
    if (!in_coordinate_range(p.pose.centre)) return "accepted a pose centre outside the range";
    if (std::abs(p.pose.orientation.norm() - 1) > 1e-12) return "accepted a non-unit quaternion";
  }
  return "";
}

inline std::string check_pairs_text(const std::string& text) {
  std::istringstream in(text);
  std::vector<library::PosedPair> pairs;
  try {
    pairs = library::read_pairs(in, "pairs.jsonl");
  } catch (const InputError& e) {
    const std::string m = e.what();
    return m.rfind("pairs.jsonl", 0) == 0 ? "" : "InputError without the file name: " + m;
  } catch (const std::exception& e) {
    return std::string("undocumented exception: ") + e.what();
  }
  if (pairs.empty()) return "accepted no pairs";
  for (const auto& pr : pairs)
    for (const auto* b : {&pr.a, &pr.b}) {
      try {
        validate::shape_params(b->shape, "");
      } catch (const InputError& e) {
        return std::string("accepted a shape outside the range: ") + e.what();
      }
      if (!in_coordinate_range(b->position)) return "accepted a position outside the range";
      if (std::abs(b->orientation.norm() - 1) > 1e-12) return "accepted a non-unit quaternion";
    }
  return "";
}

// Small valid inputs of every scan format (a closed UV sphere mesh, or its vertices as a
// cloud), as (extension, bytes): the starting points of the mutations.
inline std::vector<std::pair<std::string, std::string>> scan_seeds() {
  const int n = 4;
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> f;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      const double th = M_PI * i / n, ph = M_PI * j / n;
      v.emplace_back(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    }
  auto id = [&](int i, int j) { return i * 2 * n + (j % (2 * n)); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      if (i > 0) f.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
      if (i + 1 < n) f.push_back({id(i, j + 1), id(i + 1, j), id(i + 1, j + 1)});
    }
  auto num = [](double x) {
    std::ostringstream o;
    o.precision(9);
    o << x;
    return o.str();
  };
  auto xyz = [&](const Vec3& p) { return num(p.x()) + " " + num(p.y()) + " " + num(p.z()); };
  auto raw = [](auto value) { return std::string(reinterpret_cast<const char*>(&value), sizeof value); };
  std::vector<std::pair<std::string, std::string>> out;
  std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(v.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(f.size()) +
                  "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : v) s += xyz(p) + "\n";
  for (const auto& t : f) s += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
  out.emplace_back(".ply", s);
  s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(v.size()) +
      "\nproperty double x\nproperty double y\nproperty double z\nelement face " + std::to_string(f.size()) +
      "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : v) s += raw(p.x()) + raw(p.y()) + raw(p.z());
  for (const auto& t : f) s += raw(std::uint8_t{3}) + raw(std::int32_t{t[0]}) + raw(std::int32_t{t[1]}) + raw(std::int32_t{t[2]});
  out.emplace_back(".ply", s);
  s = "OFF\n" + std::to_string(v.size()) + " " + std::to_string(f.size()) + " 0\n";
  for (const auto& p : v) s += xyz(p) + "\n";
  for (const auto& t : f) s += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
  out.emplace_back(".off", s);
  s = "";
  for (const auto& p : v) s += "v " + xyz(p) + "\n";
  for (const auto& t : f)
    s += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "\n";
  out.emplace_back(".obj", s);
  s = std::string(80, ' ') + raw(static_cast<std::uint32_t>(f.size()));
  for (const auto& t : f) {
    s += raw(0.0f) + raw(0.0f) + raw(0.0f);
    for (int k : t) s += raw(static_cast<float>(v[k].x())) + raw(static_cast<float>(v[k].y())) + raw(static_cast<float>(v[k].z()));
    s += std::string(2, '\0');
  }
  out.emplace_back(".stl", s);
  s = "solid seed\n";
  for (const auto& t : f) {
    s += "facet normal 0 0 0\nouter loop\n";
    for (int k : t) s += "vertex " + xyz(v[k]) + "\n";
    s += "endloop\nendfacet\n";
  }
  out.emplace_back(".stl", s + "endsolid seed\n");
  const std::string pcd_head = "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                               std::to_string(v.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                               std::to_string(v.size()) + "\n";
  s = pcd_head + "DATA ascii\n";
  for (const auto& p : v) s += xyz(p) + "\n";
  out.emplace_back(".pcd", s);
  s = pcd_head + "DATA binary\n";
  for (const auto& p : v)
    s += raw(static_cast<float>(p.x())) + raw(static_cast<float>(p.y())) + raw(static_cast<float>(p.z()));
  out.emplace_back(".pcd", s);
  s = "x,y,z\n";
  for (const auto& p : v) s += num(p.x()) + "," + num(p.y()) + "," + num(p.z()) + "\n";
  out.emplace_back(".xyz", s);
  return out;
}

inline std::string library_seed() {
  return R"({"format": "grains-library", "version": 1, "info": {"seed": 1}, "particles": [
 {"id": "a", "source": "generated", "shape": {"r": [1.0, 0.5, 0.75, 0.75, 1.25, 0.5], "eps": [0.6, 1.4]},
  "pose": {"centre": [1, 2, 3], "quaternion": [1, 0, 0, 0]}, "descriptors": {"x": 1},
  "fit": {"rms_distance": 0.01, "max_distance": 0.02, "solver": "ceres", "converged": true, "notes": ["n"]}},
 {"id": "b", "shape": {"r": [1, 1, 1, 1, 1, 1], "eps": [1, 1]},
  "properties": {"volume": 4.1887902047863905, "mass_centre": [0, 0, 0],
   "inertia": [[1.6755160819145563, 0, 0], [0, 1.6755160819145563, 0], [0, 0, 1.6755160819145563]]}}]}
)";
}

inline std::string pairs_seed() {
  const std::string a = R"({"shape": {"r": [1, 0.5, 0.75, 0.75, 1.25, 0.5], "eps": [0.6, 1.4]}, "position": [0, 0, 0], "orientation": [1, 0, 0, 0]})";
  const std::string b = R"({"shape": {"r": [1, 1, 1, 1, 1, 1], "eps": [1, 1]}, "position": [1.5, 0.2, 0], "orientation": [0.9, 0.1, 0.3, 0.2]})";
  return "{\"a\": " + a + ", \"b\": " + b + "}\n\n{\"a\": " + b + ", \"b\": " + a + "}\n";
}

// Seeded mutations of a valid input: byte flips, insertions, deletions, truncation, line
// duplication and removal, and numbers replaced by the values that broke grains before
// (nan, inf, 1e308, 1e-300, -1, 0, huge counts).
class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : g_(seed) {}
  std::string operator()(std::string s) {
    const int rounds = 1 + static_cast<int>(pick(3));
    for (int r = 0; r < rounds && !s.empty(); ++r) {
      switch (pick(7)) {
        case 0: s[pick(s.size())] ^= static_cast<char>(1u << pick(8)); break;
        case 1: s.insert(pick(s.size() + 1), 1, static_cast<char>(pick(256))); break;
        case 2: s.erase(pick(s.size()), 1 + pick(8)); break;
        case 3: s.resize(pick(s.size())); break;
        case 4: {  // duplicate or drop a line
          const std::size_t a = s.rfind('\n', pick(s.size()));
          const std::size_t start = a == std::string::npos ? 0 : a + 1;
          const std::size_t end = s.find('\n', start);
          const std::string line = s.substr(start, end == std::string::npos ? std::string::npos : end - start + 1);
          if (pick(2)) s.insert(start, line);
          else s.erase(start, line.size());
          break;
        }
        default: {  // replace a number
          static const char* const kValues[] = {"nan", "inf", "-inf", "1e308", "1e-300", "1e400", "-1", "0",
                                                "1e30", "1e-30", "4294967295", "1000000000000", "-0", "2", "0.01"};
          std::size_t at = pick(s.size());
          while (at < s.size() && !(std::isdigit(static_cast<unsigned char>(s[at])) != 0)) ++at;
          if (at >= s.size()) break;
          std::size_t end = at;
          while (end < s.size() && (std::isdigit(static_cast<unsigned char>(s[end])) != 0 || s[end] == '.' ||
                                    s[end] == 'e' || s[end] == '-' || s[end] == '+'))
            ++end;
          s.replace(at, end - at, kValues[pick(std::size(kValues))]);
        }
      }
    }
    return s;
  }

 private:
  std::size_t pick(std::size_t n) { return n ? static_cast<std::size_t>(g_() % n) : 0; }
  std::mt19937_64 g_;
};

}  // namespace grains::test
