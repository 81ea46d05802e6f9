// Scan reading: every real scan reads, the known traps of ../shared/data/scans are handled
// (double PLY, 400 m offsets, unused vertices, open meshes), meshes are oriented, and each
// kind of bad input gives an error naming the file and the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "grains/io/scan.h"
#include "support/io_meshes.h"

using namespace grains;
using namespace grains::io;
namespace tmesh = grains::testmesh;
namespace fs = std::filesystem;

namespace {

const std::string kScans = std::string(GRAINS_SHARED_DIR) + "/data/scans";
std::string scan_path(const std::string& rel) { return kScans + "/" + rel; }

double signed_volume(const Scan& s) {
  double v = 0;
  for (const auto& t : s.triangles) v += s.points[t[0]].dot(s.points[t[1]].cross(s.points[t[2]])) / 6;
  return v;
}

Vec3 extent(const Scan& s) {
  Vec3 lo = s.points[0], hi = s.points[0];
  for (const auto& p : s.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return hi - lo;
}

// Expects read_scan(path) to throw a ScanError whose message names the file and contains `what`.
void expect_error(const std::string& path, const std::string& what) {
  try {
    read_scan(path);
    ADD_FAILURE() << path << ": no error, expected '" << what << "'";
  } catch (const ScanError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

}  // namespace

TEST(ScanRead, EveryRealScanReads) {
  ASSERT_TRUE(fs::is_directory(kScans)) << kScans;
  const auto files = expand_inputs({kScans + "/ibois_stones_MIT", kScans + "/eesd_stones_GPL3",
                                    kScans + "/geotaichi_GPL3"});
  EXPECT_EQ(files.size(), 9u);  // the LICENSE .txt is not taken for a point file
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const Scan s = read_scan(f);
    EXPECT_GE(s.points.size(), 100u);
    const Vec3 e = extent(s);
    EXPECT_GT(e.minCoeff(), 0.0);
    // Centred: the centroid of what was kept is at the origin to rounding.
    Vec3 c = Vec3::Zero();
    for (const auto& p : s.points) c += p;
    EXPECT_LT((c / double(s.points.size())).norm(), 1e-9 * e.maxCoeff());
    if (s.closed) {
      EXPECT_GT(signed_volume(s), 0.0);
    }
  }
}

TEST(ScanRead, DoublePlyWithLargeOffset) {
  const Scan s = read_scan(scan_path("ibois_stones_MIT/ibois_stone_E22_lowres_mesh.ply"));
  EXPECT_EQ(s.format, ScanFormat::Ply);
  EXPECT_NEAR(s.offset.x(), 326, 5);
  EXPECT_NEAR(s.offset.y(), -137, 5);
  EXPECT_NEAR(s.offset.z(), 381, 5);
  const Vec3 e = extent(s);
  EXPECT_GT(e.maxCoeff(), 0.1);
  EXPECT_LT(e.maxCoeff(), 0.4);
  EXPECT_TRUE(s.closed);
  EXPECT_EQ(s.boundary_edges, 0u);
  EXPECT_EQ(s.triangles.size(), 12530u);
}

TEST(ScanRead, UnusedVerticesDropped) {
  const Scan s = read_scan(scan_path("ibois_stones_MIT/ibois_stone_A0_decimated500_mesh.ply"));
  EXPECT_EQ(s.vertices_in_file, 254u);
  EXPECT_EQ(s.points.size(), 252u);
  EXPECT_EQ(s.unused_vertices, 2u);
  EXPECT_TRUE(s.closed);
}

TEST(ScanRead, OpenMeshDetected) {
  const Scan s = read_scan(scan_path("eesd_stones_GPL3/eesd_stoneB_iphone_lidar_OPEN_mesh.stl"));
  EXPECT_FALSE(s.closed);
  // The data README's 89 counts the edges not shared by exactly two faces: 88 boundary edges
  // plus one edge with three faces.
  EXPECT_EQ(s.boundary_edges, 88u);
  EXPECT_EQ(s.nonmanifold_edges, 1u);
  bool noted = false;
  for (const auto& n : s.notes) noted = noted || n.find("open mesh") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(ScanRead, PointCloudPlyAndStlOfOneStone) {
  const Scan cloud = read_scan(scan_path("eesd_stones_GPL3/eesd_stone15_scan_pointcloud_normals.ply"));
  EXPECT_FALSE(cloud.is_mesh());
  EXPECT_EQ(cloud.points.size(), 5510u);
  const Scan mesh = read_scan(scan_path("eesd_stones_GPL3/eesd_stone15_scan_closed_mesh.stl"));
  EXPECT_TRUE(mesh.closed);
  EXPECT_EQ(mesh.points.size(), 14682u);  // STL corners welded to the shared vertices
  EXPECT_EQ(mesh.triangles.size(), 29360u);
  // The same stone: centroids agree to a few % of its size.
  EXPECT_LT((cloud.offset - mesh.offset).norm(), 0.05 * extent(mesh).maxCoeff());
}

TEST(ScanRead, InwardWoundMeshIsFlipped) {
  tmesh::TempDir dir("scanio");
  tmesh::Mesh m = tmesh::icosphere(2, 0.3);
  for (auto& t : m.f) std::swap(t[1], t[2]);
  ASSERT_LT(tmesh::volume(m), 0);
  const std::string path = dir.file("inward.off");
  tmesh::write_off(path, m);
  const Scan s = read_scan(path);
  EXPECT_TRUE(s.closed);
  EXPECT_TRUE(s.flipped);
  EXPECT_NEAR(signed_volume(s), -tmesh::volume(m), 1e-12);
}

TEST(ScanRead, InconsistentWindingIsRepaired) {
  tmesh::Mesh m = tmesh::icosphere(2, 1.0);
  for (std::size_t i = 0; i < m.f.size(); i += 3) std::swap(m.f[i][1], m.f[i][2]);
  const Scan s = make_scan(m.v, m.f, "mixed");
  EXPECT_TRUE(s.closed);
  EXPECT_NEAR(signed_volume(s), tmesh::volume(tmesh::icosphere(2, 1.0)), 1e-12);
}

TEST(ScanRead, RecentredCopyGivesSamePoints) {
  tmesh::Mesh m = tmesh::icosphere(2, 0.1);
  tmesh::Mesh far = m;
  for (auto& p : far.v) p += Vec3(326.5, -137.25, 381.125);
  const Scan a = make_scan(m.v, m.f), b = make_scan(far.v, far.f);
  ASSERT_EQ(a.points.size(), b.points.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.points.size(); ++i) worst = std::max(worst, (a.points[i] - b.points[i]).norm());
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(b.offset.x(), 326.5, 1e-12);
}

TEST(ScanRead, SmallFormats) {
  tmesh::TempDir dir("scanio");
  const tmesh::Mesh m = tmesh::icosphere(1, 2.0);
  const double v = tmesh::volume(m);
  tmesh::write_obj(dir.file("a.obj"), m);
  tmesh::write_off(dir.file("a.off"), m);
  tmesh::write_ply_ascii(dir.file("f.ply"), m, false);
  tmesh::write_ply_ascii(dir.file("d.ply"), m, true);
  for (const char* name : {"a.obj", "a.off", "f.ply", "d.ply"}) {
    SCOPED_TRACE(name);
    const Scan s = read_scan(dir.file(name));
    EXPECT_TRUE(s.closed);
    EXPECT_EQ(s.points.size(), m.v.size());
    EXPECT_NEAR(signed_volume(s), v, 1e-6 * v);
  }
  // OBJ polygons are split: an octagonal prism with quad sides and octagon caps, and stray
  // vertices no face uses.
  std::string obj;
  for (int z = 0; z < 2; ++z)
    for (int k = 0; k < 8; ++k)
      obj += "v " + std::to_string(std::cos(k * M_PI / 4)) + " " + std::to_string(std::sin(k * M_PI / 4)) + " " +
             std::to_string(z) + "\n";
  obj += "v 0 0 0.5\nv 0.1 0.2 0.3\nv 0.4 0.5 0.6\n";
  obj += "f 8 7 6 5 4 3 2 1\nf 9 10 11 12 13 14 15 16\n";
  for (int k = 0; k < 8; ++k)
    obj += "f " + std::to_string(k + 1) + " " + std::to_string((k + 1) % 8 + 1) + " " +
           std::to_string((k + 1) % 8 + 9) + " " + std::to_string(k + 9) + "\n";
  tmesh::write_text(dir.file("prism.obj"), obj);
  const Scan q = read_scan(dir.file("prism.obj"));
  EXPECT_TRUE(q.closed);
  EXPECT_EQ(q.triangles.size(), 2u * 6 + 8 * 2);
  EXPECT_EQ(q.unused_vertices, 3u);
  EXPECT_NEAR(signed_volume(q), 2 * std::sqrt(2.0), 1e-5);  // octagon area 2 sqrt(2) r^2, height 1
  // XYZ text: header, commas, tabs, comments, CRLF.
  std::string xyz = "x,y,z\r\n# a comment\r\n";
  for (const auto& p : m.v) xyz += std::to_string(p.x()) + ",\t" + std::to_string(p.y()) + " , " + std::to_string(p.z()) + "\r\n";
  tmesh::write_text(dir.file("p.csv"), xyz);
  const Scan c = read_scan(dir.file("p.csv"));
  EXPECT_FALSE(c.is_mesh());
  EXPECT_EQ(c.points.size(), m.v.size());
  // PCD with double fields (a plain PointXYZ conversion would misread them).
  std::string pcd = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                    std::to_string(m.v.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                    std::to_string(m.v.size()) + "\nDATA ascii\n";
  for (const auto& p : m.v) pcd += std::to_string(p.x() + 500) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
  tmesh::write_text(dir.file("p.pcd"), pcd);
  const Scan d = read_scan(dir.file("p.pcd"));
  EXPECT_EQ(d.points.size(), m.v.size());
  EXPECT_NEAR(d.offset.x(), 500.0, 1e-3);
  EXPECT_NEAR(extent(d).x(), extent(c).x(), 1e-5);
}

TEST(ScanRead, BinaryFormats) {
  tmesh::TempDir dir("scanio");
  const tmesh::Mesh m = tmesh::icosphere(1, 0.05);
  const Vec3 far(326.0, -137.0, 381.0);
  auto put = [](std::ofstream& o, auto v) { o.write(reinterpret_cast<const char*>(&v), sizeof v); };
  // Binary little-endian PLY, double coordinates far from the origin (the E22 trap, generated).
  {
    std::ofstream o(dir.file("d.ply"), std::ios::binary);
    o << "ply\nformat binary_little_endian 1.0\nelement vertex " << m.v.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << m.f.size()
      << "\nproperty list uchar uint vertex_indices\nend_header\n";
    for (const auto& p : m.v)
      for (int k = 0; k < 3; ++k) put(o, static_cast<double>(p[k] + far[k]));
    for (const auto& t : m.f) {
      put(o, static_cast<unsigned char>(3));
      for (int v : t) put(o, static_cast<unsigned>(v));
    }
  }
  // Binary STL, wound inward: read, welded, flipped outward.
  {
    std::ofstream o(dir.file("in.stl"), std::ios::binary);
    o << std::string(80, ' ');
    put(o, static_cast<std::uint32_t>(m.f.size()));
    for (const auto& t : m.f) {
      for (int k = 0; k < 3; ++k) put(o, 0.0f);
      for (int v : {t[0], t[2], t[1]})
        for (int k = 0; k < 3; ++k) put(o, static_cast<float>(m.v[v][k]));
      put(o, static_cast<std::uint16_t>(0));
    }
  }
  // Binary PCD, float fields plus an extra intensity field between them.
  {
    std::ofstream o(dir.file("p.pcd"), std::ios::binary);
    o << "VERSION 0.7\nFIELDS x intensity y z\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH " << m.v.size()
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << m.v.size() << "\nDATA binary\n";
    for (const auto& p : m.v) {
      put(o, static_cast<float>(p.x()));
      put(o, 7.0f);
      put(o, static_cast<float>(p.y()));
      put(o, static_cast<float>(p.z()));
    }
  }
  const Scan d = read_scan(dir.file("d.ply"));
  EXPECT_TRUE(d.closed);
  EXPECT_LT((d.offset - far).norm(), 1e-9);
  EXPECT_NEAR(signed_volume(d), tmesh::volume(m), 1e-12);
  const Scan stl = read_scan(dir.file("in.stl"));
  EXPECT_TRUE(stl.closed);
  EXPECT_TRUE(stl.flipped);
  EXPECT_EQ(stl.points.size(), m.v.size());
  EXPECT_NEAR(signed_volume(stl), tmesh::volume(m), 1e-6 * tmesh::volume(m));
  const Scan pcd = read_scan(dir.file("p.pcd"));
  EXPECT_EQ(pcd.points.size(), m.v.size());
  EXPECT_NEAR(extent(pcd).z(), extent(d).z(), 1e-6);
}

TEST(ScanRead, BadInputsNameFileAndReason) {
  tmesh::TempDir dir("scanio");
  auto f = [&](const std::string& n, const std::string& text) {
    tmesh::write_text(dir.file(n), text);
    return dir.file(n);
  };
  std::string ten;
  for (int i = 0; i < 12; ++i) ten += std::to_string(i % 3) + " " + std::to_string(i % 4) + " " + std::to_string(i % 5) + "\n";
  expect_error(f("empty.xyz", ""), "file is empty");
  expect_error(f("empty.ply", ""), "file is empty");
  expect_error(f("few.xyz", "0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n"), "only 5 points");
  expect_error(f("nan.xyz", ten + "1 nan 2\n"), "line 13: non-finite");
  expect_error(f("inf.csv", "x,y,z\n" + ten + "1,2,inf\n"), "line 14: non-finite");
  expect_error(f("word.xyz", ten + "1 two 3\n"), "line 13: cannot read 'two'");
  expect_error(f("short.xyz", ten + "1 2\n"), "line 13: expected at least 3 values");
  std::string line, plane;
  for (int i = 0; i < 20; ++i) {
    line += std::to_string(0.1 * i) + " " + std::to_string(0.2 * i) + " " + std::to_string(-0.3 * i) + "\n";
    plane += std::to_string(i % 5) + " " + std::to_string(i / 5) + " 7\n";
  }
  expect_error(f("line.xyz", line), "collinear");
  expect_error(f("plane.xyz", plane), "coplanar");
  expect_error(f("same.xyz", std::string(20, ' ') + [] { std::string s; for (int i = 0; i < 20; ++i) s += "1 2 3\n"; return s; }()), "coincide");
  expect_error(f("zeros.xyz", [] { std::string s; for (int i = 0; i < 20; ++i) s += "0 0 0\n"; return s; }()), "exactly (0,0,0)");
  expect_error(f("grain.foo", ten), "unknown format '.foo'");
  expect_error(dir.file("missing.ply"), "cannot open");
  expect_error(dir.path.string(), "is a directory");
  expect_error(f("junk.ply", "this is not a ply file\n"), "not a PLY file");
  expect_error(f("trunc.ply", "ply\nformat ascii 1.0\nelement vertex 20\nproperty float x\nproperty float y\n"
                              "property float z\nend_header\n0 0 0\n1 0 0\n"),
               "PLY header declares 20 vertices, but the data ends after 2 vertices");
  expect_error(f("junk.pcd", "garbage\n"), "cannot parse as PCD");
  expect_error(f("bad.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 9\n"), "");
  // make_scan checks indices and points just as the readers do.
  EXPECT_THROW(make_scan({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {{0, 1, 5}}, "mem"), ScanError);
  EXPECT_THROW(make_scan(std::vector<Vec3>(12, Vec3(NAN, 0, 0)), {}, "mem"), ScanError);
}

TEST(ScanRead, UnreadableFile) {
  tmesh::TempDir dir("scanio");
  const std::string path = dir.file("locked.xyz");
  tmesh::write_text(path, "1 2 3\n");
  fs::permissions(path, fs::perms::none);
  if (::geteuid() != 0) {
    expect_error(path, "cannot open");
    return;
  }
  // Root reads any file (CI runs as root): the read runs in a forked child that has dropped
  // to an unprivileged user, and exits 0 only on the error that names the file. Where even
  // that is refused (a user namespace without uid 65534), nothing here can be unreadable.
  const pid_t probe = ::fork();
  if (probe == 0) std::_Exit(::setgid(65534) == 0 && ::setuid(65534) == 0 ? 0 : 1);
  int status = 0;
  ASSERT_EQ(::waitpid(probe, &status, 0), probe);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) GTEST_SKIP() << "root, and cannot drop to uid 65534 here";
  EXPECT_EXIT(
      {
        if (::setgid(65534) != 0 || ::setuid(65534) != 0) std::_Exit(2);
        int code = 3;
        try {
          read_scan(path);
          code = 4;  // read: no error
        } catch (const ScanError& e) {
          const std::string msg = e.what();
          code = msg.find(path) != std::string::npos && msg.find("cannot open") != std::string::npos ? 0 : 5;
        }
        std::_Exit(code);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(ScanInputs, ExpandDirectoriesGlobsAndFiles) {
  tmesh::TempDir dir("scanio");
  const tmesh::Mesh m = tmesh::icosphere(1);
  tmesh::write_off(dir.file("b.off"), m);
  tmesh::write_obj(dir.file("a.obj"), m);
  tmesh::write_text(dir.file("README.txt"), "not points\n");
  tmesh::write_text(dir.file("notes.md"), "x\n");
  tmesh::write_text(dir.file("pts.txt"), "1 2 3\n4 5 6\n");
  const auto all = expand_inputs({dir.path.string()});
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(fs::path(all[0]).filename(), "a.obj");
  EXPECT_EQ(fs::path(all[2]).filename(), "pts.txt");
  const auto globbed = expand_inputs({dir.file("*.o*"), dir.file("a.obj")});
  ASSERT_EQ(globbed.size(), 2u);  // de-duplicated
  const auto passed = expand_inputs({dir.file("missing.ply")});
  ASSERT_EQ(passed.size(), 1u);
  EXPECT_THROW(expand_inputs({dir.file("*.stl")}), ScanError);
  tmesh::TempDir empty("scanio");
  EXPECT_THROW(expand_inputs({empty.path.string()}), ScanError);
}
