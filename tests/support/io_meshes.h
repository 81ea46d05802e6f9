// Test meshes for the io and morphology tests: Platonic solids and spheres generated here (so
// their exact descriptors are known), writers for small mesh/point files, a temp directory.
#pragma once

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace grains::testmesh {

using V3 = Eigen::Vector3d;
struct Mesh {
  std::vector<V3> v;
  std::vector<std::array<int, 3>> f;  // outward-wound
};

// Orients every face of a convex mesh around the origin outward.
inline void orient_convex(Mesh& m) {
  for (auto& t : m.f) {
    const V3 n = (m.v[t[1]] - m.v[t[0]]).cross(m.v[t[2]] - m.v[t[0]]);
    if (n.dot(m.v[t[0]] + m.v[t[1]] + m.v[t[2]]) < 0) std::swap(t[1], t[2]);
  }
}

inline Mesh tetrahedron() {
  Mesh m{{{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}}, {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}}};
  orient_convex(m);
  return m;
}

inline Mesh cube() {
  Mesh m;
  for (int i = 0; i < 8; ++i) m.v.push_back(V3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  // Two triangles per face, faces of constant x, y or z.
  const int quads[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    m.f.push_back({q[0], q[1], q[2]});
    m.f.push_back({q[0], q[2], q[3]});
  }
  orient_convex(m);
  return m;
}

inline Mesh octahedron() {
  Mesh m{{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}, {}};
  for (int x : {0, 1})
    for (int y : {2, 3})
      for (int z : {4, 5}) m.f.push_back({x, y, z});
  orient_convex(m);
  return m;
}

inline Mesh icosahedron() {
  const double p = (1 + std::sqrt(5.0)) / 2;
  Mesh m{{{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
          {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}},
         {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
          {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
          {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}}};
  orient_convex(m);
  return m;
}

// Icosphere: `levels` subdivisions of the icosahedron, projected to radius r.
inline Mesh icosphere(int levels, double r = 1.0) {
  Mesh m = icosahedron();
  for (auto& p : m.v) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.v.push_back((m.v[a] + m.v[b]).normalized());
      return mid[key] = static_cast<int>(m.v.size()) - 1;
    };
    std::vector<std::array<int, 3>> nf;
    for (const auto& t : m.f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      nf.push_back({t[0], a, c});
      nf.push_back({t[1], b, a});
      nf.push_back({t[2], c, b});
      nf.push_back({a, b, c});
    }
    m.f = std::move(nf);
  }
  for (auto& p : m.v) p *= r;
  return m;
}

inline double volume(const Mesh& m) {
  double v = 0;
  for (const auto& t : m.f) v += m.v[t[0]].dot(m.v[t[1]].cross(m.v[t[2]])) / 6;
  return v;
}

inline void write_off(const std::string& path, const Mesh& m) {
  std::ofstream o(path);
  o.precision(17);
  o << "OFF\n" << m.v.size() << " " << m.f.size() << " 0\n";
  for (const auto& p : m.v) o << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : m.f) o << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
}

inline void write_obj(const std::string& path, const Mesh& m) {
  std::ofstream o(path);
  o.precision(17);
  for (const auto& p : m.v) o << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : m.f) o << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
}

inline void write_ply_ascii(const std::string& path, const Mesh& m, bool dbl) {
  std::ofstream o(path);
  o.precision(17);
  const char* t = dbl ? "double" : "float";
  o << "ply\nformat ascii 1.0\nelement vertex " << m.v.size() << "\nproperty " << t << " x\nproperty " << t
    << " y\nproperty " << t << " z\nelement face " << m.f.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : m.v) o << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& f : m.f) o << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream o(path, std::ios::binary);
  o << text;
}

// A fresh empty directory under the system temp dir, removed when the object dies.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag) {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() / ("grains_" + tag + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

}  // namespace grains::testmesh
