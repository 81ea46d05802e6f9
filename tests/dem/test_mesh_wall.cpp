// Facet walls from STL (grains/dem/mesh_wall.h): reading ASCII and binary STL, scene errors,
// a grain on a two-triangle STL plane moving exactly as on the same plane wall (across the
// seam), edge / vertex / ridge / seam contacts with the right normal and a single force,
// and grains settling inside an STL cylinder.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "grains/checkpoint/checkpoint.h"
#include "grains/dem/mesh_wall.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"

namespace fs = std::filesystem;
using namespace grains::dem;
using grains::Vec3;
using Tri = std::array<Vec3, 3>;

namespace {

using grains::testdem::scratch_dir;

void write_binary_stl(const fs::path& path, const std::vector<Tri>& tris) {
  std::ofstream os(path, std::ios::binary);
  char header[80] = "solid but binary";  // exporters do this: the size decides
  os.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(tris.size());
  os.write(reinterpret_cast<const char*>(&n), 4);
  for (const Tri& t : tris) {
    float f[12] = {0, 0, 1};
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) f[3 + 3 * c + d] = static_cast<float>(t[c][d]);
    os.write(reinterpret_cast<const char*>(f), 48);
    const std::uint16_t attr = 0;
    os.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

// The square [-h, h]^2 of the plane through the origin, tilted by `tilt` about x, as two
// triangles split along the diagonal x = y (in the square's own coordinates).
std::vector<Tri> tilted_square(double h, double tilt) {
  const double c = std::cos(tilt), s = std::sin(tilt);
  auto P = [&](double x, double y) { return Vec3(x, c * y, s * y); };
  return {{P(-h, -h), P(h, -h), P(h, h)}, {P(-h, -h), P(h, h), P(-h, h)}};
}

// An open-topped cylinder (n-gon side, fan bottom) of radius r and height H, centre (0, 0).
std::vector<Tri> cylinder(double r, double H, int n) {
  std::vector<Tri> t;
  for (int k = 0; k < n; ++k) {
    const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
    const Vec3 p0(r * std::cos(a0), r * std::sin(a0), 0), p1(r * std::cos(a1), r * std::sin(a1), 0);
    const Vec3 up(0, 0, H);
    t.push_back({p0, p1, p1 + up});
    t.push_back({p0, p1 + up, p0 + up});
    t.push_back({Vec3::Zero(), p1, p0});
  }
  return t;
}

const char* kMaterials = R"([[materials]]
name = "g"
kn = 2e4
kt = 1.5e4
friction = 0.4
restitution = 0.4
)";

std::string error_of(const std::string& text, const fs::path& dir) {
  try {
    load_scene_text(text, "scene.toml", dir.string());
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(DemMeshWall, ReadsAsciiAndBinaryStlAndWelds) {
  const fs::path d = scratch_dir("stl_read");
  const auto sq = tilted_square(1, 0.2);
  write_stl((d / "a.stl").string(), sq);
  write_binary_stl(d / "b.stl", sq);
  for (const char* f : {"a.stl", "b.stl"}) {
    const auto t = read_stl((d / f).string());
    ASSERT_EQ(t.size(), 2u) << f;
    for (int c = 0; c < 3; ++c) EXPECT_LT((t[1][c] - sq[1][c]).norm(), 1e-6) << f;  // float in binary
    const FacetMesh m = FacetMesh::build(t);
    EXPECT_EQ(m.v.size(), 4u) << f;  // the diagonal's corners welded
    EXPECT_EQ(m.tri.size(), 2u);
  }
  std::ofstream(d / "bad.stl") << "this is not an stl file at all, not even close to one, really not";
  EXPECT_THROW(read_stl((d / "bad.stl").string()), StlError);
  std::ofstream(d / "empty.stl") << "solid nothing\nendsolid nothing\n";
  EXPECT_THROW(read_stl((d / "empty.stl").string()), StlError);
  std::ofstream(d / "cut.stl") << "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0";
  EXPECT_THROW(read_stl((d / "cut.stl").string()), StlError);
  EXPECT_THROW(read_stl((d / "missing.stl").string()), StlError);
}

TEST(DemMeshWall, SceneErrorsNameFileLineAndKey) {
  const fs::path d = scratch_dir("stl_errors");
  write_stl((d / "ok.stl").string(), tilted_square(1, 0));
  std::ofstream(d / "bad.stl") << "garbage garbage garbage garbage garbage garbage garbage garbage garbage";
  std::ofstream(d / "empty.stl") << "solid e\nendsolid e\n";
  write_stl((d / "flat.stl").string(), {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}});
  const std::string base = std::string("[domain]\nmin = [-1, -1, 0]\nmax = [1, 1, 1]\n[time]\ndt = 1e-4\n") + kMaterials +
                           "[[particles]]\ncount = 1\nshape = { kind = \"sphere\", radius = 0.05 }\n"
                           "[[stages]]\nstop = { steps = 1 }\n[[walls]]\ntype = \"mesh\"\n";  // walls at line 18
  auto check = [&](const std::string& extra, const std::string& key, const std::string& what) {
    const std::string e = error_of(base + extra, d);
    EXPECT_NE(e.find("scene.toml:"), std::string::npos) << e;
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  check("file = \"nope.stl\"\n", "walls[0].file", "does not exist");
  check("file = \"bad.stl\"\n", "walls[0].file", "not an STL");
  check("file = \"empty.stl\"\n", "walls[0].file", "no triangles");
  check("file = \"flat.stl\"\n", "walls[0].file", "degenerate");
  check("file = \"ok.stl\"\nscael = 2\n", "walls[0].scael", "unknown key");
  check("file = \"ok.stl\"\nscale = -2\n", "walls[0].scale", "> 0");
  check("", "walls[0].file", "missing");
  // Rotation keys: three numbers each, checked before anything runs.
  check("file = \"ok.stl\"\nangular_velocity = [1, 2]\n", "walls[0].angular_velocity", "expected 3 numbers, got 2");
  check("file = \"ok.stl\"\nangular_velocity = 3\n", "walls[0].angular_velocity", "expected an array of numbers");
  check("file = \"ok.stl\"\ncentre = [0, 0, \"a\"]\n", "walls[0].centre", "expected a number");
  check("file = \"ok.stl\"\ncentre = [0, 0, 0, 1]\n", "walls[0].centre", "expected 3 numbers, got 4");
  check("file = \"ok.stl\"\nangular_velocty = [0, 0, 1]\n", "walls[0].angular_velocty", "unknown key");
  EXPECT_NE(error_of(base + "file = \"ok.stl\"\ncentre = [1, 2]\n", d).find("scene.toml:20"), std::string::npos);
  EXPECT_EQ(error_of(base + "file = \"ok.stl\"\nangular_velocity = [0, 0, 1]\ncentre = [0, 0, 0]\n", d), "");
  EXPECT_EQ(error_of(base + "file = \"ok.stl\"\nscale = 2\ntranslate = [0, 0, 0.1]\n", d), "");
  // The line of the key.
  EXPECT_NE(error_of(base + "file = \"bad.stl\"\n", d).find("scene.toml:19"), std::string::npos);
}

namespace {

// One grain on a tilted plane, either the plane wall or the same plane as two STL facets
// (the grain crosses their seam). Returns the world after `steps`.
Scene on_tilted_plane(bool mesh, const std::string& shape, const fs::path& dir, int steps, double x0, double y0) {
  const double tilt = 0.25;
  write_stl((dir / "plane.stl").string(), tilted_square(1, tilt));
  std::string wall = mesh ? "[[walls]]\ntype = \"mesh\"\nfile = \"plane.stl\"\n"
                          : "[[walls]]\ntype = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, " +
                                std::to_string(-std::sin(tilt)) + ", " + std::to_string(std::cos(tilt)) + "]\n";
  // The grain starts above (x0, y0) of the square and falls onto it; a sphere then rolls
  // down the slope (-y), across the seam x = y.
  const double c = std::cos(tilt), s = std::sin(tilt);
  const Vec3 start = Vec3(x0, y0 * c, y0 * s) + 0.07 * Vec3(0, -s, c);
  std::ostringstream o;
  o.precision(17);
  o << "[domain]\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n[time]\ndt = 1e-4\n" << kMaterials << wall
    << "[[particles]]\ncount = 1\nplacement = \"lattice\"\nlattice = [1, 1, 1]\norientation = \"identity\"\n"
    << "region = { min = [" << start.x() - 0.01 << ", " << start.y() - 0.01 << ", " << start.z() - 0.01 << "], max = ["
    << start.x() + 0.01 << ", " << start.y() + 0.01 << ", " << start.z() + 0.01 << "] }\n"
    << "shape = " << shape << "\n[[effects]]\ntype = \"gravity\"\n[[stages]]\nstop = { steps = " << steps << " }\n";
  Scene sc = load_scene_text(o.str(), "tilt.toml", dir.string());
  sc.sim.run();
  return sc;
}

void expect_same_motion(const std::string& shape, const std::string& name, double x0, double y0, bool rolls) {
  const fs::path d = scratch_dir(name);
  const Scene a = on_tilted_plane(false, shape, d, 4000, x0, y0), b = on_tilted_plane(true, shape, d, 4000, x0, y0);
  const World &wa = a.sim.world, &wb = b.sim.world;
  ASSERT_TRUE(wb.particles().x[0].allFinite());
  const double travelled = (wa.particles().x[0] - Vec3(x0, y0 * std::cos(0.25), y0 * std::sin(0.25))).norm();
  EXPECT_GT(travelled, 0.01) << name;
  // In the square's frame the seam is x = y: the sphere rolls across it.
  const double ysq = wa.particles().x[0].y() * std::cos(0.25) + wa.particles().x[0].z() * std::sin(0.25);
  if (rolls) {
    EXPECT_LT(ysq, x0 - 0.03) << name << ": did not cross the seam";
  }
  EXPECT_EQ(wb.mesh_contacts().dropped, 0);
  // Equal to the detector's tolerance (eps 1e-6 on the edge/vertex polish near the seam).
  EXPECT_LT((wa.particles().x[0] - wb.particles().x[0]).norm(), 1e-5 * 0.05) << name;
  EXPECT_LT((wa.particles().v[0] - wb.particles().v[0]).norm(), 1e-5 * (wa.particles().v[0].norm() + 1e-3)) << name;
  EXPECT_LT((wa.particles().q[0].coeffs() - wb.particles().q[0].coeffs()).norm(), 1e-5) << name;
  EXPECT_EQ(wa.stats.wall_contacts, wb.stats.wall_contacts) << name;
  EXPECT_NEAR(wa.wall(0).force.z(), wb.wall(0).force.z(), 1e-5 * std::abs(wa.wall(0).force.z())) << name;
}

}  // namespace

TEST(DemMeshWall, SphereOnATiltedStlPlaneMovesAsOnThePlaneWall) {
  expect_same_motion("{ kind = \"sphere\", radius = 0.05 }", "tilt_sphere", 0.25, 0.35, true);
}

TEST(DemMeshWall, PolySuperellipsoidOnATiltedStlPlaneMovesAsOnThePlaneWall) {
  expect_same_motion("{ kind = \"poly_superellipsoid\", e1 = 0.7, e2 = 1.2, lx = 0.1, ly = 0.08, lz = 0.06, ex = 0.4, ey = 0.6, ez = 0.5 }",
                     "tilt_poly", 0.3, 0.31, false);  // friction 0.4 > tan(tilt): it lands and stays, on the seam
}

namespace {

// A sphere of radius 0.05 at `centre` against the facets of `tris`; one force evaluation.
World touch(const std::vector<Tri>& tris, const Vec3& centre, const fs::path& dir) {
  write_stl((dir / "t.stl").string(), tris);
  std::ostringstream o;
  o.precision(17);
  o << "[domain]\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n[time]\ndt = 1e-4\n" << kMaterials
    << "[[walls]]\ntype = \"mesh\"\nfile = \"t.stl\"\n[[particles]]\ncount = 1\nplacement = \"lattice\"\n"
    << "lattice = [1, 1, 1]\nregion = { min = [-0.01, -0.01, 0.49], max = [0.01, 0.01, 0.51] }\n"  // off the facets: moved below
    << "shape = { kind = \"sphere\", radius = 0.05 }\n[[stages]]\nstop = { steps = 1 }\n";
  Scene sc = load_scene_text(o.str(), "touch.toml", dir.string());
  World w = std::move(sc.sim.world);
  w.particles().x[0] = centre;
  w.initialise();
  w.compute_forces(PhaseLists{});
  return w;
}

}  // namespace

TEST(DemMeshWall, EdgeVertexRidgeAndSeamContactsHaveTheRightNormal) {
  const fs::path d = scratch_dir("features");
  const double R = 0.05, depth = 0.002, kn = 2e4;
  const std::vector<Tri> one = {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}};
  // Beyond the open edge y = 0 (at x = 0.3), below-and-out at 45 degrees.
  {
    const Vec3 dir = Vec3(0, -1, 1).normalized();
    const World w = touch(one, Vec3(0.3, 0, 0) + (R - depth) * dir, d);
    ASSERT_EQ(w.stats.wall_contacts, 1);
    EXPECT_LT((w.particles().f[0].normalized() - dir).norm(), 1e-5) << w.particles().f[0].transpose();
    EXPECT_NEAR(w.particles().f[0].norm(), kn * depth, 1e-3 * kn * depth);
  }
  // Beyond the corner (0, 0), out along (-1, -1, 1).
  {
    const Vec3 dir = Vec3(-1, -1, 1).normalized();
    const World w = touch(one, (R - depth) * dir, d);
    ASSERT_EQ(w.stats.wall_contacts, 1);
    EXPECT_LT((w.particles().f[0].normalized() - dir).norm(), 1e-5) << w.particles().f[0].transpose();
    EXPECT_NEAR(w.particles().f[0].norm(), kn * depth, 1e-3 * kn * depth);
  }
  // A convex ridge (roof of slopes +-0.3 along x = 0): a sphere straight above it is
  // pushed straight up, once (both facets find the same edge contact).
  {
    const std::vector<Tri> roof = {{Vec3(0, -1, 0), Vec3(0, 1, 0), Vec3(-1, 1, -0.3)},
                                   {Vec3(0, -1, 0), Vec3(-1, 1, -0.3), Vec3(-1, -1, -0.3)},
                                   {Vec3(0, -1, 0), Vec3(1, 1, -0.3), Vec3(0, 1, 0)},
                                   {Vec3(0, -1, 0), Vec3(1, -1, -0.3), Vec3(1, 1, -0.3)}};
    const World w = touch(roof, Vec3(0, 0.1, R - depth), d);
    ASSERT_EQ(w.stats.wall_contacts, 1);
    EXPECT_LT((w.particles().f[0].normalized() - Vec3::UnitZ()).norm(), 1e-6) << w.particles().f[0].transpose();
    EXPECT_NEAR(w.particles().f[0].norm(), kn * depth, 1e-3 * kn * depth);
  }
  // A flat seam (two coplanar facets), the sphere barely over one of them: one contact along
  // the plane normal, no sideways ghost from the other facet's edge.
  {
    const std::vector<Tri> sq = tilted_square(1, 0);
    for (double off : {0.0, 0.001, -0.001, 0.03}) {
      const World w = touch(sq, Vec3(0.2 + off, 0.2, R - depth), d);
      ASSERT_EQ(w.stats.wall_contacts, 1) << off;
      EXPECT_LT((w.particles().f[0].normalized() - Vec3::UnitZ()).norm(), 1e-9) << off << " " << w.particles().f[0].transpose();
      EXPECT_NEAR(w.particles().f[0].norm(), kn * depth, 1e-6 * kn * depth) << off;
    }
  }
  // A concave corner (floor and a wall): two contacts, one from each.
  {
    const std::vector<Tri> corner = {{Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0)},
                                     {Vec3(-1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)},
                                     {Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(1, 1, 1)},
                                     {Vec3(1, -1, 0), Vec3(1, 1, 1), Vec3(1, -1, 1)}};
    const World w = touch(corner, Vec3(1 - R + depth, 0, R - depth), d);
    ASSERT_EQ(w.stats.wall_contacts, 2);
    EXPECT_NEAR(w.particles().f[0].x(), -kn * depth, 1e-3 * kn * depth);
    EXPECT_NEAR(w.particles().f[0].z(), kn * depth, 1e-3 * kn * depth);
  }
}

namespace {
std::string cylinder_scene() {
  // Rolling friction: without it grains roll on along the floor for ever (local damping
  // acts on the net force, which is zero for a body rolling freely).
  return std::string("[domain]\nmin = [-0.2, -0.2, 0]\nmax = [0.2, 0.2, 0.6]\n[time]\ndt = 1e-4\n") +
                           kMaterials + "rolling_friction = 0.1\n" +
                           "[[walls]]\ntype = \"mesh\"\nname = \"silo\"\nfile = \"cyl.stl\"\n"
                           "[[particles]]\nplacement = \"lattice\"\nlattice = [3, 3, 4]\n"
                           "region = { min = [-0.09, -0.09, 0.05], max = [0.09, 0.09, 0.35] }\n"
                           "shape = { kind = \"poly_superellipsoid\", e1 = [0.5, 1.5], e2 = [0.5, 1.5], lx = 0.05, "
                           "ly = [0.03, 0.05], lz = [0.03, 0.05], ex = [0.3, 0.7], ey = [0.3, 0.7], ez = [0.3, 0.7] }\n"
                           "[[particles]]\nplacement = \"lattice\"\nlattice = [2, 2, 2]\n"
                           "region = { min = [-0.06, -0.06, 0.36], max = [0.06, 0.06, 0.44] }\n"
                           "shape = { kind = \"sphere\", radius = 0.02 }\n"
                           "[[effects]]\ntype = \"gravity\"\n[[effects]]\ntype = \"local_damping\"\n"
                           // Settling ends with rearrangements whose timing is chaotic (any
                           // change in the contact numerics moves them): stop at rest, not
                           // at a fixed step that happened to follow the last one.
                           "[[stages]]\nstop = { steps = 30000, kinetic_energy_below = 1e-6 }\n";
}
}  // namespace

TEST(DemMeshWall, GrainsSettleInsideAnStlCylinder) {
  const fs::path d = scratch_dir("cylinder");
  const double r = 0.15, H = 0.4;
  write_stl((d / "cyl.stl").string(), cylinder(r, H, 24));
  const std::string text = cylinder_scene();
  Scene sc = load_scene_text(text, "cyl.toml", d.string());
  sc.sim.run();
  const World& w = sc.sim.world;
  ASSERT_EQ(w.particles().size(), 44u);
  for (std::size_t k = 0; k < w.particles().size(); ++k) {
    ASSERT_TRUE(w.particles().x[k].allFinite() && w.particles().v[k].allFinite()) << k;
    EXPECT_LT(std::hypot(w.particles().x[k].x(), w.particles().x[k].y()), r * std::cos(M_PI / 24)) << k;  // inside the 24-gon
    EXPECT_GT(w.particles().x[k].z(), 0) << k;
  }
  EXPECT_LT(w.kinetic_translational() + w.kinetic_rotational(), 1e-4);
  EXPECT_GT(w.wall(0).contacts, 0);
  EXPECT_EQ(w.mesh_contacts().dropped, 0);
  // Settled: the container carries the weight (gravity along -z).
  double weight = 0;
  for (std::size_t k = 0; k < w.particles().size(); ++k) weight += w.particles().mass[k] * 9.81;
  EXPECT_NEAR(-w.wall(0).force.z(), weight, 0.02 * weight);
}

TEST(DemMeshWall, CheckpointWithFacetContactsResumesBitIdentically) {
  const fs::path d = scratch_dir("cylinder_ckpt");
  write_stl((d / "cyl.stl").string(), cylinder(0.15, 0.4, 24));
  std::string text = cylinder_scene();
  const std::string settle = "steps = 30000, kinetic_energy_below = 1e-6";
  text.replace(text.find(settle), settle.size(), "steps = 2500");
  Scene straight = load_scene_text(text, "cyl.toml", d.string());
  straight.sim.run();
  Scene first = load_scene_text(text, "cyl.toml", d.string());
  // stopped once grains lie on the floor and the side
  grains::testdem::StopAt stop(first.sim, 1900);
  first.sim.run(&stop);
  ASSERT_GT(first.sim.world.wall(0).contacts, 0);
  save_checkpoint((d / "c.bin").string(), first.sim, first.hash);
  Scene second = load_scene_text(text, "cyl.toml", d.string());
  load_checkpoint((d / "c.bin").string(), second.sim, second.hash);
  second.sim.run();
  grains::testdem::expect_same_state(straight.sim.world, second.sim.world);
}

namespace {
// Grains in the cylinder (r 0.15, H 0.4) from regions that cross its facets: the random
// block's region pokes below the floor and out through the side at its corners (placement
// only rejects facet contact: these grains' bounding radius, >= lx / 2 = 0.03, is too large
// for a ball centred in the region to lie wholly outside the side), the
// lattice block's corner sites would touch the side.
std::string crossing_scene(const std::string& mesh_wall, int lattice_count) {
  return std::string("[domain]\nmin = [-0.2, -0.2, -0.1]\nmax = [0.2, 0.2, 0.6]\n[time]\ndt = 1e-4\n") + kMaterials +
         mesh_wall +
         "[[particles]]\ncount = 20\nregion = { min = [-0.15, -0.15, -0.04], max = [0.15, 0.15, 0.3] }\n"
         "shape = { kind = \"poly_superellipsoid\", e1 = [0.5, 1.5], e2 = [0.5, 1.5], lx = 0.06, "
         "ly = [0.03, 0.05], lz = [0.03, 0.05], ex = [0.3, 0.7], ey = [0.3, 0.7], ez = [0.3, 0.7] }\n"
         "[[particles]]\nplacement = \"lattice\"\nlattice = [3, 3, 1]\ncount = " +
         std::to_string(lattice_count) +
         "\nregion = { min = [-0.15, -0.15, 0.31], max = [0.15, 0.15, 0.39] }\n"
         "shape = { kind = \"sphere\", radius = 0.02 }\n"
         "[[stages]]\nstop = { steps = 1 }\n";
}
const char* kCylinderWall = "[[walls]]\ntype = \"mesh\"\nname = \"silo\"\nfile = \"cyl.stl\"\n";
}  // namespace

TEST(DemMeshWall, PlacementKeepsGrainsOffTheFacets) {
  const fs::path d = scratch_dir("cylinder_place");
  const auto tris = cylinder(0.15, 0.4, 24);
  write_stl((d / "cyl.stl").string(), tris);
  // Placed ignoring the mesh (the scene without it: the old placement), the same regions put
  // grains across the facets.
  FacetMesh m = FacetMesh::build(tris);
  m.build_grid(0.02);
  {
    const Scene blind = load_scene_text(crossing_scene("", 5), "cyl.toml", d.string());
    int across = 0;
    for (std::size_t k = 0; k < blind.sim.world.particles().size(); ++k)
      across += !m.ball_clear(blind.sim.world.particles().x[k], blind.sim.world.particles().radius[k]);
    EXPECT_GT(across, 3);
  }
  Scene sc = load_scene_text(crossing_scene(kCylinderWall, 5), "cyl.toml", d.string());
  World& w = sc.sim.world;
  ASSERT_EQ(w.particles().size(), 25u);
  for (std::size_t k = 0; k < w.particles().size(); ++k) {
    EXPECT_TRUE(m.ball_clear(w.particles().x[k], w.particles().radius[k])) << k;
    EXPECT_LT(std::hypot(w.particles().x[k].x(), w.particles().x[k].y()) + w.particles().radius[k], 0.15) << k;
    EXPECT_GT(w.particles().x[k].z() - w.particles().radius[k], 0) << k;
  }
  // Step 0: no grain touches a facet.
  w.compute_forces(PhaseLists{});
  EXPECT_EQ(w.stats.wall_contacts, 0);
  EXPECT_EQ(w.wall(0).contacts, 0);
  // The lattice skipped its 4 corner sites: a sixth grain does not fit, and the error says
  // which block, region and wall.
  const std::string e = error_of(crossing_scene(kCylinderWall, 6), d);
  EXPECT_NE(e.find("scene.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("particles[1].lattice"), std::string::npos) << e;
  EXPECT_NE(e.find("only 5 of 6"), std::string::npos) << e;
  EXPECT_NE(e.find("mesh wall 'silo'"), std::string::npos) << e;
  EXPECT_NE(e.find("region min = [-0.15, -0.15, 0.31]"), std::string::npos) << e;
  // Random placement in a region that lies across the side: too many grains for the part
  // inside, an error naming the block and the wall.
  std::string crowded = crossing_scene(kCylinderWall, 5);
  const std::string region = "min = [-0.15, -0.15, -0.04], max = [0.15, 0.15, 0.3]";
  crowded.replace(crowded.find(region), region.size(),
                  "min = [0.1, -0.05, 0.05], max = [0.2, 0.05, 0.15]");
  const std::string e2 = error_of(crowded, d);
  EXPECT_NE(e2.find("particles[0].placement"), std::string::npos) << e2;
  EXPECT_NE(e2.find("mesh wall 'silo'"), std::string::npos) << e2;
}
