// Scan reading: format dispatch, the plain-text reader, and the one checking and repair pass
// every reader's output goes through (see scan.h). Free of PCL and CGAL headers on purpose.
#include "grains/io/scan.h"

#include <glob.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "grains/shape/validate.h"
#include "readers.h"

namespace grains::io {
namespace fs = std::filesystem;

ScanFormat format_of(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".ply") return ScanFormat::Ply;
  if (ext == ".pcd") return ScanFormat::Pcd;
  if (ext == ".stl") return ScanFormat::Stl;
  if (ext == ".obj") return ScanFormat::Obj;
  if (ext == ".off") return ScanFormat::Off;
  if (ext == ".xyz" || ext == ".csv" || ext == ".txt" || ext == ".pts") return ScanFormat::Xyz;
  return ScanFormat::Unknown;
}

const char* to_string(ScanFormat format) {
  switch (format) {
    case ScanFormat::Ply: return "PLY";
    case ScanFormat::Pcd: return "PCD";
    case ScanFormat::Stl: return "STL";
    case ScanFormat::Obj: return "OBJ";
    case ScanFormat::Off: return "OFF";
    case ScanFormat::Xyz: return "XYZ text";
    case ScanFormat::Unknown: break;
  }
  return "unknown";
}

namespace detail {
namespace {

// Parses one number token; accepts a leading '+', which std::from_chars does not.
bool parse_number(std::string_view tok, double& out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
  return ec == std::errc() && ptr == tok.data() + tok.size();
}

}  // namespace

RawScan read_xyz(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  RawScan raw;
  std::size_t line_no = 0, pos = 0;
  bool header_allowed = true;
  std::vector<std::string_view> toks;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    toks.clear();
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::strchr(" \t,;", line[i])) ++i;
      const std::size_t s = i;
      while (i < line.size() && !std::strchr(" \t,;", line[i])) ++i;
      if (i > s) toks.push_back(line.substr(s, i - s));
    }
    if (toks.empty() || toks[0].front() == '#' || toks[0].substr(0, 2) == "//") continue;
    const std::string where = path + ": line " + std::to_string(line_no) + ": ";
    double v[3];
    bool numeric = toks.size() >= 3;
    for (int k = 0; k < 3 && numeric; ++k) numeric = parse_number(toks[k], v[k]);
    if (!numeric) {
      // One header line (e.g. "x,y,z") is allowed before the first point, nowhere else.
      bool any_number = false;
      double dummy;
      for (const auto& t : toks) any_number = any_number || parse_number(t, dummy);
      if (header_allowed && !any_number) {
        header_allowed = false;
        raw.notes.push_back("skipped header line " + std::to_string(line_no));
        continue;
      }
      if (toks.size() < 3)
        throw ScanError(where + "expected at least 3 values (x y z), found " + std::to_string(toks.size()));
      for (int k = 0; k < 3; ++k)
        if (!parse_number(toks[k], v[k]))
          throw ScanError(where + "cannot read '" + std::string(toks[k]) + "' as a number");
    }
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(v[k]))
        throw ScanError(where + "non-finite coordinate '" + std::string(toks[k]) + "'");
    header_allowed = false;
    raw.points.emplace_back(v[0], v[1], v[2]);
  }
  return raw;
}

}  // namespace detail

namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Robust two-pass mean: the second pass averages the residuals about the first estimate, so
// a 400 m offset on a 0.2 m stone does not cost the centroid its last digits.
Vec3 two_pass_mean(const std::vector<Vec3>& pts) {
  Vec3 m = Vec3::Zero();
  for (const Vec3& p : pts) m += p;
  m /= static_cast<double>(pts.size());
  Vec3 r = Vec3::Zero();
  for (const Vec3& p : pts) r += p - m;
  return m + r / static_cast<double>(pts.size());
}

struct EdgeUse {
  int a, b;   // a < b
  int face;
  bool forward;  // the face walks a -> b
};

// Union-find over faces, for connected components.
struct Dsu {
  std::vector<int> parent;
  explicit Dsu(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

// Mesh topology and orientation repair on a welded, compacted mesh with centred points.
void repair_mesh(Scan& s, const std::string& name) {
  auto& tris = s.triangles;
  const int nf = static_cast<int>(tris.size());
  std::vector<EdgeUse> edges;
  edges.reserve(3 * tris.size());
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = tris[f][k], v = tris[f][(k + 1) % 3];
      edges.push_back({std::min(u, v), std::max(u, v), f, u < v});
    }
  std::sort(edges.begin(), edges.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.face < y.face;
  });
  // Adjacency across manifold edges: (neighbour, same_direction) per face.
  std::vector<std::vector<std::pair<int, bool>>> adj(nf);
  Dsu dsu(nf);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b) ++j;
    const std::size_t uses = j - i;
    if (uses == 1) ++s.boundary_edges;
    if (uses > 2) ++s.nonmanifold_edges;
    for (std::size_t k = i + 1; k < j; ++k) dsu.unite(edges[i].face, edges[k].face);
    if (uses == 2) {
      const bool same = edges[i].forward == edges[i + 1].forward;
      adj[edges[i].face].push_back({edges[i + 1].face, same});
      adj[edges[i + 1].face].push_back({edges[i].face, same});
    }
    i = j;
  }
  // Consistent winding: walk each component, flipping a neighbour that runs a shared edge in
  // the same direction as the current face. A contradiction means a non-orientable surface.
  std::vector<signed char> flip(nf, -1);
  bool orientable = true;
  std::size_t rewound = 0;
  std::vector<int> stack;
  for (int seed = 0; seed < nf; ++seed) {
    if (flip[seed] >= 0) continue;
    flip[seed] = 0;
    stack.push_back(seed);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (const auto& [g, same] : adj[f]) {
        const signed char want = static_cast<signed char>(flip[f] ^ (same ? 1 : 0));
        if (flip[g] < 0) {
          flip[g] = want;
          stack.push_back(g);
        } else if (flip[g] != want) {
          orientable = false;
        }
      }
    }
  }
  if (orientable) {
    for (int f = 0; f < nf; ++f)
      if (flip[f] == 1) {
        std::swap(tris[f][1], tris[f][2]);
        ++rewound;
      }
  }
  // Components and their signed volumes (about the centroid, which is at the origin).
  std::unordered_map<int, int> comp_index;
  std::vector<int> comp_of(nf);
  for (int f = 0; f < nf; ++f) {
    const int root = dsu.find(f);
    auto it = comp_index.try_emplace(root, static_cast<int>(comp_index.size())).first;
    comp_of[f] = it->second;
  }
  s.components = comp_index.size();
  std::vector<double> vol(s.components, 0.0);
  for (int f = 0; f < nf; ++f) {
    const Vec3& p0 = s.points[tris[f][0]];
    const Vec3& p1 = s.points[tris[f][1]];
    const Vec3& p2 = s.points[tris[f][2]];
    vol[comp_of[f]] += p0.dot(p1.cross(p2)) / 6.0;
  }
  s.closed = orientable && s.boundary_edges == 0 && s.nonmanifold_edges == 0;
  if (rewound)
    s.notes.push_back("re-wound " + std::to_string(rewound) + " of " + std::to_string(nf) +
                      " faces for a consistent orientation");
  if (!orientable) s.notes.push_back("surface is not orientable; winding left as read");
  std::size_t reversed = 0;
  if (orientable) {
    for (std::size_t c = 0; c < s.components; ++c)
      if (vol[c] < 0) {
        ++reversed;
        for (int f = 0; f < nf; ++f)
          if (comp_of[f] == static_cast<int>(c)) std::swap(tris[f][1], tris[f][2]);
      }
  }
  if (reversed) {
    s.flipped = true;
    s.notes.push_back(std::string(s.closed ? "" : "open mesh, orientation by the sign of its enclosed volume about "
                                               "the centroid (heuristic): ") +
                      std::to_string(reversed) + " of " + std::to_string(s.components) +
                      " component(s) wound inward, reversed to face outward");
  }
  if (s.components > 1)
    s.notes.push_back("mesh has " + std::to_string(s.components) + " connected components");
  if (s.boundary_edges)
    s.notes.push_back("open mesh: " + std::to_string(s.boundary_edges) +
                      " boundary edges; volume, surface area, sphericity, convexity and inertia are undefined");
  if (s.nonmanifold_edges)
    s.notes.push_back("non-manifold mesh: " + std::to_string(s.nonmanifold_edges) +
                      " edges shared by more than two faces; volume-based descriptors are undefined");
  (void)name;
}

struct Vec3Hash {
  std::size_t operator()(const Vec3& p) const {
    std::size_t h = 0;
    for (int k = 0; k < 3; ++k) {
      // +0.0 and -0.0 must weld: normalise the zero before hashing the bits.
      const double v = p[k] == 0 ? 0.0 : p[k];
      std::uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      h ^= std::hash<std::uint64_t>()(bits) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    }
    return h;
  }
};

Scan build(std::vector<Vec3> points, std::vector<std::array<int, 3>> triangles, const std::string& name,
           std::vector<std::string> notes) {
  Scan s;
  s.path = name;
  s.notes = std::move(notes);
  s.vertices_in_file = points.size();
  if (points.empty()) throw ScanError(name + ": no points (the file holds no vertex data)");
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite())
      throw ScanError(name + ": vertex " + std::to_string(i) + " has a non-finite coordinate (" +
                      fmt(points[i].x()) + " " + fmt(points[i].y()) + " " + fmt(points[i].z()) + ")");
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (std::abs(points[i][k]) > validate::kCoordinate.hi)
        throw ScanError(name + ": vertex " + std::to_string(i) + " coordinate " + "xyz"[k] + " = " +
                        validate::format_value(points[i][k]) + " is outside the supported range [" +
                        validate::format_value(validate::kCoordinate.lo) + ", " +
                        validate::format_value(validate::kCoordinate.hi) + "]");
  if (std::all_of(points.begin(), points.end(), [](const Vec3& p) { return p.isZero(0.0); }))
    throw ScanError(name + ": all " + std::to_string(points.size()) +
                    " points are exactly (0,0,0): the reader returned no coordinates "
                    "(e.g. double-precision data read as float)");
  const int nv = static_cast<int>(points.size());
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (triangles[f][k] < 0 || triangles[f][k] >= nv)
        throw ScanError(name + ": face " + std::to_string(f) + " refers to vertex " +
                        std::to_string(triangles[f][k]) + " of " + std::to_string(nv));

  if (!triangles.empty()) {
    // Weld exact duplicates (STL stores each corner per facet), then keep only vertices that a
    // non-degenerate face uses: stray vertices would bias the centroid, the hull and the fit.
    std::vector<char> used(points.size(), 0);
    for (const auto& t : triangles)
      for (int v : t) used[v] = 1;
    std::unordered_map<Vec3, int, Vec3Hash> where;
    std::vector<int> weld(points.size(), -1);
    std::vector<Vec3> unique;
    std::size_t referenced = 0;
    for (int i = 0; i < nv; ++i) {
      if (!used[i]) continue;
      ++referenced;
      const auto [it, fresh] = where.try_emplace(points[i], static_cast<int>(unique.size()));
      if (fresh) unique.push_back(points[i]);
      weld[i] = it->second;
    }
    s.unused_vertices = points.size() - referenced;
    s.welded_vertices = referenced - unique.size();
    std::size_t degenerate = 0;
    std::vector<std::array<int, 3>> kept;
    kept.reserve(triangles.size());
    for (const auto& t : triangles) {
      const std::array<int, 3> w = {weld[t[0]], weld[t[1]], weld[t[2]]};
      if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) {
        ++degenerate;
        continue;
      }
      kept.push_back(w);
    }
    if (kept.empty())
      throw ScanError(name + ": all " + std::to_string(triangles.size()) +
                      " faces are degenerate (repeated vertices)");
    // Compact again: a vertex used only by degenerate faces is now unused.
    std::vector<int> remap(unique.size(), -1);
    std::vector<Vec3> compact;
    for (auto& t : kept)
      for (int& v : t) {
        if (remap[v] < 0) {
          remap[v] = static_cast<int>(compact.size());
          compact.push_back(unique[v]);
        }
        v = remap[v];
      }
    s.unused_vertices += unique.size() - compact.size();
    if (s.unused_vertices)
      s.notes.push_back("dropped " + std::to_string(s.unused_vertices) + " of " + std::to_string(nv) +
                        " vertices that no face uses");
    if (s.welded_vertices)
      s.notes.push_back("welded " + std::to_string(s.welded_vertices) + " duplicate vertex positions");
    if (degenerate) s.notes.push_back("dropped " + std::to_string(degenerate) + " degenerate faces");
    points = std::move(compact);
    s.triangles = std::move(kept);
  }

  if (points.size() < 10)
    throw ScanError(name + ": only " + std::to_string(points.size()) + " points (at least 10 needed)");

  s.offset = two_pass_mean(points);
  for (Vec3& p : points) p -= s.offset;
  s.points = std::move(points);

  // Degeneracy from the covariance spectrum, relative to the largest spread.
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : s.points) cov += p * p.transpose();
  cov /= static_cast<double>(s.points.size());
  const Vec3 ev = Eigen::SelfAdjointEigenSolver<Mat3>(cov, Eigen::EigenvaluesOnly).eigenvalues();  // ascending
  if (!(ev[2] > 0)) throw ScanError(name + ": all " + std::to_string(s.points.size()) + " points coincide");
  const double rel = 1e-6;
  if (std::sqrt(std::max(ev[1], 0.0) / ev[2]) < rel)
    throw ScanError(name + ": points are collinear (no spread across the main axis)");
  if (std::sqrt(std::max(ev[0], 0.0) / ev[2]) < rel)
    throw ScanError(name + ": points are coplanar (no thickness: a flat patch, not a grain)");

  if (s.is_mesh()) repair_mesh(s, name);
  return s;
}

std::vector<std::array<int, 3>> triangulate(const std::vector<std::vector<int>>& polys,
                                            std::vector<std::string>& notes) {
  std::vector<std::array<int, 3>> tris;
  tris.reserve(polys.size());
  std::size_t fanned = 0, dropped = 0;
  for (const auto& p : polys) {
    if (p.size() < 3) {
      ++dropped;
      continue;
    }
    if (p.size() > 3) ++fanned;
    // A fan is exact for convex (in practice: planar quad) faces, which is what scanners write.
    for (std::size_t k = 1; k + 1 < p.size(); ++k) tris.push_back({p[0], p[k], p[k + 1]});
  }
  if (fanned) notes.push_back("split " + std::to_string(fanned) + " polygons with more than 3 corners into triangles");
  if (dropped) notes.push_back("dropped " + std::to_string(dropped) + " faces with fewer than 3 corners");
  return tris;
}

}  // namespace

Scan make_scan(std::vector<Vec3> points, std::vector<std::array<int, 3>> triangles, const std::string& name) {
  return build(std::move(points), std::move(triangles), name, {});
}

Scan read_scan(const std::string& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw ScanError(path + ": cannot open: " + (ec ? ec.message() : std::string("no such file")));
  if (fs::is_directory(st)) throw ScanError(path + ": is a directory, not a scan file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw ScanError(path + ": cannot open: " + std::strerror(errno));
  }
  const auto size = fs::file_size(path, ec);
  if (!ec && size == 0) throw ScanError(path + ": file is empty");
  const ScanFormat format = format_of(path);
  detail::check_declared_counts(path, format);
  detail::RawScan raw;
  switch (format) {
    case ScanFormat::Ply:
      if (auto fast = detail::read_ply_fast(path)) {
        raw = std::move(*fast);
        break;
      }
      raw = detail::read_with_cgal(path, format);
      break;
    case ScanFormat::Stl:
    case ScanFormat::Obj:
    case ScanFormat::Off: raw = detail::read_with_cgal(path, format); break;
    case ScanFormat::Pcd: raw = detail::read_pcd(path); break;
    case ScanFormat::Xyz: raw = detail::read_xyz(path); break;
    case ScanFormat::Unknown:
      throw ScanError(path + ": unknown format '" + fs::path(path).extension().string() +
                      "' (known: .ply .pcd .stl .obj .off .xyz .csv .txt .pts)");
  }
  auto tris = triangulate(raw.polygons, raw.notes);
  Scan s = build(std::move(raw.points), std::move(tris), path, std::move(raw.notes));
  s.format = format;
  return s;
}

namespace {

// A directory of scans often also holds README.txt or LICENSE.txt: a .txt/.csv file found by
// listing is taken only if one of its first lines holds three numbers.
bool looks_like_xyz(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  for (int n = 0; n < 8 && std::getline(in, line); ++n) {
    std::replace_if(line.begin(), line.end(), [](char c) { return c == ',' || c == ';' || c == '\t' || c == '\r'; }, ' ');
    std::istringstream ls(line);
    std::string tok;
    int numbers = 0;
    while (numbers < 3 && ls >> tok) {
      double v;
      const char* b = tok.data() + (tok[0] == '+' ? 1 : 0);
      const auto [ptr, ec] = std::from_chars(b, tok.data() + tok.size(), v);
      if (ec != std::errc() || ptr != tok.data() + tok.size()) break;
      ++numbers;
    }
    if (numbers == 3) return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> expand_inputs(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(a, ec))
        if (e.is_regular_file(ec)) {
          const std::string p = e.path().string();
          const ScanFormat f = format_of(p);
          if (f != ScanFormat::Unknown && (f != ScanFormat::Xyz || looks_like_xyz(p))) found.push_back(p);
        }
      if (ec) throw ScanError(a + ": cannot list directory: " + ec.message());
      if (found.empty())
        throw ScanError(a + ": directory holds no scan files (.ply .pcd .stl .obj .off .xyz .csv .txt .pts)");
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else if (a.find_first_of("*?[") != std::string::npos && !fs::exists(a, ec)) {
      glob_t g{};
      const int rc = ::glob(a.c_str(), 0, nullptr, &g);
      if (rc == GLOB_NOMATCH || (rc == 0 && g.gl_pathc == 0)) {
        globfree(&g);
        throw ScanError(a + ": pattern matches no file");
      }
      if (rc != 0) {
        globfree(&g);
        throw ScanError(a + ": cannot expand pattern");
      }
      for (std::size_t i = 0; i < g.gl_pathc; ++i)
        if (!fs::is_directory(g.gl_pathv[i], ec)) out.emplace_back(g.gl_pathv[i]);
      globfree(&g);
    } else {
      out.push_back(a);
    }
  }
  // Sorted and de-duplicated so that a batch's order (and its output) does not depend on the
  // shell or the file system's listing order.
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace grains::io
