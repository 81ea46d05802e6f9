// Writes small particle/contact/wall series and reads every file back with VTK's own XML
// readers (through read_vtk_xml) and the .pvd through VTK's XML parser: if these pass,
// ParaView opens the files and sees the same arrays.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "grains/demio/vtk_output.h"
#include "support/dem_scratch.h"

namespace fs = std::filesystem;
using namespace grains::dem;

namespace {

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::path(GRAINS_BINARY_DIR) / "test_output" / "demio" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

ParticleFrame make_particles(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), r(0.02, 0.1), e(0.4, 1.6);
  ParticleFrame f;
  for (std::size_t i = 0; i < n; ++i) {
    f.id.push_back(static_cast<std::int64_t>(100 + i));
    f.position.push_back({u(rng), u(rng), u(rng)});
    std::array<double, 4> q{u(rng), u(rng), u(rng), u(rng)};
    const double nq = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (double& c : q) c /= nq;
    f.quaternion.push_back(q);
    f.shape.push_back({r(rng), r(rng), r(rng), r(rng), r(rng), r(rng), e(rng), e(rng)});
    f.velocity.push_back({u(rng), u(rng), u(rng)});
    f.angular_velocity.push_back({u(rng), u(rng), u(rng)});
    f.force.push_back({u(rng), u(rng), u(rng)});
    f.coordination.push_back(static_cast<std::int32_t>(i % 9));
  }
  NamedScalars s{"pressure", {}};
  NamedVectors v{"displacement", {}};
  for (std::size_t i = 0; i < n; ++i) {
    s.values.push_back(0.5 * static_cast<double>(i));
    v.values.push_back({1.0 * static_cast<double>(i), 2.0, -3.0});
  }
  f.extra_scalars.push_back(s);
  f.extra_vectors.push_back(v);
  return f;
}

ContactFrame make_contacts(const ParticleFrame& p) {
  ContactFrame c;
  for (std::size_t i = 0; i + 1 < p.size(); i += 2) {
    c.ids.push_back({p.id[i], p.id[i + 1]});
    c.end_a.push_back(p.position[i]);
    c.end_b.push_back(p.position[i + 1]);
    Vec3d m{};
    for (int k = 0; k < 3; ++k) m[k] = 0.5 * (p.position[i][k] + p.position[i + 1][k]);
    c.contact_point.push_back(m);
    c.normal.push_back({0, 0, 1});
    c.force.push_back({0.1, 0.2, 3.0 + static_cast<double>(i)});
    c.normal_force.push_back(3.0 + static_cast<double>(i));
    c.overlap.push_back(1e-4 * static_cast<double>(i + 1));
  }
  return c;
}

WallFrame make_walls(double z) {
  WallFrame w;
  w.planes.push_back({0, {0, 0, z}, {0, 0, 1}, {1, 0, 0}, {0, 2, 0}, {0, 0, 5}});
  w.planes.push_back({1, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-2, 0, 0}});
  MeshWall m;
  m.id = 7;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  m.force = {0, 1, 0};
  w.meshes.push_back(m);
  return w;
}

void expect_values(const VtkArray* a, const std::vector<double>& want, double tol = 0) {
  ASSERT_NE(a, nullptr);
  ASSERT_EQ(a->values.size(), want.size()) << a->name;
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(a->values[i], want[i], tol) << a->name << "[" << i << "]";
}

template <std::size_t N>
std::vector<double> flat(const std::vector<std::array<double, N>>& v) {
  std::vector<double> out;
  for (const auto& t : v) out.insert(out.end(), t.begin(), t.end());
  return out;
}

}  // namespace

TEST(VtkOutput, ParticlesRoundTripThroughVtkReader) {
  for (bool compress : {true, false}) {
    const fs::path d = fresh_dir(compress ? "particles_z" : "particles_raw");
    const ParticleFrame f = make_particles(37, 1);
    write_particles_vtu(d / "p.vtu", f, {compress});
    const VtkDataset ds = read_vtk_xml(d / "p.vtu");
    ASSERT_EQ(ds.points.size(), 37u);
    for (std::size_t i = 0; i < 37; ++i)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(ds.points[i][k], f.position[i][k]);  // Float64: exact
    ASSERT_EQ(ds.cells.size(), 37u);
    EXPECT_EQ(ds.cell_types[5], 1);  // VTK_VERTEX
    std::set<std::string> names;
    for (const auto& a : ds.point_data) names.insert(a.name);
    EXPECT_EQ(names, (std::set<std::string>{"id", "quaternion", "shape", "bounding_radius", "shape_tensor",
                                            "velocity", "angular_velocity", "force", "coordination",
                                            "pressure", "displacement"}));
    std::vector<double> ids(f.id.begin(), f.id.end()), coord(f.coordination.begin(), f.coordination.end());
    expect_values(ds.point_array("id"), ids);
    EXPECT_EQ(ds.point_array("id")->components, 1);
    expect_values(ds.point_array("quaternion"), flat(f.quaternion));
    EXPECT_EQ(ds.point_array("quaternion")->component_names, (std::vector<std::string>{"w", "x", "y", "z"}));
    expect_values(ds.point_array("shape"), flat(f.shape));
    EXPECT_EQ(ds.point_array("shape")->components, 8);
    EXPECT_EQ(ds.point_array("shape")->component_names[6], "e1");
    expect_values(ds.point_array("velocity"), flat(f.velocity));
    expect_values(ds.point_array("angular_velocity"), flat(f.angular_velocity));
    expect_values(ds.point_array("force"), flat(f.force));
    expect_values(ds.point_array("coordination"), coord);
    expect_values(ds.point_array("pressure"), f.extra_scalars[0].values);
    expect_values(ds.point_array("displacement"), flat(f.extra_vectors[0].values));
    EXPECT_EQ(ds.point_array("position"), nullptr);
    EXPECT_EQ(ds.point_array("shape")->type, "double");
  }
}

TEST(VtkOutput, ShapeTensorHasTheMeanRadiiAsEigenvaluesAlongTheRotatedAxes) {
  ParticleFrame f;
  f.position = {{0, 0, 0}};
  const double h = std::sqrt(0.5);
  f.quaternion = {{h, 0, 0, h}};  // 90 degrees about z: shape x -> world y
  f.shape = {{0.3, 0.1, 0.05, 0.05, 0.02, 0.04, 1, 1}};
  const fs::path d = fresh_dir("tensor");
  write_particles_vtu(d / "p.vtu", f);
  const VtkDataset ds = read_vtk_xml(d / "p.vtu");
  // mean radii (0.2, 0.05, 0.03) on world axes (y, x, z)
  expect_values(ds.point_array("shape_tensor"), {0.05, 0, 0, 0, 0.2, 0, 0, 0, 0.03}, 1e-15);
  expect_values(ds.point_array("bounding_radius"), {0.3});
}

TEST(VtkOutput, OptionalArraysLeftEmptyAreNotWritten) {
  ParticleFrame f;
  f.position = {{1, 2, 3}, {4, 5, 6}};
  const fs::path d = fresh_dir("minimal");
  write_particles_vtu(d / "p.vtu", f);
  const VtkDataset ds = read_vtk_xml(d / "p.vtu");
  EXPECT_EQ(ds.points.size(), 2u);
  EXPECT_TRUE(ds.point_data.empty());
  // An empty frame is a valid (empty) file too: the first frames of an insertion run.
  write_particles_vtu(d / "empty.vtu", ParticleFrame{});
  EXPECT_EQ(read_vtk_xml(d / "empty.vtu").points.size(), 0u);
  write_contacts_vtp(d / "empty.vtp", ContactFrame{});
  EXPECT_EQ(read_vtk_xml(d / "empty.vtp").cells.size(), 0u);
}

TEST(VtkOutput, MalformedFramesThrowNamingTheArray) {
  const fs::path d = fresh_dir("bad");
  ParticleFrame f = make_particles(4, 2);
  f.velocity.pop_back();
  try {
    write_particles_vtu(d / "p.vtu", f);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("velocity"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "p.vtu"));
  f = make_particles(4, 2);
  f.extra_scalars.push_back({"force", {1, 2, 3, 4}});
  EXPECT_THROW(write_particles_vtu(d / "p.vtu", f), std::invalid_argument);
  ContactFrame c;
  c.end_a = {{0, 0, 0}};
  EXPECT_THROW(write_contacts_vtp(d / "c.vtp", c), std::invalid_argument);
  WallFrame w;
  w.meshes.push_back({1, {{0, 0, 0}}, {{0, 0, 1}}, {}});
  EXPECT_THROW(write_walls_vtp(d / "w.vtp", w), std::invalid_argument);
  // nothing half-written is left behind
  for (const auto& e : fs::directory_iterator(d)) ADD_FAILURE() << "left " << e.path();
}

TEST(VtkOutput, ContactsAreLinesWithCellAndPointData) {
  const fs::path d = fresh_dir("contacts");
  const ParticleFrame p = make_particles(10, 3);
  const ContactFrame c = make_contacts(p);
  write_contacts_vtp(d / "c.vtp", c);
  const VtkDataset ds = read_vtk_xml(d / "c.vtp");
  ASSERT_EQ(ds.points.size(), 10u);
  ASSERT_EQ(ds.cells.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(ds.cell_types[i], 3);  // VTK_LINE
    ASSERT_EQ(ds.cells[i].size(), 2u);
    EXPECT_EQ(ds.points[static_cast<std::size_t>(ds.cells[i][0])], c.end_a[i]);
    EXPECT_EQ(ds.points[static_cast<std::size_t>(ds.cells[i][1])], c.end_b[i]);
  }
  std::vector<double> ia, ib;
  for (const auto& ids : c.ids) {
    ia.push_back(static_cast<double>(ids[0]));
    ib.push_back(static_cast<double>(ids[1]));
  }
  expect_values(ds.cell_array("id_a"), ia);
  expect_values(ds.cell_array("id_b"), ib);
  expect_values(ds.cell_array("force"), flat(c.force));
  expect_values(ds.cell_array("normal"), flat(c.normal));
  expect_values(ds.cell_array("contact_point"), flat(c.contact_point));
  expect_values(ds.cell_array("normal_force"), c.normal_force);
  expect_values(ds.cell_array("overlap"), c.overlap);
  const VtkArray* pf = ds.point_array("normal_force");
  ASSERT_NE(pf, nullptr);
  ASSERT_EQ(pf->values.size(), 10u);
  EXPECT_EQ(pf->values[2], c.normal_force[1]);
  EXPECT_EQ(pf->values[3], c.normal_force[1]);
}

TEST(VtkOutput, WallsArePlanesAsQuadsAndMeshTriangles) {
  const fs::path d = fresh_dir("walls");
  const WallFrame w = make_walls(-0.5);
  write_walls_vtp(d / "w.vtp", w);
  const VtkDataset ds = read_vtk_xml(d / "w.vtp");
  ASSERT_EQ(ds.points.size(), 8u + 4u);
  ASSERT_EQ(ds.cells.size(), 2u + 4u);
  EXPECT_EQ(ds.cells[0].size(), 4u);
  EXPECT_EQ(ds.cells[2].size(), 3u);
  expect_values(ds.cell_array("wall_id"), {0, 1, 7, 7, 7, 7});
  expect_values(ds.cell_array("wall_kind"), {0, 0, 1, 1, 1, 1});
  expect_values(ds.cell_array("wall_force"), {0, 0, 5, -2, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0});
  // plane 0: centre (0,0,-0.5), half-extents 1 x 2: corners at x = +-1, y = +-2
  for (int k = 0; k < 4; ++k) {
    const Vec3d& x = ds.points[static_cast<std::size_t>(ds.cells[0][k])];
    EXPECT_EQ(std::abs(x[0]), 1.0);
    EXPECT_EQ(std::abs(x[1]), 2.0);
    EXPECT_EQ(x[2], -0.5);
  }
  // Each cell's winding agrees with the wall normal (outward for the tetrahedron).
  const VtkArray* n = ds.cell_array("normal");
  ASSERT_NE(n, nullptr);
  for (std::size_t c = 0; c < ds.cells.size(); ++c) {
    const Vec3d &a = ds.points[static_cast<std::size_t>(ds.cells[c][0])], &b = ds.points[static_cast<std::size_t>(ds.cells[c][1])],
                &e = ds.points[static_cast<std::size_t>(ds.cells[c][2])];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {e[0] - a[0], e[1] - a[1], e[2] - a[2]};
    const double cr[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    EXPECT_GT(cr[0] * n->values[3 * c] + cr[1] * n->values[3 * c + 1] + cr[2] * n->values[3 * c + 2], 0) << c;
  }
  // the tetrahedron's face normals point away from its centroid
  for (std::size_t c = 2; c < 6; ++c) {
    Vec3d m{};
    for (auto id : ds.cells[c])
      for (int k = 0; k < 3; ++k) m[k] += ds.points[static_cast<std::size_t>(id)][k] / 3;
    const double out = (m[0] - 0.25) * n->values[3 * c] + (m[1] - 0.25) * n->values[3 * c + 1] +
                       (m[2] - 0.25) * n->values[3 * c + 2];
    EXPECT_GT(out, 0) << c;
  }
}

TEST(VtkOutput, SurfacesLieOnTheShapeInItsPose) {
  ParticleFrame f;
  f.id = {5};
  f.position = {{1, 2, 3}};
  f.quaternion = {{1, 0, 0, 0}};
  f.shape = {{0.2, 0.1, 0.3, 0.15, 0.25, 0.05, 0.7, 1.3}};
  const fs::path d = fresh_dir("surfaces");
  write_surfaces_vtp(d / "s.vtp", f, 6);
  const VtkDataset ds = read_vtk_xml(d / "s.vtp");
  EXPECT_EQ(ds.points.size(), 2u + 5u * 12u);
  EXPECT_EQ(ds.cells.size(), 2u * 12u * 5u);
  double xmax = -1e9, xmin = 1e9, zmin = 1e9;
  for (const auto& p : ds.points) {
    xmax = std::max(xmax, p[0]);
    xmin = std::min(xmin, p[0]);
    zmin = std::min(zmin, p[2]);
  }
  EXPECT_NEAR(xmax, 1.2, 1e-12);
  EXPECT_NEAR(xmin, 0.9, 1e-12);
  EXPECT_NEAR(zmin, 2.95, 1e-12);
  ASSERT_NE(ds.point_array("normal"), nullptr);
  expect_values(ds.point_array("id"), std::vector<double>(ds.points.size(), 5.0));
}

TEST(VtkOutput, SeriesWritesFilesAndValidCollections) {
  const fs::path d = fresh_dir("series");
  VtkSeries s(d, "run_", VtkSeriesOptions{{}, 4, false});
  const double times[3] = {0.0, 0.1, 0.30000000000000004};
  for (int i = 0; i < 3; ++i) {
    const ParticleFrame p = make_particles(6 + static_cast<std::size_t>(i), 10u + static_cast<unsigned>(i));
    // walls move at frame 2 only: frames 0 and 1 share a walls file
    EXPECT_EQ(s.write(times[i], p, make_contacts(p), make_walls(i < 2 ? 0.0 : 0.1)), static_cast<std::size_t>(i));
  }
  EXPECT_EQ(s.index(), 3u);
  for (const char* kind : {"particles", "contacts", "walls", "surfaces"}) {
    const fs::path pvd = d / (std::string("run_") + kind + ".pvd");
    ASSERT_TRUE(fs::exists(pvd)) << pvd;
    const auto entries = read_pvd(pvd);
    ASSERT_EQ(entries.size(), 3u) << kind;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(entries[i].time, times[i]);  // bit-exact
      const VtkDataset ds = read_vtk_xml(d / entries[i].file);
      const std::string k = kind;
      const std::size_t n = 6u + static_cast<std::size_t>(i);
      if (k == "particles") {
        EXPECT_EQ(ds.points.size(), n);
      } else if (k == "contacts") {
        EXPECT_EQ(ds.cells.size(), n / 2);
      } else if (k == "walls") {
        EXPECT_EQ(ds.cells.size(), 6u);
      } else {
        EXPECT_EQ(ds.points.size(), n * (2u + 3u * 8u));
      }
    }
  }
  const auto walls = read_pvd(d / "run_walls.pvd");
  EXPECT_EQ(walls[0].file, "run_walls_000000.vtp");
  EXPECT_EQ(walls[1].file, "run_walls_000000.vtp");
  EXPECT_EQ(walls[2].file, "run_walls_000002.vtp");
  EXPECT_FALSE(fs::exists(d / "run_walls_000001.vtp"));
  EXPECT_EQ(read_pvd(d / "run_particles.pvd")[1].file, "run_particles_000001.vtu");
  // no temporaries left
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(VtkOutput, AppendingSeriesDropsFramesAfterTheResumeTime) {
  const fs::path d = fresh_dir("append");
  const ParticleFrame p = make_particles(4, 5);
  {
    VtkSeries s(d);
    for (int i = 0; i < 4; ++i) s.write(0.1 * i, p, make_contacts(p), make_walls(0));
  }
  VtkSeries s(d, "", VtkSeriesOptions{{}, 0, true});
  EXPECT_EQ(s.index(), 4u);
  s.write(0.2, p, make_contacts(p), make_walls(0));  // resumed from a checkpoint at t = 0.2
  const auto e = read_pvd(d / "particles.pvd");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].time, 0.0);
  EXPECT_EQ(e[1].time, 0.1);
  EXPECT_EQ(e[2].time, 0.2);
  // Numbered as an uninterrupted run numbers it: the frame at 0.2 is frame 2 again, and its
  // walls (unchanged) point at the kept walls file, as the uninterrupted run's do.
  EXPECT_EQ(e[2].file, "particles_000002.vtu");
  const fs::path ref = fresh_dir("append_straight");
  {
    VtkSeries s(ref);
    for (int i = 0; i < 3; ++i) s.write(0.1 * i, p, make_contacts(p), make_walls(0));
  }
  for (const char* kind : {"particles.pvd", "contacts.pvd", "walls.pvd"}) EXPECT_EQ(grains::testdem::slurp(d / kind), grains::testdem::slurp(ref / kind)) << kind;
  EXPECT_EQ(read_pvd(d / "walls.pvd")[2].file, "walls_000000.vtp");
  for (const auto& f : fs::directory_iterator(d)) EXPECT_NE(f.path().extension(), ".probe") << f.path();
}

TEST(VtkOutput, ReadPvdRejectsBrokenFiles) {
  const fs::path d = fresh_dir("badpvd");
  EXPECT_THROW(read_pvd(d / "missing.pvd"), std::runtime_error);
  std::ofstream(d / "a.pvd") << "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"x\" file=\"a.vtu\"/>"
                                "</Collection></VTKFile>";
  EXPECT_THROW(read_pvd(d / "a.pvd"), std::runtime_error);
  std::ofstream(d / "b.pvd") << "<VTKFile type=\"UnstructuredGrid\"></VTKFile>";
  EXPECT_THROW(read_pvd(d / "b.pvd"), std::runtime_error);
  std::ofstream(d / "c.vtu") << "not xml";
  EXPECT_THROW(read_vtk_xml(d / "c.vtu"), std::runtime_error);
}
