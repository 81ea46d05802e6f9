// The surface mesh: closed 2-manifold, outward, on the surface, enclosed volume converging
// to the closed form; the STL / PLY / OBJ writers read back.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "grains/shape/mass_properties.h"
#include "grains/shape/mesh.h"
#include "shape_test_util.h"

using namespace grains;
namespace fs = std::filesystem;

namespace {

std::vector<PolySuperellipsoid> cases() {
  return {PolySuperellipsoid::sphere(1.0),
          PolySuperellipsoid::superellipsoid(1, 0.6, 0.4, 0.1, 0.1),    // blocky
          PolySuperellipsoid::superellipsoid(1, 0.6, 0.4, 1.9, 1.9),    // sharp
          PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 1.0, 1.0),  // the paper's Fig. 2
          PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.3, 1.7),
          PolySuperellipsoid({0.02, 4.0, 1.0, 1.0, 3.0, 0.05}, 1.6, 0.2)};
}

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("grains_test_mesh_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(Mesh, WatertightOutwardAndOnTheSurface) {
  for (const auto& s : cases())
    for (int res : {1, 2, 7, 16}) {
      SCOPED_TRACE(::testing::Message() << to_string(s.kind()) << " e " << s.e1() << "," << s.e2() << " res " << res);
      const auto m = surface_mesh(s, res);
      EXPECT_EQ(m.vertices.size(), 24u * res * res + 2);
      EXPECT_EQ(m.triangles.size(), 48u * res * res);
      const auto top = mesh_topology(m);
      EXPECT_TRUE(top.watertight());
      EXPECT_EQ(top.boundary_edges, 0u);
      EXPECT_EQ(top.nonmanifold_edges, 0u);
      EXPECT_EQ(top.misoriented_edges, 0u);
      // Euler characteristic of a sphere: V - E + F = 2, every edge in exactly 2 triangles.
      EXPECT_EQ(static_cast<long>(m.vertices.size()) - static_cast<long>(top.edges) +
                    static_cast<long>(m.triangles.size()),
                2);
      EXPECT_EQ(2 * top.edges, 3 * m.triangles.size());
      for (const auto& v : m.vertices) EXPECT_NEAR(s.inside_outside(v), 1.0, 1e-12);
      // Outward: positive enclosed volume, and every face normal points away from the
      // geometric centre (the shape is convex and star-shaped about it).
      EXPECT_GT(mesh_volume(m), 0.0);
      for (const auto& t : m.triangles) {
        const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
        EXPECT_GE((b - a).cross(c - a).dot((a + b + c) / 3.0), 0.0);
      }
      for (std::size_t i = 0; i < m.vertices.size(); ++i) EXPECT_NEAR(m.normals[i].norm(), 1.0, 1e-12);
    }
}

TEST(Mesh, VolumeConvergesToTheClosedForm) {
  for (const auto& s : cases()) {
    SCOPED_TRACE(::testing::Message() << "e " << s.e1() << "," << s.e2());
    const double v = mass_properties(s).volume;
    double last = 1e300;
    for (int res : {4, 8, 16, 32, 64}) {
      const double err = (v - mesh_volume(surface_mesh(s, res))) / v;
      // Inscribed polyhedron of a convex body: never more than the body.
      EXPECT_GE(err, -1e-12) << res;
      EXPECT_LT(err, 0.6 * last) << res;  // second order: each doubling cuts it ~4x
      last = err;
    }
    EXPECT_LT(last, 2e-3);
  }
}

TEST(Mesh, RejectsBadResolutionAndExtension) {
  const auto s = PolySuperellipsoid::sphere(1);
  EXPECT_THROW(surface_mesh(s, 0), std::invalid_argument);
  EXPECT_THROW(surface_mesh(s, 5000), std::invalid_argument);
  EXPECT_EQ(mesh_format_for("a/b.STL"), MeshFormat::Stl);
  EXPECT_EQ(mesh_format_for("x.ply"), MeshFormat::Ply);
  EXPECT_EQ(mesh_format_for("x.Obj"), MeshFormat::Obj);
  try {
    mesh_format_for("out.vtk");
    FAIL() << "no error";
  } catch (const MeshFormatError& e) {
    EXPECT_NE(std::string(e.what()).find(".vtk"), std::string::npos);
  }
  EXPECT_THROW(write_mesh(surface_mesh(s, 2), "/nonexistent_dir_grains/x.stl"), std::runtime_error);
}

TEST(Mesh, WritersReadBack) {
  const auto s = PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4);
  const auto m = surface_mesh(s, 6);
  const fs::path dir = temp_dir();

  // Binary STL: 80-byte header, count, 50 bytes per triangle.
  const fs::path stl = dir / "m.stl";
  write_mesh(m, stl.string());
  ASSERT_EQ(fs::file_size(stl), 84u + 50u * m.triangles.size());
  {
    std::ifstream in(stl, std::ios::binary);
    char header[80];
    in.read(header, 80);
    std::uint32_t n = 0;
    in.read(reinterpret_cast<char*>(&n), 4);
    ASSERT_EQ(n, m.triangles.size());
    double vol = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      float f[12];
      in.read(reinterpret_cast<char*>(f), 48);
      in.ignore(2);
      const Vec3 nrm(f[0], f[1], f[2]), a(f[3], f[4], f[5]), b(f[6], f[7], f[8]), c(f[9], f[10], f[11]);
      EXPECT_GT(nrm.dot((b - a).cross(c - a)), 0.0);
      vol += a.dot(b.cross(c)) / 6;
    }
    EXPECT_NEAR(vol, mesh_volume(m), 1e-5 * vol);
  }

  // PLY (ASCII): header counts, vertices to full precision.
  const fs::path ply = dir / "m.ply";
  write_mesh(m, ply.string());
  {
    std::ifstream in(ply);
    std::string line;
    std::size_t nv = 0, nf = 0;
    while (std::getline(in, line) && line != "end_header") {
      std::sscanf(line.c_str(), "element vertex %zu", &nv);
      std::sscanf(line.c_str(), "element face %zu", &nf);
    }
    ASSERT_EQ(nv, m.vertices.size());
    ASSERT_EQ(nf, m.triangles.size());
    for (std::size_t i = 0; i < nv; ++i) {
      Vec3 p, n;
      in >> p.x() >> p.y() >> p.z() >> n.x() >> n.y() >> n.z();
      EXPECT_EQ(p, m.vertices[i]);
    }
    int k;
    std::uint32_t a, b, c;
    in >> k >> a >> b >> c;
    EXPECT_EQ(k, 3);
    EXPECT_EQ((std::array<std::uint32_t, 3>{a, b, c}), m.triangles[0]);
  }

  // OBJ: v / vn / f with 1-based indices.
  const fs::path obj = dir / "m.obj";
  write_mesh(m, obj.string());
  {
    std::ifstream in(obj);
    std::string line;
    std::size_t nv = 0, nn = 0, nf = 0;
    while (std::getline(in, line)) {
      if (line.rfind("v ", 0) == 0) ++nv;
      if (line.rfind("vn ", 0) == 0) ++nn;
      if (line.rfind("f ", 0) == 0) {
        ++nf;
        unsigned a, b, c;
        ASSERT_EQ(std::sscanf(line.c_str(), "f %u//%*u %u//%*u %u//%*u", &a, &b, &c), 3);
        EXPECT_GE(std::min({a, b, c}), 1u);
        EXPECT_LE(std::max({a, b, c}), m.vertices.size());
      }
    }
    EXPECT_EQ(nv, m.vertices.size());
    EXPECT_EQ(nn, m.vertices.size());
    EXPECT_EQ(nf, m.triangles.size());
  }
  // Nothing but the three outputs: the temporary files were renamed away.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 3u);
  fs::remove_all(dir);
}
