#include "grains/shape/mesh.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unordered_map>
#include <utility>

#include <Eigen/Geometry>

#include "grains/shape/output_file.h"
#include "shape/unit_superellipsoid.h"

namespace grains {
namespace {

// Grid coordinate g(w) on [0, 1] for w in [0, 1]: a blend of the uniform spacing with
// sin(pi w / 2) (nodes crowd towards g = 1: the cube edges, where blocky shapes (e < 1)
// round off) and 1 - cos(pi w / 2) (nodes crowd towards g = 0: the axis planes, where
// sharp shapes (e > 1) have their ridges). alpha + beta <= 1 keeps g monotone.
struct Grading {
  double alpha = 0, beta = 0;
  Grading(double e_lo, double e_hi) {
    alpha = std::clamp(1.0 - e_lo, 0.0, 1.0);
    beta = std::clamp(e_hi - 1.0, 0.0, 1.0);
    const double s = alpha + beta;
    if (s > 1.0) alpha /= s, beta /= s;
  }
  double operator()(double w) const {
    const double a = std::sin(0.5 * M_PI * w), b = 1.0 - std::cos(0.5 * M_PI * w);
    return (1.0 - alpha - beta) * w + alpha * a + beta * b;
  }
};

}  // namespace

TriangleMesh surface_mesh(const PolySuperellipsoid& shape, int n) {
  if (n < 1 || n > 2048) throw std::invalid_argument("mesh resolution " + std::to_string(n) + " must lie in [1, 2048]");
  const int m = 2 * n;  // intervals per cube edge
  // Grid coordinates per axis, index 0..m, symmetric about index n (coordinate 0).
  // x and y lines meet both the x-y rounding (e1) and the z-face's rounding (e2); z lines
  // only e2 (see unit_superellipsoid.h).
  const double e1 = shape.e1(), e2 = shape.e2();
  const Grading gxy(std::min(e1, e2), std::max(e1, e2)), gz(e2, e2);
  std::array<std::vector<double>, 3> grid;
  for (int a = 0; a < 3; ++a) {
    const Grading& g = a == 2 ? gz : gxy;
    grid[a].resize(m + 1);
    for (int i = 0; i <= m; ++i) {
      const int k = i - n;
      const double v = g(std::abs(k) / static_cast<double>(n));
      grid[a][i] = k < 0 ? -v : v;
    }
    grid[a][0] = -1.0, grid[a][n] = 0.0, grid[a][m] = 1.0;
  }

  TriangleMesh mesh;
  const std::size_t nv = 6 * static_cast<std::size_t>(m) * m + 2;
  mesh.vertices.reserve(nv);
  mesh.normals.reserve(nv);
  mesh.triangles.reserve(12 * static_cast<std::size_t>(m) * m);
  // Vertices are identified by their lattice point on the cube's surface, so the faces that
  // share a cube edge share its vertices: that is what makes the mesh closed.
  std::unordered_map<std::uint64_t, std::uint32_t> index;
  index.reserve(nv * 2);
  auto vertex = [&](int i, int j, int k) -> std::uint32_t {
    const std::uint64_t key = (static_cast<std::uint64_t>(i) << 42) | (static_cast<std::uint64_t>(j) << 21) |
                              static_cast<std::uint64_t>(k);
    auto [it, inserted] = index.try_emplace(key, static_cast<std::uint32_t>(mesh.vertices.size()));
    if (inserted) {
      const Vec3 q(grid[0][i], grid[1][j], grid[2][k]);
      const Vec3 p = detail::cube_map_point(shape, q);
      mesh.vertices.push_back(p);
      mesh.normals.push_back(shape.normal(p));
    }
    return it->second;
  };

  for (int axis = 0; axis < 3; ++axis) {
    const int b = (axis + 1) % 3, c = (axis + 2) % 3;  // e_b x e_c = e_axis
    for (int side = 0; side < 2; ++side) {
      const int fixed = side == 0 ? m : 0;
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
          auto at = [&](int di, int dj) {
            int l[3];
            l[axis] = fixed, l[b] = i + di, l[c] = j + dj;
            return vertex(l[0], l[1], l[2]);
          };
          // Counter-clockwise in (b, c) is outward on the + face; reverse on the - face.
          std::uint32_t v00 = at(0, 0), v10 = at(1, 0), v11 = at(1, 1), v01 = at(0, 1);
          if (side == 1) std::swap(v10, v01);
          // Split along the shorter diagonal: the better approximation of a convex surface.
          const double d1 = (mesh.vertices[v00] - mesh.vertices[v11]).squaredNorm();
          const double d2 = (mesh.vertices[v10] - mesh.vertices[v01]).squaredNorm();
          if (d1 <= d2) {
            mesh.triangles.push_back({v00, v10, v11});
            mesh.triangles.push_back({v00, v11, v01});
          } else {
            mesh.triangles.push_back({v00, v10, v01});
            mesh.triangles.push_back({v10, v11, v01});
          }
        }
    }
  }
  return mesh;
}

double mesh_volume(const TriangleMesh& mesh) {
  // Tetrahedra from a point near the middle: smaller terms, less cancellation than origin 0.
  Vec3 o = Vec3::Zero();
  for (const auto& v : mesh.vertices) o += v;
  if (!mesh.vertices.empty()) o /= static_cast<double>(mesh.vertices.size());
  double v = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[t[0]] - o, b = mesh.vertices[t[1]] - o, c = mesh.vertices[t[2]] - o;
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

double mesh_area(const TriangleMesh& mesh) {
  double a = 0;
  for (const auto& t : mesh.triangles)
    a += (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm();
  return 0.5 * a;
}

MeshTopology mesh_topology(const TriangleMesh& mesh) {
  // Per undirected edge: how often it is traversed in each direction.
  std::unordered_map<std::uint64_t, std::pair<int, int>> count;
  count.reserve(mesh.triangles.size() * 2);
  MeshTopology top;
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) ++top.degenerate_triangles;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      auto& c = count[key];
      (a < b ? c.first : c.second) += 1;
    }
  }
  top.edges = count.size();
  for (const auto& [key, c] : count) {
    const int uses = c.first + c.second;
    if (uses == 1) ++top.boundary_edges;
    else if (uses > 2) ++top.nonmanifold_edges;
    else if (c.first != 1) ++top.misoriented_edges;
  }
  return top;
}

MeshFormat mesh_format_for(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  std::string low = ext;
  std::transform(low.begin(), low.end(), low.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (low == ".stl") return MeshFormat::Stl;
  if (low == ".ply") return MeshFormat::Ply;
  if (low == ".obj") return MeshFormat::Obj;
  throw MeshFormatError("unknown mesh file extension \"" + ext + "\" in " + path + " (use .stl, .ply or .obj)");
}

namespace {

void put_u32(std::ostream& out, std::uint32_t v) {
  unsigned char b[4] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8),
                        static_cast<unsigned char>(v >> 16), static_cast<unsigned char>(v >> 24)};
  out.write(reinterpret_cast<const char*>(b), 4);
}
void put_f32(std::ostream& out, double d) { put_u32(out, std::bit_cast<std::uint32_t>(static_cast<float>(d))); }

void write_stl(std::ostream& out, const TriangleMesh& mesh) {
  char header[80] = {};
  std::snprintf(header, sizeof header, "grains poly-superellipsoid mesh");
  out.write(header, 80);
  put_u32(out, static_cast<std::uint32_t>(mesh.triangles.size()));
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    Vec3 nrm = (b - a).cross(c - a);
    nrm = nrm.norm() > 0 ? nrm.normalized() : Vec3::Zero();
    for (const Vec3* v : std::array<const Vec3*, 4>{&nrm, &a, &b, &c})
      for (int k = 0; k < 3; ++k) put_f32(out, (*v)[k]);
    out.put(0), out.put(0);  // attribute byte count
  }
}

void write_ply(std::ostream& out, const TriangleMesh& mesh) {
  out << "ply\nformat ascii 1.0\ncomment grains poly-superellipsoid mesh\n"
      << "element vertex " << mesh.vertices.size() << "\n"
      << "property double x\nproperty double y\nproperty double z\n"
      << "property double nx\nproperty double ny\nproperty double nz\n"
      << "element face " << mesh.triangles.size() << "\n"
      << "property list uchar uint vertex_indices\nend_header\n";
  char buf[256];
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& v = mesh.vertices[i];
    const Vec3 n = i < mesh.normals.size() ? mesh.normals[i] : Vec3::Zero();
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.9g %.9g %.9g\n", v.x(), v.y(), v.z(), n.x(), n.y(), n.z());
    out << buf;
  }
  for (const auto& t : mesh.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
}

void write_obj(std::ostream& out, const TriangleMesh& mesh) {
  out << "# grains poly-superellipsoid mesh\n";
  char buf[256];
  for (const Vec3& v : mesh.vertices) {
    std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", v.x(), v.y(), v.z());
    out << buf;
  }
  const bool normals = mesh.normals.size() == mesh.vertices.size();
  if (normals)
    for (const Vec3& n : mesh.normals) {
      std::snprintf(buf, sizeof buf, "vn %.9g %.9g %.9g\n", n.x(), n.y(), n.z());
      out << buf;
    }
  for (const auto& t : mesh.triangles) {
    if (normals)
      out << "f " << t[0] + 1 << "//" << t[0] + 1 << ' ' << t[1] + 1 << "//" << t[1] + 1 << ' ' << t[2] + 1 << "//"
          << t[2] + 1 << '\n';
    else
      out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
}

}  // namespace

void write_mesh(const TriangleMesh& mesh, const std::string& path) { write_mesh(mesh, path, mesh_format_for(path)); }

void write_mesh(const TriangleMesh& mesh, const std::string& path, MeshFormat format) {
  AtomicFile file(path);
  file.write([&](std::ostream& out) {
    switch (format) {
      case MeshFormat::Stl: write_stl(out, mesh); break;
      case MeshFormat::Ply: write_ply(out, mesh); break;
      case MeshFormat::Obj: write_obj(out, mesh); break;
    }
  });
  file.commit();
}

}  // namespace grains
