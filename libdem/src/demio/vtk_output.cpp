// VTK XML writers and readers behind grains/demio/vtk_output.h. The only translation unit of
// libdem (with vtk_read.cpp) that includes VTK headers.
#include "grains/demio/vtk_output.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "grains/shape/poly_superellipsoid.h"
#include "grains/shape/output_file.h"

namespace grains::dem {

namespace fs = std::filesystem;

void ParticleFrame::clear() {
  id.clear();
  position.clear();
  quaternion.clear();
  shape.clear();
  velocity.clear();
  angular_velocity.clear();
  force.clear();
  coordination.clear();
  extra_scalars.clear();
  extra_vectors.clear();
}

void ContactFrame::clear() {
  ids.clear();
  end_a.clear();
  end_b.clear();
  contact_point.clear();
  normal.clear();
  force.clear();
  normal_force.clear();
  overlap.clear();
  extra_scalars.clear();
  extra_vectors.clear();
}

void WallFrame::clear() {
  planes.clear();
  meshes.clear();
}

namespace {

// Checks that an optional per-item array is empty or has one entry per item.
template <class V>
void check_size(const char* frame, const std::string& name, const V& v, std::size_t n) {
  if (!v.empty() && v.size() != n) {
    std::ostringstream os;
    os << frame << "::" << name << " has " << v.size() << " entries, expected 0 or " << n
       << " (one per item)";
    throw std::invalid_argument(os.str());
  }
}

// Checks extra arrays: sizes, non-empty unique names, no clash with built-in names.
void check_extras(const char* frame, const std::vector<NamedScalars>& s,
                  const std::vector<NamedVectors>& v, std::size_t n,
                  std::set<std::string> taken) {
  auto claim = [&](const std::string& name) {
    if (name.empty()) throw std::invalid_argument(std::string(frame) + ": extra array with an empty name");
    if (!taken.insert(name).second)
      throw std::invalid_argument(std::string(frame) + ": array name '" + name +
                                  "' is used twice (or clashes with a built-in array)");
  };
  auto sized = [&](const std::string& name, std::size_t size) {
    if (size != n) {
      std::ostringstream os;
      os << frame << ": extra array '" << name << "' has " << size << " entries, expected " << n;
      throw std::invalid_argument(os.str());
    }
  };
  for (const auto& a : s) {
    claim(a.name);
    sized(a.name, a.values.size());
  }
  for (const auto& a : v) {
    claim(a.name);
    sized(a.name, a.values.size());
  }
}

vtkNew<vtkDoubleArray> doubles(const std::string& name, int comps, std::size_t n) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name.c_str());
  a->SetNumberOfComponents(comps);
  a->SetNumberOfTuples(static_cast<vtkIdType>(n));
  return a;
}

template <std::size_t N>
vtkNew<vtkDoubleArray> tuple_array(const std::string& name, const std::vector<std::array<double, N>>& v) {
  auto a = doubles(name, static_cast<int>(N), v.size());
  double* p = a->GetPointer(0);
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t c = 0; c < N; ++c) p[i * N + c] = v[i][c];
  return a;
}

vtkNew<vtkDoubleArray> scalar_array(const std::string& name, const std::vector<double>& v) {
  auto a = doubles(name, 1, v.size());
  std::copy(v.begin(), v.end(), a->GetPointer(0));
  return a;
}

void name_components(vtkDataArray* a, std::initializer_list<const char*> names) {
  int c = 0;
  for (const char* n : names) a->SetComponentName(c++, n);
}

vtkNew<vtkPoints> make_points(std::size_t n) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(n));
  return pts;
}

// Row-major rotation matrix of a quaternion [w, x, y, z]; normalised here so that slightly
// drifted quaternions from the integrator still give a rotation.
std::array<double, 9> rotation(const std::array<double, 4>& q) {
  double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0)) n = 1;
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

template <class Writer>
void configure(Writer* w, const VtkWriteOptions& o) {
  w->SetDataModeToAppended();
  w->EncodeAppendedDataOff();  // raw binary: smaller and faster than base64
  w->SetHeaderTypeToUInt64();  // no 4 GiB limit per array
  if (o.compress)
    w->SetCompressorTypeToZLib();
  else
    w->SetCompressorTypeToNone();
}

template <class Writer, class Data>
void write_atomically(const fs::path& path, Data* data, const VtkWriteOptions& o) {
  AtomicFile tmp(path.string());
  vtkNew<Writer> w;
  configure(w.Get(), o);
  w->SetInputData(data);
  w->SetFileName(tmp.temp().c_str());
  if (w->Write() != 1) throw std::runtime_error("cannot write VTK file " + path.string());
  tmp.commit();
}

void add_extras(vtkFieldData* fd, const std::vector<NamedScalars>& s, const std::vector<NamedVectors>& v) {
  for (const auto& a : s) fd->AddArray(scalar_array(a.name, a.values));
  for (const auto& a : v) fd->AddArray(tuple_array(a.name, a.values));
}

}  // namespace

void write_particles_vtu(const fs::path& path, const ParticleFrame& f, const VtkWriteOptions& o) {
  const std::size_t n = f.size();
  check_size("ParticleFrame", "id", f.id, n);
  check_size("ParticleFrame", "quaternion", f.quaternion, n);
  check_size("ParticleFrame", "shape", f.shape, n);
  check_size("ParticleFrame", "velocity", f.velocity, n);
  check_size("ParticleFrame", "angular_velocity", f.angular_velocity, n);
  check_size("ParticleFrame", "force", f.force, n);
  check_size("ParticleFrame", "coordination", f.coordination, n);
  check_extras("ParticleFrame", f.extra_scalars, f.extra_vectors, n,
               {"id", "quaternion", "shape", "velocity", "angular_velocity", "force", "coordination",
                "bounding_radius", "shape_tensor"});

  vtkNew<vtkUnstructuredGrid> grid;
  auto pts = make_points(n);
  for (std::size_t i = 0; i < n; ++i) pts->SetPoint(static_cast<vtkIdType>(i), f.position[i].data());
  grid->SetPoints(pts);
  // One vertex cell per particle: without cells some ParaView filters and representations
  // (e.g. Surface, Extract Selection) show nothing.
  vtkNew<vtkCellArray> verts;
  verts->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const vtkIdType id = static_cast<vtkIdType>(i);
    verts->InsertNextCell(1, &id);
  }
  grid->SetCells(VTK_VERTEX, verts);

  vtkPointData* pd = grid->GetPointData();
  if (!f.id.empty()) {
    vtkNew<vtkTypeInt64Array> a;
    a->SetName("id");
    a->SetNumberOfTuples(static_cast<vtkIdType>(n));
    std::copy(f.id.begin(), f.id.end(), a->GetPointer(0));
    pd->AddArray(a);
  }
  if (!f.quaternion.empty()) {
    auto a = tuple_array("quaternion", f.quaternion);
    name_components(a, {"w", "x", "y", "z"});
    pd->AddArray(a);
  }
  if (!f.shape.empty()) {
    auto a = tuple_array("shape", f.shape);
    name_components(a, {"rx+", "rx-", "ry+", "ry-", "rz+", "rz-", "e1", "e2"});
    pd->AddArray(a);
    // Derived, for glyphing without a programmable filter: a sphere glyph scaled by
    // 2*bounding_radius encloses the grain; a Tensor Glyph (sphere source, eigenvalues
    // extracted) of shape_tensor draws the grain's mean-radius ellipsoid in its pose.
    auto br = doubles("bounding_radius", 1, n);
    for (std::size_t i = 0; i < n; ++i)
      br->SetValue(static_cast<vtkIdType>(i), *std::max_element(f.shape[i].begin(), f.shape[i].begin() + 6));
    pd->AddArray(br);
    if (!f.quaternion.empty()) {
      auto t = doubles("shape_tensor", 9, n);
      double* p = t->GetPointer(0);
      for (std::size_t i = 0; i < n; ++i) {
        const auto R = rotation(f.quaternion[i]);
        const auto& s = f.shape[i];
        const double a[3] = {0.5 * (s[0] + s[1]), 0.5 * (s[2] + s[3]), 0.5 * (s[4] + s[5])};
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            double v = 0;
            for (int k = 0; k < 3; ++k) v += R[r * 3 + k] * a[k] * R[c * 3 + k];
            p[i * 9 + r * 3 + c] = v;
          }
      }
      pd->AddArray(t);
    }
  }
  if (!f.velocity.empty()) pd->AddArray(tuple_array("velocity", f.velocity));
  if (!f.angular_velocity.empty()) pd->AddArray(tuple_array("angular_velocity", f.angular_velocity));
  if (!f.force.empty()) pd->AddArray(tuple_array("force", f.force));
  if (!f.coordination.empty()) {
    vtkNew<vtkIntArray> a;
    a->SetName("coordination");
    a->SetNumberOfTuples(static_cast<vtkIdType>(n));
    std::copy(f.coordination.begin(), f.coordination.end(), a->GetPointer(0));
    pd->AddArray(a);
  }
  add_extras(pd, f.extra_scalars, f.extra_vectors);
  write_atomically<vtkXMLUnstructuredGridWriter>(path, grid.Get(), o);
}

void write_contacts_vtp(const fs::path& path, const ContactFrame& f, const VtkWriteOptions& o) {
  const std::size_t n = f.size();
  if (f.end_b.size() != n) {
    std::ostringstream os;
    os << "ContactFrame::end_b has " << f.end_b.size() << " entries, end_a has " << n;
    throw std::invalid_argument(os.str());
  }
  check_size("ContactFrame", "ids", f.ids, n);
  check_size("ContactFrame", "contact_point", f.contact_point, n);
  check_size("ContactFrame", "normal", f.normal, n);
  check_size("ContactFrame", "force", f.force, n);
  check_size("ContactFrame", "normal_force", f.normal_force, n);
  check_size("ContactFrame", "overlap", f.overlap, n);
  check_extras("ContactFrame", f.extra_scalars, f.extra_vectors, n,
               {"id_a", "id_b", "contact_point", "normal", "force", "normal_force", "overlap"});

  vtkNew<vtkPolyData> poly;
  auto pts = make_points(2 * n);
  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(2 * n));
  for (std::size_t i = 0; i < n; ++i) {
    const vtkIdType ids[2] = {static_cast<vtkIdType>(2 * i), static_cast<vtkIdType>(2 * i + 1)};
    pts->SetPoint(ids[0], f.end_a[i].data());
    pts->SetPoint(ids[1], f.end_b[i].data());
    lines->InsertNextCell(2, ids);
  }
  poly->SetPoints(pts);
  poly->SetLines(lines);

  vtkCellData* cd = poly->GetCellData();
  if (!f.ids.empty()) {
    for (int k = 0; k < 2; ++k) {
      vtkNew<vtkTypeInt64Array> a;
      a->SetName(k == 0 ? "id_a" : "id_b");
      a->SetNumberOfTuples(static_cast<vtkIdType>(n));
      for (std::size_t i = 0; i < n; ++i) a->SetValue(static_cast<vtkIdType>(i), f.ids[i][k]);
      cd->AddArray(a);
    }
  }
  if (!f.contact_point.empty()) cd->AddArray(tuple_array("contact_point", f.contact_point));
  if (!f.normal.empty()) cd->AddArray(tuple_array("normal", f.normal));
  if (!f.force.empty()) cd->AddArray(tuple_array("force", f.force));
  if (!f.normal_force.empty()) {
    cd->AddArray(scalar_array("normal_force", f.normal_force));
    // Also as point data (both ends of a line carry their contact's value): ParaView's Tube
    // filter varies the radius only by point scalars, which makes force chains directly.
    auto a = doubles("normal_force", 1, 2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      a->SetValue(static_cast<vtkIdType>(2 * i), f.normal_force[i]);
      a->SetValue(static_cast<vtkIdType>(2 * i + 1), f.normal_force[i]);
    }
    poly->GetPointData()->AddArray(a);
  }
  if (!f.overlap.empty()) cd->AddArray(scalar_array("overlap", f.overlap));
  add_extras(cd, f.extra_scalars, f.extra_vectors);
  write_atomically<vtkXMLPolyDataWriter>(path, poly.Get(), o);
}

void write_walls_vtp(const fs::path& path, const WallFrame& f, const VtkWriteOptions& o) {
  std::size_t npts = 4 * f.planes.size(), ncells = f.planes.size(), nconn = 4 * f.planes.size();
  for (const auto& m : f.meshes) {
    npts += m.vertices.size();
    ncells += m.triangles.size();
    nconn += 3 * m.triangles.size();
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        if (m.triangles[t][k] < 0 || static_cast<std::size_t>(m.triangles[t][k]) >= m.vertices.size()) {
          std::ostringstream os;
          os << "MeshWall " << m.id << ": triangle " << t << " uses vertex " << m.triangles[t][k]
             << ", the mesh has " << m.vertices.size();
          throw std::invalid_argument(os.str());
        }
  }
  vtkNew<vtkPolyData> poly;
  auto pts = make_points(npts);
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(static_cast<vtkIdType>(ncells), static_cast<vtkIdType>(nconn));
  vtkNew<vtkTypeInt64Array> wid;
  wid->SetName("wall_id");
  vtkNew<vtkIntArray> kind;
  kind->SetName("wall_kind");  // 0 plane, 1 mesh
  auto normal = doubles("normal", 3, 0);
  auto force = doubles("wall_force", 3, 0);
  vtkIdType p = 0;
  for (const auto& w : f.planes) {
    const double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    // Order the corners counter-clockwise seen from the normal side, so the quad's own
    // normal (ParaView lighting, Generate Surface Normals) agrees with the wall's.
    const double cu[3] = {w.half_u[1] * w.half_v[2] - w.half_u[2] * w.half_v[1],
                          w.half_u[2] * w.half_v[0] - w.half_u[0] * w.half_v[2],
                          w.half_u[0] * w.half_v[1] - w.half_u[1] * w.half_v[0]};
    const bool flip = cu[0] * w.normal[0] + cu[1] * w.normal[1] + cu[2] * w.normal[2] < 0;
    vtkIdType ids[4];
    for (int k = 0; k < 4; ++k) {
      const double a = s[k][0], b = flip ? -s[k][1] : s[k][1];
      const double x[3] = {w.centre[0] + a * w.half_u[0] + b * w.half_v[0],
                           w.centre[1] + a * w.half_u[1] + b * w.half_v[1],
                           w.centre[2] + a * w.half_u[2] + b * w.half_v[2]};
      pts->SetPoint(p, x);
      ids[k] = p++;
    }
    polys->InsertNextCell(4, ids);
    wid->InsertNextValue(w.id);
    kind->InsertNextValue(0);
    normal->InsertNextTuple(w.normal.data());
    force->InsertNextTuple(w.force.data());
  }
  for (const auto& m : f.meshes) {
    const vtkIdType base = p;
    for (const auto& v : m.vertices) pts->SetPoint(p++, v.data());
    for (const auto& t : m.triangles) {
      const vtkIdType ids[3] = {base + t[0], base + t[1], base + t[2]};
      polys->InsertNextCell(3, ids);
      double nrm[3] = {0, 0, 0};
      const auto &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
      const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      nrm[0] = u[1] * v[2] - u[2] * v[1];
      nrm[1] = u[2] * v[0] - u[0] * v[2];
      nrm[2] = u[0] * v[1] - u[1] * v[0];
      const double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
      if (len > 0)
        for (double& x : nrm) x /= len;
      wid->InsertNextValue(m.id);
      kind->InsertNextValue(1);
      normal->InsertNextTuple(nrm);
      force->InsertNextTuple(m.force.data());
    }
  }
  poly->SetPoints(pts);
  poly->SetPolys(polys);
  poly->GetCellData()->AddArray(wid);
  poly->GetCellData()->AddArray(kind);
  poly->GetCellData()->AddArray(normal);
  poly->GetCellData()->AddArray(force);
  write_atomically<vtkXMLPolyDataWriter>(path, poly.Get(), o);
}

void write_surfaces_vtp(const fs::path& path, const ParticleFrame& f, int resolution,
                        const VtkWriteOptions& o) {
  const std::size_t n = f.size();
  if (resolution < 2) throw std::invalid_argument("write_surfaces_vtp: resolution must be >= 2");
  if (f.quaternion.size() != n || f.shape.size() != n)
    throw std::invalid_argument("write_surfaces_vtp: needs quaternion and shape for every particle");
  check_size("ParticleFrame", "id", f.id, n);
  // A latitude-longitude grid: nphi bands between the poles, ntheta meridians; the poles
  // are single vertices so no degenerate triangles are written.
  const int nphi = resolution, ntheta = 2 * resolution;
  const std::size_t per_v = 2 + static_cast<std::size_t>((nphi - 1) * ntheta);
  const std::size_t per_t = static_cast<std::size_t>(2 * ntheta * (nphi - 1));
  vtkNew<vtkPolyData> poly;
  auto pts = make_points(n * per_v);
  auto nrm = doubles("normal", 3, n * per_v);
  vtkNew<vtkTypeInt64Array> ids;
  ids->SetName("id");
  ids->SetNumberOfTuples(static_cast<vtkIdType>(n * per_v));
  vtkNew<vtkCellArray> tris;
  tris->AllocateExact(static_cast<vtkIdType>(n * per_t), static_cast<vtkIdType>(3 * n * per_t));
  for (std::size_t i = 0; i < n; ++i) {
    const PolySuperellipsoid s = PolySuperellipsoid::from_params(f.shape[i]);
    const auto R = rotation(f.quaternion[i]);
    const vtkIdType base = static_cast<vtkIdType>(i * per_v);
    vtkIdType p = base;
    auto put = [&](const Vec3& x) {
      const Vec3 g = s.normal(x);
      double w[3], wn[3];
      for (int r = 0; r < 3; ++r) {
        w[r] = f.position[i][r] + R[r * 3] * x[0] + R[r * 3 + 1] * x[1] + R[r * 3 + 2] * x[2];
        wn[r] = R[r * 3] * g[0] + R[r * 3 + 1] * g[1] + R[r * 3 + 2] * g[2];
      }
      pts->SetPoint(p, w);
      nrm->SetTuple(p, wn);
      ids->SetValue(p, f.id.empty() ? static_cast<std::int64_t>(i) : f.id[i]);
      ++p;
    };
    put(s.surface_point(0, -std::numbers::pi / 2));
    for (int a = 1; a < nphi; ++a) {
      const double phi = -std::numbers::pi / 2 + std::numbers::pi * a / nphi;
      for (int b = 0; b < ntheta; ++b) put(s.surface_point(2 * std::numbers::pi * b / ntheta, phi));
    }
    put(s.surface_point(0, std::numbers::pi / 2));
    const vtkIdType south = base, north = base + static_cast<vtkIdType>(per_v) - 1;
    auto ring = [&](int a, int b) { return base + 1 + static_cast<vtkIdType>((a - 1) * ntheta + (b % ntheta)); };
    for (int b = 0; b < ntheta; ++b) {
      const vtkIdType t0[3] = {south, ring(1, b + 1), ring(1, b)};
      tris->InsertNextCell(3, t0);
      const vtkIdType t1[3] = {north, ring(nphi - 1, b), ring(nphi - 1, b + 1)};
      tris->InsertNextCell(3, t1);
    }
    for (int a = 1; a < nphi - 1; ++a)
      for (int b = 0; b < ntheta; ++b) {
        const vtkIdType q0[3] = {ring(a, b), ring(a, b + 1), ring(a + 1, b + 1)};
        const vtkIdType q1[3] = {ring(a, b), ring(a + 1, b + 1), ring(a + 1, b)};
        tris->InsertNextCell(3, q0);
        tris->InsertNextCell(3, q1);
      }
  }
  poly->SetPoints(pts);
  poly->SetPolys(tris);
  poly->GetPointData()->AddArray(ids);
  poly->GetPointData()->SetNormals(nrm);
  write_atomically<vtkXMLPolyDataWriter>(path, poly.Get(), o);
}

}  // namespace grains::dem
