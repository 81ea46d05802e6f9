// grains.PolySuperellipsoid: the shape value type with its closed-form mass properties,
// exact bounds, surface area, support map, inside-outside function, surface samples and
// meshes, all vectorised over NumPy arrays (the loops run in C++ without the GIL).
#include <cmath>
#include <cstring>

#include "common.h"
#include "grains/fit/sample.h"
#include "grains/shape/bounds.h"
#include "grains/shape/mass_properties.h"
#include "grains/shape/mesh.h"
#include "grains/shape/surface.h"
#include "grains/shape/validate.h"

namespace grains::py_bind {
namespace {

// The CLI's two checks: the constructor's (positive, exponents in (0, 2)), then the supported
// range of docs/shape.md (validate.h), so that a shape Python accepts is one grains can
// compute every property of.
PolySuperellipsoid checked(const PolySuperellipsoid& s) {
  try {
    validate::shape_params(s.radii(), s.e1(), s.e2(), "");
  } catch (const InputError& e) {
    throw ShapeError(e.what());
  }
  return s;
}

PolySuperellipsoid make_shape(const DArray& radii, double e1, double e2) {
  if (radii.ndim() != 1 || radii.size() != 6)
    throw py::value_error("radii must hold 6 numbers (rx+, rx-, ry+, ry-, rz+, rz-), got shape " + shape_text(radii));
  std::array<double, 6> r;
  std::copy(radii.data(), radii.data() + 6, r.begin());
  return checked(PolySuperellipsoid(r, e1, e2));  // ShapeError names the bad parameter
}

void check_density(double density) {
  if (!std::isfinite(density) || !(density > 0))
    throw py::value_error("density " + std::to_string(density) + " must be finite and > 0");
}

py::dict mass_dict(const PolySuperellipsoid& s, double density) {
  check_density(density);
  const MassProperties mp = mass_properties(s, density);
  py::dict d;
  d["volume"] = mp.volume;
  d["mass"] = mp.mass;
  d["mass_centre"] = to_array(mp.mass_centre);
  d["inertia"] = to_array(mp.inertia);
  d["principal_moments"] = to_array(mp.principal_moments);
  d["principal_axes"] = to_array(mp.principal_axes);
  return d;
}

// Applies f to each row of an (N, 3) (or (3,)) array without the GIL; f(Vec3) -> T.
template <class T, class F>
py::array_t<T> map_rows_scalar(const DArray& in, const std::string& what, F f) {
  const std::size_t n = rows_of(in, 3, what);
  const bool single = in.ndim() == 1;
  py::array_t<T> out(single ? std::vector<py::ssize_t>{} : std::vector<py::ssize_t>{static_cast<py::ssize_t>(n)});
  T* o = out.mutable_data();
  const auto rows = as_vec3(in, n);
  {
    py::gil_scoped_release release;
    for (std::size_t k = 0; k < n; ++k) o[k] = f(rows[k]);
  }
  return out;
}

template <class F>
DArray map_rows_vec(const DArray& in, const std::string& what, F f) {
  const std::size_t n = rows_of(in, 3, what);
  DArray out = new_rows(n, 3, in.ndim() == 1);
  Vec3* o = vec3_data(out);
  const auto rows = as_vec3(in, n);
  {
    py::gil_scoped_release release;
    for (std::size_t k = 0; k < n; ++k) o[k] = f(rows[k]);
  }
  return out;
}

}  // namespace

void bind_shape(py::module_& m) {
  py::class_<PolySuperellipsoid> c(m, "PolySuperellipsoid", R"doc(
A poly-superellipsoid: eight superellipsoid octants sharing the exponents e1, e2.

PolySuperellipsoid(radii, e1, e2): radii are the six semi-axes in the CLI's order
(rx+, rx-, ry+, ry-, rz+, rz-), all finite and > 0; 0 < e1, e2 < 2. Raises
grains.ShapeError (a grains.Error, a ValueError) with the CLI's message otherwise.

Frame: the shape frame has its origin at the geometric centre (where the octants meet);
a point's octant is chosen by the signs of its components (>= 0 takes the + radius).
Immutable value type; equal shapes compare equal; picklable.
)doc");
  c.def(py::init(&make_shape), py::arg("radii"), py::arg("e1"), py::arg("e2"))
      .def_static("parse", [](const std::string& text) { return checked(PolySuperellipsoid::parse(text)); }, py::arg("text"),
                  "From the CLI's text \"rx+,rx-,ry+,ry-,rz+,rz-,e1,e2\" (commas or spaces).")
      .def_static(
          "from_params",
          [](const DArray& p) {
            if (p.size() != 8) throw py::value_error("params must hold 8 numbers, got shape " + shape_text(p));
            std::array<double, 8> a;
            std::copy(p.data(), p.data() + 8, a.begin());
            return checked(PolySuperellipsoid::from_params(a));
          },
          py::arg("params"), "From the 8 parameters [rx+, rx-, ry+, ry-, rz+, rz-, e1, e2].")
      .def_static("sphere", &PolySuperellipsoid::sphere, py::arg("radius"))
      .def_static("ellipsoid", &PolySuperellipsoid::ellipsoid, py::arg("rx"), py::arg("ry"), py::arg("rz"))
      .def_static("superellipsoid", &PolySuperellipsoid::superellipsoid, py::arg("rx"), py::arg("ry"), py::arg("rz"),
                  py::arg("e1"), py::arg("e2"))
      .def_property_readonly(
          "radii",
          [](const PolySuperellipsoid& s) {
            DArray a(6);
            std::copy(s.radii().begin(), s.radii().end(), a.mutable_data());
            return a;
          },
          "The six semi-axes (rx+, rx-, ry+, ry-, rz+, rz-), a new array.")
      .def_property_readonly("e1", &PolySuperellipsoid::e1)
      .def_property_readonly("e2", &PolySuperellipsoid::e2)
      .def_property_readonly(
          "params",
          [](const PolySuperellipsoid& s) {
            const auto p = s.params();
            DArray a(8);
            std::copy(p.begin(), p.end(), a.mutable_data());
            return a;
          },
          "[rx+, rx-, ry+, ry-, rz+, rz-, e1, e2] (what `grains props` prints as \"shape\").")
      .def_property_readonly(
          "kind", [](const PolySuperellipsoid& s) { return std::string(to_string(s.kind())); },
          "The most special case the shape is: sphere, ellipsoid, poly-ellipsoid, superellipsoid or "
          "poly-superellipsoid (the CLI's \"kind\").")
      .def_property_readonly("max_radius", &PolySuperellipsoid::max_radius)
      .def_property_readonly("mean_radius", &PolySuperellipsoid::mean_radius)
      .def("mass_properties", &mass_dict, py::arg("density") = 1.0, R"doc(
Exact mass properties (closed form, full inertia tensor) with density `density` (> 0):
a dict with volume, mass, mass_centre (3,) (shape frame, geometric-centre origin),
inertia (3, 3) (about the mass centre, shape axes), principal_moments (3,) (ascending)
and principal_axes (3, 3) (columns, right-handed). The same numbers `grains props` prints.
)doc")
      .def_property_readonly(
          "bounding_radius",
          [](const PolySuperellipsoid& s) { return bounding_radius(s, mass_properties(s).mass_centre); },
          "Bounding radius about the mass centre: a rigorous upper bound, within 1e-7 of the true one "
          "(`grains props`'s bounding_radius).")
      .def_property_readonly(
          "surface_area", [](const PolySuperellipsoid& s) {
            py::gil_scoped_release release;
            return surface_area_estimate(s).area;
          },
          "Surface area by tanh-sinh quadrature (~1e-10 relative; `grains props`'s surface_area).")
      .def("props", [](const PolySuperellipsoid& s, double density) {
            py::dict d = mass_dict(s, density);
            SurfaceArea area;
            double radius;
            Aabb box;
            const Vec3 centre = mass_properties(s).mass_centre;
            {
              py::gil_scoped_release release;
              area = surface_area_estimate(s);
              radius = bounding_radius(s, centre);
              box = aabb(s, Mat3::Identity(), centre);
            }
            d["shape"] = s.params();
            d["kind"] = to_string(s.kind());
            d["density"] = density;
            d["bounding_radius"] = radius;
            d["surface_area"] = area.area;
            d["surface_area_error"] = area.error_estimate;
            py::dict b;
            b["min"] = to_array(box.min);
            b["max"] = to_array(box.max);
            d["aabb"] = b;
            return d;
          }, py::arg("density") = 1.0, R"doc(
Everything `grains props --shape ... --density RHO` prints, as a dict with the same keys:
mass_properties(density) plus shape, kind, density, bounding_radius, surface_area,
surface_area_error and aabb {min, max} (unrotated shape, about the mass centre).
)doc")
      .def("support", [](const PolySuperellipsoid& s, const DArray& n) {
            return map_rows_vec(n, "directions", [&](const Vec3& d) { return s.support(d); });
          }, py::arg("directions"), R"doc(
Support points: for each row of `directions` ((N, 3) or (3,), any length, finite), the surface
point furthest along it (shape frame, geometric-centre origin). A zero direction gives the +z
pole. Raises ValueError for a wrong shape or a non-finite value.
)doc")
      .def("inside_outside", [](const PolySuperellipsoid& s, const DArray& p) {
            return map_rows_scalar<double>(p, "points", [&](const Vec3& x) { return s.inside_outside(x); });
          }, py::arg("points"), "Inside-outside function F of points (N, 3): < 1 inside, 1 on the surface, > 1 outside.")
      .def("inside", [](const PolySuperellipsoid& s, const DArray& p) {
            return map_rows_scalar<bool>(p, "points", [&](const Vec3& x) { return s.inside_outside(x) <= 1.0; });
          }, py::arg("points"), "Boolean array: F(point) <= 1 (inside or on the surface), shape frame.")
      .def("normal", [](const PolySuperellipsoid& s, const DArray& p) {
            return map_rows_vec(p, "points", [&](const Vec3& x) { return s.normal(x); });
          }, py::arg("points"), "Outward unit normals at (or through) points != 0, shape frame.")
      .def("surface_points", [](const PolySuperellipsoid& s, std::size_t n, std::uint64_t seed, double noise) {
            if (n == 0) throw py::value_error("n must be >= 1");
            if (!(noise >= 0) || !std::isfinite(noise)) throw py::value_error("noise must be finite and >= 0");
            fit::SampleOptions o;
            o.n = n;
            o.seed = seed;
            o.noise = noise;
            std::vector<Vec3> pts;
            {
              py::gil_scoped_release release;
              pts = fit::sample_surface(s, Vec3::Zero(), Eigen::Quaterniond::Identity(), o);
            }
            return to_array(pts);
          }, py::arg("n"), py::arg("seed") = 1, py::arg("noise") = 0.0, R"doc(
n points on the surface, uniform by area (seeded: the same seed gives the same points), shape
frame; `noise` adds Gaussian noise per coordinate as a fraction of the equivalent radius
(what `grains sample` uses).
)doc")
      .def("mesh", [](const PolySuperellipsoid& s, int resolution) {
            TriangleMesh mesh;
            {
              py::gil_scoped_release release;
              mesh = surface_mesh(s, resolution);  // std::invalid_argument -> ValueError
            }
            DArray v = to_array(mesh.vertices);
            py::array_t<std::uint32_t> f({static_cast<py::ssize_t>(mesh.triangles.size()), py::ssize_t(3)});
            std::memcpy(f.mutable_data(), mesh.triangles.data(), mesh.triangles.size() * sizeof(mesh.triangles[0]));
            return py::make_tuple(v, f);
          }, py::arg("resolution") = 16, R"doc(
Watertight surface mesh (the one `grains mesh` writes): (vertices (V, 3) float64, faces (F, 3)
uint32), counter-clockwise seen from outside; 24 N^2 + 2 vertices and 48 N^2 triangles for
resolution N in 1..2048 (ValueError otherwise).
)doc")
      .def("write_mesh", [](const PolySuperellipsoid& s, const Path& path, int resolution) {
            py::gil_scoped_release release;
            write_mesh(surface_mesh(s, resolution), path.string());
          }, py::arg("path"), py::arg("resolution") = 16,
          "Writes the mesh as .stl, .ply or .obj (by extension), atomically (`grains mesh --shape ... -o PATH`).")
      .def(py::self == py::self)
      .def("__repr__", [](const PolySuperellipsoid& s) {
            const auto p = s.params();
            std::string t = "PolySuperellipsoid([";
            for (int k = 0; k < 6; ++k) t += (k ? ", " : "") + py::repr(py::float_(p[k])).cast<std::string>();
            return t + "], " + py::repr(py::float_(p[6])).cast<std::string>() + ", " +
                   py::repr(py::float_(p[7])).cast<std::string>() + ")";
          })
      .def(py::pickle([](const PolySuperellipsoid& s) { return py::make_tuple(s.params()); },
                      [](py::tuple t) { return PolySuperellipsoid::from_params(t[0].cast<std::array<double, 8>>()); }));
}

}  // namespace grains::py_bind
