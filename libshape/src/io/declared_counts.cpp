// The counts a scan file's header declares (PLY elements, OFF vertices and faces, binary STL
// triangles, PCD points) checked against the data that follows, before any reader runs:
// CGAL's and PCL's readers stop after the declared counts and silently ignore the rest (a
// PLY declaring 30 of its 40 vertices read as 30), and a header declaring 1e18 vertices
// must be refused from the file's size, not by growing memory. Free of PCL and CGAL.
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "readers.h"

namespace grains::io::detail {
namespace {

using std::string_view;

std::vector<string_view> tokens(string_view line) { return split_words(line); }

bool to_u64(string_view t, std::uint64_t& v) {
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && p == t.data() + t.size();
}

std::string plural(std::uint64_t n, const std::string& what) {
  if (n == 1) return "1 " + what;
  return std::to_string(n) + " " + (what == "vertex" ? std::string("vertices") : what + "s");
}

// Lines of a text file, with their 1-based numbers, read once.
class Lines {
 public:
  explicit Lines(const std::string& path) : in_(path, std::ios::binary) {}
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
  std::size_t number() const { return number_; }
  std::streamoff tell() { return in_.tellg(); }

 private:
  std::ifstream in_;
  std::size_t number_ = 0;
};

bool blank(const std::string& s) { return s.find_first_not_of(" \t\r") == std::string::npos; }

// ---- PLY -------------------------------------------------------------------------------

struct PlyProperty {
  bool list = false;
  int size = 0;        // scalar size, or the list's item size
  int count_size = 0;  // list only
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
};

int ply_type_size(string_view t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

std::uint64_t read_uint(const unsigned char* p, int size, bool big_endian) {
  std::uint64_t v = 0;
  for (int k = 0; k < size; ++k) v |= static_cast<std::uint64_t>(p[big_endian ? size - 1 - k : k]) << (8 * k);
  return v;
}

std::string ply_declared(const std::vector<PlyElement>& els) {
  std::string s;
  for (const auto& e : els) s += (s.empty() ? "" : " and ") + plural(e.count, e.name);
  return s;
}

void check_ply(const std::string& path) {
  Lines in(path);
  std::string line;
  if (!in.next(line) || line != "ply") throw ScanError(path + ": not a PLY file (first line is not \"ply\")");
  std::string format;
  std::vector<PlyElement> els;
  bool ended = false;
  while (in.next(line)) {
    const auto t = tokens(line);
    if (t.empty()) continue;
    const std::string where = path + ": header line " + std::to_string(in.number()) + ": ";
    if (t[0] == "end_header") {
      ended = true;
      break;
    }
    if (t[0] == "format" && t.size() >= 2) {
      format = std::string(t[1]);
    } else if (t[0] == "element") {
      if (t.size() != 3) throw ScanError(where + "expected \"element NAME COUNT\"");
      PlyElement e;
      e.name = std::string(t[1]);
      if (!to_u64(t[2], e.count))
        throw ScanError(where + "element " + e.name + " count '" + std::string(t[2]) + "' is not a whole number >= 0");
      els.push_back(std::move(e));
    } else if (t[0] == "property") {
      if (els.empty()) throw ScanError(where + "property before any element");
      PlyProperty p;
      if (t.size() >= 2 && t[1] == "list") {
        if (t.size() != 5) throw ScanError(where + "expected \"property list COUNT_TYPE ITEM_TYPE NAME\"");
        p.list = true;
        p.count_size = ply_type_size(t[2]);
        p.size = ply_type_size(t[3]);
        if (!p.count_size || !p.size) throw ScanError(where + "unknown property type");
      } else {
        if (t.size() != 3) throw ScanError(where + "expected \"property TYPE NAME\"");
        p.size = ply_type_size(t[1]);
        if (!p.size) throw ScanError(where + "unknown property type '" + std::string(t[1]) + "'");
      }
      els.back().props.push_back(p);
    }
    // comment, obj_info and unknown keywords: left to the reader.
  }
  if (!ended) throw ScanError(path + ": PLY header has no end_header line");
  const std::string declared = ply_declared(els);

  if (format == "ascii") {
    // One element instance per line; its values: one per scalar, 1 + n per list.
    for (const auto& e : els)
      for (std::uint64_t i = 0; i < e.count; ++i) {
        do {
          if (!in.next(line))
            throw ScanError(path + ": PLY header declares " + declared + ", but the data ends after " +
                            plural(i, e.name) + " (line " + std::to_string(in.number()) + ")");
        } while (blank(line));
        const auto t = tokens(line);
        std::size_t need = 0;
        for (const auto& p : e.props) {
          if (!p.list) {
            ++need;
            continue;
          }
          std::uint64_t n = 0;
          if (need >= t.size() || !to_u64(t[need], n))
            throw ScanError(path + ": line " + std::to_string(in.number()) + ": " + e.name + " " + std::to_string(i) +
                            ": missing or bad list count");
          need += 1 + n;
        }
        if (t.size() != need)
          throw ScanError(path + ": line " + std::to_string(in.number()) + ": " + e.name + " " + std::to_string(i) +
                          " has " + std::to_string(t.size()) + " values, its properties need " + std::to_string(need));
      }
    while (in.next(line))
      if (!blank(line))
        throw ScanError(path + ": PLY header declares " + declared + ", but the data goes on after them (line " +
                        std::to_string(in.number()) + ")");
    return;
  }
  const bool big = format == "binary_big_endian";
  if (!big && format != "binary_little_endian")
    throw ScanError(path + ": PLY format '" + format + "' is not ascii, binary_little_endian or binary_big_endian");
  const std::streamoff start = in.tell();
  std::error_code ec;
  const auto size = static_cast<std::uint64_t>(std::filesystem::file_size(path, ec));
  if (ec || start < 0) throw ScanError(path + ": cannot read: " + ec.message());
  std::uint64_t remaining = size - static_cast<std::uint64_t>(start);
  std::ifstream bin(path, std::ios::binary);
  bin.seekg(start);
  std::vector<unsigned char> buf;
  for (const auto& e : els) {
    const bool fixed = std::none_of(e.props.begin(), e.props.end(), [](const PlyProperty& p) { return p.list; });
    if (fixed) {
      std::uint64_t rec = 0;
      for (const auto& p : e.props) rec += static_cast<std::uint64_t>(p.size);
      if (rec && e.count > remaining / rec)
        throw ScanError(path + ": PLY header declares " + declared + " (" + plural(e.count, e.name) + " of " +
                        std::to_string(rec) + " bytes), but only " + std::to_string(remaining) + " bytes of data remain");
      remaining -= rec * e.count;
      bin.seekg(static_cast<std::streamoff>(rec * e.count), std::ios::cur);
      continue;
    }
    for (std::uint64_t i = 0; i < e.count; ++i)
      for (const auto& p : e.props) {
        const std::uint64_t head = static_cast<std::uint64_t>(p.list ? p.count_size : p.size);
        auto truncated = [&] {
          return ScanError(path + ": PLY header declares " + declared + ", but the data ends inside " + e.name + " " +
                           std::to_string(i));
        };
        if (head > remaining) throw truncated();
        buf.resize(head);
        bin.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(head));
        remaining -= head;
        if (!p.list) continue;
        const std::uint64_t n = read_uint(buf.data(), p.count_size, big);
        const std::uint64_t body = n * static_cast<std::uint64_t>(p.size);
        if (body > remaining) throw truncated();
        bin.seekg(static_cast<std::streamoff>(body), std::ios::cur);
        remaining -= body;
      }
  }
  if (remaining)
    throw ScanError(path + ": PLY header declares " + declared + ", but " + std::to_string(remaining) +
                    " bytes of data follow them");
}

// ---- OFF -------------------------------------------------------------------------------

void check_off(const std::string& path) {
  Lines in(path);
  std::string line;
  auto next_content = [&](std::string& l) {
    while (in.next(l)) {
      const auto hash = l.find('#');
      if (hash != std::string::npos) l.erase(hash);
      if (!blank(l)) return true;
    }
    return false;
  };
  if (!next_content(line)) return;  // empty: the reader reports it
  auto t = tokens(line);
  const std::string keyword(t[0]);
  if (keyword.size() < 3 || keyword.compare(keyword.size() - 3, 3, "OFF") != 0) return;  // the reader names it
  if (std::find(t.begin(), t.end(), string_view("BINARY")) != t.end()) return;
  // Dimension prefixes (nOFF) change the vertex layout: left to the reader.
  if (keyword.find('n') != std::string::npos) return;
  std::vector<string_view> counts(t.begin() + 1, t.end());
  std::string count_line;
  if (counts.empty()) {
    if (!next_content(count_line)) throw ScanError(path + ": OFF header has no vertex and face counts");
    counts = tokens(count_line);
  }
  std::uint64_t nv = 0, nf = 0;
  if (counts.size() < 2 || !to_u64(counts[0], nv) || !to_u64(counts[1], nf))
    throw ScanError(path + ": OFF header line " + std::to_string(in.number()) +
                    ": expected the counts \"VERTICES FACES EDGES\"");
  const std::string declared = plural(nv, "vertex") + " and " + plural(nf, "face");
  for (std::uint64_t i = 0; i < nv; ++i) {
    if (!next_content(line))
      throw ScanError(path + ": OFF header declares " + declared + ", but the data ends after " + plural(i, "vertex"));
    if (tokens(line).size() < 3)
      throw ScanError(path + ": line " + std::to_string(in.number()) + ": vertex " + std::to_string(i) +
                      " has fewer than 3 coordinates");
  }
  for (std::uint64_t i = 0; i < nf; ++i) {
    if (!next_content(line))
      throw ScanError(path + ": OFF header declares " + declared + ", but the data ends after " + plural(i, "face"));
    t = tokens(line);
    std::uint64_t k = 0;
    if (!to_u64(t[0], k) || t.size() < 1 + k)
      throw ScanError(path + ": line " + std::to_string(in.number()) + ": face " + std::to_string(i) +
                      " lists fewer vertex indices than its count");
  }
  if (next_content(line))
    throw ScanError(path + ": OFF header declares " + declared + ", but the data goes on after them (line " +
                    std::to_string(in.number()) + ")");
}

// ---- STL -------------------------------------------------------------------------------

void check_stl(const std::string& path) {
  std::error_code ec;
  const auto size = static_cast<std::uint64_t>(std::filesystem::file_size(path, ec));
  if (ec) return;
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, sizeof head);
  const auto got = static_cast<std::uint64_t>(in.gcount());
  if (got == 84) {
    const std::uint64_t n = read_uint(reinterpret_cast<const unsigned char*>(head + 80), 4, false);
    if (size == 84 + 50 * n) return;  // a binary STL whose count matches its data
  }
  // Not a consistent binary file: an ASCII one starts with "solid" (after blanks) and has
  // no counts to check; anything else is a binary file whose count is wrong.
  string_view text(head, got);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != string_view::npos && text.substr(first, 5) == "solid") {
    // A binary file may also begin with "solid": ASCII needs "facet" soon after.
    std::string probe(4096, '\0');
    in.clear();
    in.seekg(0);
    in.read(probe.data(), static_cast<std::streamsize>(probe.size()));
    probe.resize(static_cast<std::size_t>(in.gcount()));
    if (probe.find("facet") != std::string::npos || probe.find("endsolid") != std::string::npos) return;
  }
  if (got < 84) throw ScanError(path + ": binary STL shorter than its 84-byte header (" + std::to_string(size) + " bytes)");
  const std::uint64_t n = read_uint(reinterpret_cast<const unsigned char*>(head + 80), 4, false);
  throw ScanError(path + ": binary STL header declares " + plural(n, "triangle") + " (" + std::to_string(84 + 50 * n) +
                  " bytes), but the file has " + std::to_string(size) + " bytes (" +
                  std::to_string(size >= 84 ? (size - 84) / 50 : 0) + " triangles)");
}

// ---- PCD -------------------------------------------------------------------------------

void check_pcd(const std::string& path) {
  Lines in(path);
  std::string line;
  std::uint64_t points = 0, width = 0, height = 1, point_size = 0;
  bool have_points = false;
  std::string data;
  std::vector<std::uint64_t> sizes, counts;
  while (in.next(line)) {
    const auto t = tokens(line);
    if (t.empty() || t[0].front() == '#') continue;
    auto numbers = [&](std::vector<std::uint64_t>& out) {
      out.clear();
      for (std::size_t k = 1; k < t.size(); ++k) {
        std::uint64_t v = 0;
        if (!to_u64(t[k], v))
          throw ScanError(path + ": PCD header line " + std::to_string(in.number()) + ": '" + std::string(t[k]) +
                          "' is not a whole number");
        out.push_back(v);
      }
    };
    std::vector<std::uint64_t> v;
    if (t[0] == "SIZE") numbers(sizes);
    else if (t[0] == "COUNT") numbers(counts);
    else if (t[0] == "WIDTH") numbers(v), width = v.empty() ? 0 : v[0];
    else if (t[0] == "HEIGHT") numbers(v), height = v.empty() ? 0 : v[0];
    else if (t[0] == "POINTS") numbers(v), points = v.empty() ? 0 : v[0], have_points = true;
    else if (t[0] == "DATA") {
      data = t.size() > 1 ? std::string(t[1]) : "";
      break;
    }
  }
  if (data.empty()) return;  // malformed header: the reader reports it
  // PCL sizes its buffers from these fields before reading any data: hold each to what a
  // point can be (one field is at most 8 bytes, a few million values).
  for (std::uint64_t z : sizes)
    if (z != 1 && z != 2 && z != 4 && z != 8)
      throw ScanError(path + ": PCD header SIZE " + std::to_string(z) + " is not 1, 2, 4 or 8 bytes");
  std::uint64_t values = counts.empty() ? sizes.size() : 0;
  for (std::uint64_t c : counts) {
    if (c < 1 || c > (1u << 24)) throw ScanError(path + ": PCD header COUNT " + std::to_string(c) + " is not in [1, 16777216]");
    values += c;
  }
  if (width > (std::uint64_t{1} << 32) || height > (std::uint64_t{1} << 32) || points > (std::uint64_t{1} << 40))
    throw ScanError(path + ": PCD header declares more points than any file holds (WIDTH " + std::to_string(width) +
                    ", HEIGHT " + std::to_string(height) + ", POINTS " + std::to_string(points) + ")");
  if (!have_points) points = width * height;
  if (width && height && points != width * height)
    throw ScanError(path + ": PCD header declares POINTS " + std::to_string(points) + " but WIDTH x HEIGHT = " +
                    std::to_string(width) + " x " + std::to_string(height));
  const std::string declared = "PCD header declares " + plural(points, "point");
  if (data == "ascii") {
    std::uint64_t n = 0;
    while (in.next(line))
      if (!blank(line)) {
        if (++n > points)
          throw ScanError(path + ": " + declared + ", but the data goes on after them (line " +
                          std::to_string(in.number()) + ")");
        const std::size_t got = tokens(line).size();
        if (values && got != values)
          throw ScanError(path + ": line " + std::to_string(in.number()) + ": point " + std::to_string(n - 1) + " has " +
                          std::to_string(got) + " values, the header's fields need " + std::to_string(values));
      }
    if (n < points) throw ScanError(path + ": " + declared + ", but the data holds " + plural(n, "point"));
    return;
  }
  if (data != "binary") return;  // binary_compressed carries its own sizes, checked by PCL
  for (std::size_t k = 0; k < sizes.size(); ++k) point_size += sizes[k] * (k < counts.size() ? counts[k] : 1);
  std::error_code ec;
  const auto size = static_cast<std::uint64_t>(std::filesystem::file_size(path, ec));
  const std::streamoff start = in.tell();
  if (ec || start < 0 || point_size == 0) return;
  const std::uint64_t have = size - static_cast<std::uint64_t>(start);
  if (points > have / point_size || have != points * point_size)
    throw ScanError(path + ": " + declared + " of " + std::to_string(point_size) + " bytes (" +
                    (points > have / point_size ? std::string("more than the file") : std::to_string(points * point_size)) +
                    " bytes), but the data holds " + std::to_string(have) +
                    " bytes");
}

}  // namespace

void check_declared_counts(const std::string& path, ScanFormat format) {
  switch (format) {
    case ScanFormat::Ply: check_ply(path); break;
    case ScanFormat::Off: check_off(path); break;
    case ScanFormat::Stl: check_stl(path); break;
    case ScanFormat::Pcd: check_pcd(path); break;
    default: break;  // OBJ and XYZ declare no counts
  }
}

}  // namespace grains::io::detail
