// A fast PLY reader for the common layouts (a vertex element with x, y, z among scalar
// properties of any type, optionally followed by a face element holding one index list), in
// ascii or either binary encoding: one pass over a buffer of the file with std::from_chars,
// where CGAL's stream-based reader takes seconds per million points. Anything else (other
// elements, odd property names, a value it cannot parse) is left to CGAL's reader, so that
// every error message stays the one read_with_cgal and check_declared_counts give.
#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "readers.h"

namespace grains::io::detail {
namespace {

enum class T { I8, U8, I16, U16, I32, U32, F32, F64, Bad };

T type_of(std::string_view t) {
  if (t == "char" || t == "int8") return T::I8;
  if (t == "uchar" || t == "uint8") return T::U8;
  if (t == "short" || t == "int16") return T::I16;
  if (t == "ushort" || t == "uint16") return T::U16;
  if (t == "int" || t == "int32") return T::I32;
  if (t == "uint" || t == "uint32") return T::U32;
  if (t == "float" || t == "float32") return T::F32;
  if (t == "double" || t == "float64") return T::F64;
  return T::Bad;
}

int size_of(T t) {
  switch (t) {
    case T::I8:
    case T::U8: return 1;
    case T::I16:
    case T::U16: return 2;
    case T::I32:
    case T::U32:
    case T::F32: return 4;
    case T::F64: return 8;
    case T::Bad: break;
  }
  return 0;
}

double load(const unsigned char* p, T t, bool swap) {
  unsigned char b[8];
  const int n = size_of(t);
  for (int k = 0; k < n; ++k) b[k] = p[swap ? n - 1 - k : k];
  switch (t) {
    case T::I8: return static_cast<std::int8_t>(b[0]);
    case T::U8: return b[0];
    case T::I16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    case T::U16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    case T::I32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    case T::U32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    case T::F32: { float v; std::memcpy(&v, b, 4); return v; }
    case T::F64: { double v; std::memcpy(&v, b, 8); return v; }
    case T::Bad: break;
  }
  return 0;
}

struct Prop {
  T type = T::Bad, count_type = T::Bad;
  bool list = false;
  std::string name;
};

std::vector<std::string_view> words(std::string_view line) { return split_words(line); }

bool space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// Next whitespace-separated number of an ascii body.
template <class V>
bool next_number(const char*& p, const char* end, V& v) {
  while (p < end && space(*p)) ++p;
  const auto [q, ec] = std::from_chars(p, end, v);
  if (ec != std::errc() || (q < end && !space(*q))) return false;
  p = q;
  return true;
}

}  // namespace

std::optional<RawScan> read_ply_fast(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = 0;
  auto line = [&](std::string_view& l) {
    if (pos >= data.size()) return false;
    std::size_t e = data.find('\n', pos);
    if (e == std::string::npos) e = data.size();
    l = std::string_view(data).substr(pos, e - pos);
    pos = e + 1;
    return true;
  };
  std::string_view l;
  if (!line(l) || words(l).empty() || words(l)[0] != "ply") return std::nullopt;
  std::string format;
  struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::vector<Prop> props;
  };
  std::vector<Element> els;
  bool ended = false;
  while (line(l)) {
    const auto w = words(l);
    if (w.empty()) continue;
    if (w[0] == "end_header") {
      ended = true;
      break;
    }
    if (w[0] == "format" && w.size() >= 2) {
      format = std::string(w[1]);
    } else if (w[0] == "element" && w.size() == 3) {
      Element e;
      e.name = std::string(w[1]);
      const auto [q, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (ec != std::errc()) return std::nullopt;
      els.push_back(std::move(e));
    } else if (w[0] == "property" && !els.empty()) {
      Prop p;
      if (w.size() == 5 && w[1] == "list") {
        p.list = true, p.count_type = type_of(w[2]), p.type = type_of(w[3]), p.name = std::string(w[4]);
        if (p.count_type == T::Bad || p.count_type == T::F32 || p.count_type == T::F64) return std::nullopt;
      } else if (w.size() == 3) {
        p.type = type_of(w[1]), p.name = std::string(w[2]);
      } else {
        return std::nullopt;
      }
      if (p.type == T::Bad) return std::nullopt;
      els.back().props.push_back(p);
    } else if (w[0] != "comment" && w[0] != "obj_info") {
      return std::nullopt;
    }
  }
  if (!ended || els.empty() || els.size() > 2 || els[0].name != "vertex") return std::nullopt;
  int xyz[3] = {-1, -1, -1};
  const auto& vp = els[0].props;
  for (std::size_t k = 0; k < vp.size(); ++k) {
    if (vp[k].list) return std::nullopt;
    for (int a = 0; a < 3; ++a)
      if (vp[k].name == std::string(1, "xyz"[a])) xyz[a] = static_cast<int>(k);
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) return std::nullopt;
  const bool faces = els.size() == 2;
  if (faces && (els[1].name != "face" || els[1].props.size() != 1 || !els[1].props[0].list ||
                (els[1].props[0].name != "vertex_indices" && els[1].props[0].name != "vertex_index")))
    return std::nullopt;
  const std::uint64_t nv = els[0].count, nf = faces ? els[1].count : 0;
  // The counts were checked against the data already (check_declared_counts); a header
  // that still asks for more than the file could hold is left to the checked readers.
  if (nv > data.size() || nf > data.size()) return std::nullopt;
  RawScan raw;
  raw.points.resize(nv);
  raw.polygons.resize(nf);
  const Prop* fp = faces ? &els[1].props[0] : nullptr;
  if (format == "ascii") {
    const char* p = data.data() + pos;
    const char* end = data.data() + data.size();
    double v[64];
    if (vp.size() > 64) return std::nullopt;
    for (std::uint64_t i = 0; i < nv; ++i) {
      for (std::size_t k = 0; k < vp.size(); ++k)
        if (!next_number(p, end, v[k])) return std::nullopt;
      raw.points[i] = Vec3(v[xyz[0]], v[xyz[1]], v[xyz[2]]);
    }
    for (std::uint64_t f = 0; f < nf; ++f) {
      std::int64_t n = 0;
      if (!next_number(p, end, n) || n < 0 || n > 1000000) return std::nullopt;
      auto& poly = raw.polygons[f];
      poly.resize(static_cast<std::size_t>(n));
      for (auto& idx : poly) {
        std::int64_t x;
        if (!next_number(p, end, x) || x < 0 || static_cast<std::uint64_t>(x) >= nv) return std::nullopt;
        idx = static_cast<int>(x);
      }
    }
    return raw;
  }
  const bool big = format == "binary_big_endian";
  if (!big && format != "binary_little_endian") return std::nullopt;
  const std::uint16_t one = 1;
  unsigned char host_first;
  std::memcpy(&host_first, &one, 1);
  const bool swap = big == (host_first == 1);
  std::size_t rec = 0;
  std::vector<std::size_t> off(vp.size());
  for (std::size_t k = 0; k < vp.size(); ++k) off[k] = rec, rec += static_cast<std::size_t>(size_of(vp[k].type));
  if (nv > (data.size() - pos) / rec) return std::nullopt;
  const auto* b = reinterpret_cast<const unsigned char*>(data.data());
  for (std::uint64_t i = 0; i < nv; ++i, pos += rec)
    raw.points[i] = Vec3(load(b + pos + off[xyz[0]], vp[xyz[0]].type, swap), load(b + pos + off[xyz[1]], vp[xyz[1]].type, swap),
                         load(b + pos + off[xyz[2]], vp[xyz[2]].type, swap));
  for (std::uint64_t f = 0; f < nf; ++f) {
    const auto cs = static_cast<std::size_t>(size_of(fp->count_type)), is = static_cast<std::size_t>(size_of(fp->type));
    if (pos + cs > data.size()) return std::nullopt;
    const double n = load(b + pos, fp->count_type, swap);
    pos += cs;
    if (n < 0 || n > 1000000 || pos + static_cast<std::size_t>(n) * is > data.size()) return std::nullopt;
    auto& poly = raw.polygons[f];
    poly.resize(static_cast<std::size_t>(n));
    for (auto& idx : poly) {
      const double x = load(b + pos, fp->type, swap);
      pos += is;
      if (!(x >= 0 && x < static_cast<double>(nv)) || x != static_cast<double>(static_cast<std::int64_t>(x)))
        return std::nullopt;
      idx = static_cast<int>(x);
    }
  }
  return raw;
}

}  // namespace grains::io::detail
