// Morphology descriptors: exact values on generated solids (Platonic solids, spheres,
// ellipsoids), consistency on the real scans (one stone at two resolutions, a stone far from
// the origin, an inward-wound copy, an open scan, a flat slab) and the JSON form.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "grains/morphology/descriptors.h"
#include "grains/shape/mass_properties.h"
#include "support/io_meshes.h"

using namespace grains;
using namespace grains::morphology;
namespace tmesh = grains::testmesh;

namespace {

const std::string kScans = std::string(GRAINS_SHARED_DIR) + "/data/scans";

Descriptors describe_mesh(const tmesh::Mesh& m) { return describe_scan(io::make_scan(m.v, m.f, "test mesh")); }

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Splits each triangle at its centroid into three coplanar ones: the geometry is unchanged,
// and the small solids get the 10 points read_scan/make_scan ask for.
tmesh::Mesh split_faces(tmesh::Mesh m) {
  const auto faces = m.f;
  m.f.clear();
  for (const auto& t : faces) {
    const int ci = static_cast<int>(m.v.size());
    m.v.push_back((m.v[t[0]] + m.v[t[1]] + m.v[t[2]]) / 3);
    m.f.push_back({t[0], t[1], ci});
    m.f.push_back({t[1], t[2], ci});
    m.f.push_back({t[2], t[0], ci});
  }
  return m;
}

}  // namespace

TEST(Descriptors, PlatonicSolidsExactWadellSphericity) {
  // pi^(1/3) (6V)^(2/3) / A in closed form for each solid.
  const struct {
    const char* name;
    tmesh::Mesh mesh;
    double psi;
  } cases[] = {{"tetrahedron", tmesh::tetrahedron(), std::cbrt(M_PI / 2) / std::sqrt(3.0)},
               {"cube", tmesh::cube(), std::cbrt(M_PI / 6)},
               {"octahedron", tmesh::octahedron(), std::cbrt(M_PI / (3 * std::sqrt(3.0)))},
               {"icosahedron", tmesh::icosahedron(),
                std::pow(M_PI, 1.0 / 3) * std::pow(6 * 5 * (3 + std::sqrt(5.0)) / 12, 2.0 / 3) / (5 * std::sqrt(3.0))}};
  const double rounded[] = {0.671, 0.806, 0.846, 0.939};
  int k = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const tmesh::Mesh m = split_faces(split_faces(c.mesh));
    const Descriptors d = describe_mesh(m);
    ASSERT_TRUE(d.wadell_sphericity);
    EXPECT_NEAR(*d.wadell_sphericity, c.psi, 1e-12);
    EXPECT_NEAR(*d.wadell_sphericity, rounded[k++], 5e-4);
    EXPECT_NEAR(*d.convexity, 1.0, 1e-12);
    EXPECT_EQ(d.source, "closed mesh");
  }
}

TEST(Descriptors, CubeAxesBothMethods) {
  tmesh::Mesh m = tmesh::icosphere(0);  // >= 10 vertices
  const Descriptors ico = describe_mesh(m);
  // The icosahedron is equant: every method gives L = I = S.
  EXPECT_NEAR(ico.inertia_ellipsoid->elongation, 1.0, 1e-9);
  EXPECT_NEAR(ico.inertia_ellipsoid->flatness, 1.0, 1e-9);
  EXPECT_EQ(ico.inertia_ellipsoid->zingg, Zingg::Spheroid);
  // A 4 x 2 x 1 box: the minimum-volume box is the box itself; the inertia ellipsoid of a box
  // with edges a has semi-axes sqrt(5/12) a, full lengths sqrt(5/3) a.
  tmesh::Mesh c = tmesh::cube();
  for (auto& p : c.v) p = p.cwiseProduct(Vec3(2, 1, 0.5));
  c = split_faces(c);
  const Descriptors d = describe_mesh(c);
  EXPECT_NEAR(*d.volume, 8.0, 1e-12);
  EXPECT_NEAR(*d.surface_area, 2 * (8 + 2 + 4), 1e-12);
  EXPECT_NEAR(d.min_volume_box->L, 4, 1e-6);
  EXPECT_NEAR(d.min_volume_box->I, 2, 1e-6);
  EXPECT_NEAR(d.min_volume_box->S, 1, 1e-6);
  EXPECT_NEAR(d.inertia_ellipsoid->L, std::sqrt(5.0 / 3) * 4, 1e-9);
  EXPECT_NEAR(d.inertia_ellipsoid->S, std::sqrt(5.0 / 3) * 1, 1e-9);
  EXPECT_NEAR(d.min_volume_box->elongation, 0.5, 1e-6);
  EXPECT_NEAR(d.min_volume_box->krumbein_sphericity, std::cbrt(2.0 / 16), 1e-6);
  EXPECT_EQ(d.min_volume_box->zingg, Zingg::Blade);
  // Surface orientation tensor of a box: eigenvalues are the face-area fractions 16/28, 8/28, 4/28.
  EXPECT_NEAR(d.orientation->eigenvalues.sum(), 1.0, 1e-12);
  EXPECT_NEAR(d.orientation->eigenvalues[0], 16.0 / 28, 1e-12);
}

TEST(Descriptors, SphereSphericityConvergesToOne) {
  double last = 0;
  for (int level = 1; level <= 4; ++level) {
    const Descriptors d = describe_mesh(tmesh::icosphere(level, 0.7));
    EXPECT_GT(*d.wadell_sphericity, last);
    EXPECT_LT(*d.wadell_sphericity, 1.0);
    last = *d.wadell_sphericity;
    EXPECT_LT(d.orientation->anisotropy, 0.02);
  }
  EXPECT_GT(last, 0.999);
}

TEST(Descriptors, ZinggClassesAndAngularity) {
  EXPECT_EQ(zingg_class(0.9, 0.9), Zingg::Spheroid);
  EXPECT_EQ(zingg_class(0.9, 0.3), Zingg::Disc);
  EXPECT_EQ(zingg_class(0.3, 0.3), Zingg::Blade);
  EXPECT_EQ(zingg_class(0.3, 0.9), Zingg::Rod);
  EXPECT_NEAR(angularity_of_exponent(1.0), 0.0, 1e-12);
  EXPECT_NEAR(angularity_of_exponent(1e-9), 1.0, 1e-6);
  EXPECT_NEAR(angularity_of_exponent(2.0), 1.0, 1e-12);
  EXPECT_NEAR(angularity_of_exponent(0.5), 0.660, 1e-3);  // docs/morphology.md examples
  EXPECT_NEAR(angularity_of_exponent(1.5), 0.526, 1e-3);
  EXPECT_LT(angularity_of_exponent(0.5), angularity_of_exponent(0.2));
  EXPECT_LT(angularity_of_exponent(1.5), angularity_of_exponent(1.8));
}

TEST(Descriptors, ShapeSphereEllipsoidAndPolySuperellipsoid) {
  const Descriptors s = describe_shape(PolySuperellipsoid::sphere(2.0));
  EXPECT_NEAR(*s.volume, 4.0 / 3 * M_PI * 8, 1e-9);
  EXPECT_NEAR(*s.surface_area, 4 * M_PI * 4, 4 * M_PI * 4 * 1e-6);
  EXPECT_NEAR(*s.wadell_sphericity, 1.0, 1e-6);
  EXPECT_NEAR(*s.equivalent_diameter, 4.0, 1e-12);
  EXPECT_NEAR(s.angularity->index, 0.0, 1e-12);
  // An ellipsoid's inertia-equivalent ellipsoid is itself.
  const Descriptors e = describe_shape(PolySuperellipsoid::ellipsoid(3, 2, 1));
  EXPECT_NEAR(e.inertia_ellipsoid->L, 6, 1e-9);
  EXPECT_NEAR(e.inertia_ellipsoid->I, 4, 1e-9);
  EXPECT_NEAR(e.inertia_ellipsoid->S, 2, 1e-9);
  // The box of an ellipsoid is its own axis-aligned box; extents exact from the support function.
  EXPECT_NEAR(e.min_volume_box->L, 6, 1e-12);
  EXPECT_NEAR(e.min_volume_box->I, 4, 1e-12);
  EXPECT_NEAR(e.min_volume_box->S, 2, 1e-12);
  // Near-cube superellipsoid: sphericity above the cube's 0.806, the area converged (a mesh
  // twice as fine changes it by < 1e-4).
  const auto cube = PolySuperellipsoid::superellipsoid(1, 1, 1, 0.1, 0.1);
  const Descriptors c = describe_shape(cube);
  EXPECT_GT(*c.wadell_sphericity, 0.806);
  EXPECT_LT(*c.wadell_sphericity, 0.86);
  EXPECT_LT(rel(*c.surface_area, *describe_shape(cube, 128).surface_area), 1e-4);
  EXPECT_GT(c.angularity->index, 0.9);
  // Poly-superellipsoid: asymmetry from the radii, exact volume.
  const PolySuperellipsoid p({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4);
  const Descriptors d = describe_shape(p);
  EXPECT_NEAR(*d.volume, mass_properties(p).volume, 1e-12);
  EXPECT_NEAR((*d.asymmetry)[0], 0.5 / 1.5, 1e-12);
  EXPECT_NEAR((*d.asymmetry)[1], -2.0 / 3.0, 1e-12);
  EXPECT_NEAR((*d.asymmetry)[2], -1.2 / 2.2, 1e-12);
  EXPECT_EQ(*d.convexity, 1.0);
  EXPECT_LT(*d.wadell_sphericity, 1.0);
  EXPECT_GT(*d.wadell_sphericity, 0.5);
}

TEST(Descriptors, RealStoneTwoResolutionsAndOffset) {
  const io::Scan aaa = io::read_scan(kScans + "/ibois_stones_MIT/ibois_stone_AAA_lowres_mesh.ply");
  const io::Scan e22 = io::read_scan(kScans + "/ibois_stones_MIT/ibois_stone_E22_lowres_mesh.ply");
  const Descriptors da = describe_scan(aaa), de = describe_scan(e22);
  EXPECT_LT(rel(*da.volume, *de.volume), 0.02);
  EXPECT_LT(rel(*da.surface_area, *de.surface_area), 0.05);
  EXPECT_LT(rel(da.inertia_ellipsoid->L, de.inertia_ellipsoid->L), 0.02);
  EXPECT_LT(rel(da.min_volume_box->L, de.min_volume_box->L), 0.05);
  EXPECT_GT(*de.convexity, 0.8);
  EXPECT_LE(*de.convexity, 1.0);
  // E22 as stored (about 400 m from the origin) and recentred: the same descriptors.
  std::vector<Vec3> stored = e22.points;
  for (auto& p : stored) p += e22.offset;
  const Descriptors ds = describe_scan(io::make_scan(stored, e22.triangles, "stored"));
  const Descriptors dr = describe_scan(io::make_scan(e22.points, e22.triangles, "recentred"));
  EXPECT_LT(rel(*ds.volume, *dr.volume), 1e-9);
  EXPECT_LT(rel(*ds.surface_area, *dr.surface_area), 1e-9);
  EXPECT_LT(rel(*ds.wadell_sphericity, *dr.wadell_sphericity), 1e-9);
  EXPECT_LT(rel(ds.inertia_ellipsoid->S, dr.inertia_ellipsoid->S), 1e-9);
  EXPECT_LT(rel(ds.min_volume_box->L, dr.min_volume_box->L), 1e-3);
  EXPECT_LT(rel(*ds.convexity, *dr.convexity), 1e-9);
}

TEST(Descriptors, InwardWoundMeshGivesSameDescriptors) {
  const io::Scan s = io::read_scan(kScans + "/eesd_stones_GPL3/eesd_test_stone_768f_ascii.stl");
  auto tris = s.triangles;
  for (auto& t : tris) std::swap(t[1], t[2]);
  const io::Scan inward = io::make_scan(s.points, tris, "inward");
  EXPECT_TRUE(inward.flipped);
  const Descriptors a = describe_scan(s), b = describe_scan(inward);
  EXPECT_GT(*b.volume, 0);
  EXPECT_NEAR(*a.volume, *b.volume, 1e-12 * *a.volume);
  EXPECT_NEAR(*a.wadell_sphericity, *b.wadell_sphericity, 1e-12);
}

TEST(Descriptors, OpenMeshUndefinedAreNull) {
  const io::Scan s = io::read_scan(kScans + "/eesd_stones_GPL3/eesd_stoneB_iphone_lidar_OPEN_mesh.stl");
  const Descriptors d = describe_scan(s);
  EXPECT_EQ(d.source, "open mesh");
  EXPECT_FALSE(d.volume);
  EXPECT_FALSE(d.wadell_sphericity);
  EXPECT_FALSE(d.convexity);
  EXPECT_FALSE(d.inertia_ellipsoid);
  EXPECT_TRUE(d.min_volume_box);
  EXPECT_NE(d.why_undefined("volume").find("open mesh"), std::string::npos);
  const nlohmann::json j = d;
  EXPECT_TRUE(j["volume"].is_null());
  EXPECT_TRUE(j["wadell_sphericity"].is_null());
  EXPECT_TRUE(j["convexity"].is_null());
  EXPECT_TRUE(j["inertia_ellipsoid"].is_null());
  EXPECT_TRUE(j["undefined"]["volume"].is_string());
  EXPECT_TRUE(j["min_volume_box"]["L"].is_number());
}

TEST(Descriptors, FlatSlabAndPointCloud) {
  const Descriptors a0 = describe_scan(io::read_scan(kScans + "/ibois_stones_MIT/ibois_stone_A0_decimated500_mesh.ply"));
  EXPECT_NEAR(a0.min_volume_box->s_over_l, 0.12, 0.015);
  EXPECT_NEAR(a0.inertia_ellipsoid->s_over_l, 0.12, 0.015);
  EXPECT_EQ(a0.points, 252u);
  EXPECT_NE(a0.min_volume_box->zingg, Zingg::Spheroid);
  // Stone 15 as a point cloud (its hull) and as a closed mesh: the hull bounds the mesh.
  const Descriptors cloud = describe_scan(io::read_scan(kScans + "/eesd_stones_GPL3/eesd_stone15_scan_pointcloud_normals.ply"));
  const Descriptors mesh = describe_scan(io::read_scan(kScans + "/eesd_stones_GPL3/eesd_stone15_scan_closed_mesh.stl"));
  EXPECT_EQ(cloud.source, "point cloud (convex hull)");
  EXPECT_FALSE(cloud.convexity);
  EXPECT_GT(*cloud.volume, *mesh.volume * 0.95);
  // The scanner's cloud and the reconstructed mesh differ by a few % (smoothing).
  EXPECT_LT(rel(*cloud.volume, *mesh.hull_volume), 0.1);
  EXPECT_LT(rel(cloud.min_volume_box->L, mesh.min_volume_box->L), 0.1);
}

TEST(Descriptors, RealStonesWithinSandAtlasRanges) {
  // Plausibility, not truth: the published voxel-based values for three sands span a range;
  // the closed real stones' sphericity and convexity fall in it (with 0.05 slack for the
  // method difference: voxels against meshes).
  double psi_lo = 1, psi_hi = 0, cx_lo = 1, cx_hi = 0;
  for (const char* name : {"hostun-0000005.csv", "ottawa-0000008.csv", "caicos-0000001.csv"}) {
    std::ifstream in(std::string(GRAINS_SHARED_DIR) + "/data/sand_atlas_descriptors/" + name);
    ASSERT_TRUE(in) << name;
    std::string line;
    std::getline(in, line);  // header: ..., True Sphericity (col 6), Convexity (col 7), ...
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::string cell;
      std::vector<double> v;
      while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
      ASSERT_GE(v.size(), 8u);
      psi_lo = std::min(psi_lo, v[6]), psi_hi = std::max(psi_hi, v[6]);
      cx_lo = std::min(cx_lo, v[7]), cx_hi = std::max(cx_hi, v[7]);
    }
  }
  for (const auto& f : io::expand_inputs({kScans + "/ibois_stones_MIT", kScans + "/eesd_stones_GPL3", kScans + "/geotaichi_GPL3"})) {
    const io::Scan s = io::read_scan(f);
    if (!s.closed) continue;
    SCOPED_TRACE(f);
    const Descriptors d = describe_scan(s);
    EXPECT_GT(*d.wadell_sphericity, psi_lo - 0.05);
    EXPECT_LT(*d.wadell_sphericity, psi_hi + 0.05);
    EXPECT_GT(*d.convexity, cx_lo - 0.05);
    EXPECT_LE(*d.convexity, std::min(1.0, cx_hi + 0.05));
  }
}
