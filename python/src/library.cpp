// grains.Library / Particle / generate_library: particle libraries read, written, generated
// (Table 1/2 presets, sieve curves, resampling) and exported as records or arrays.
#include <cstring>
#include <sstream>

#include "common.h"
#include "grains/library/generate.h"
#include "grains/library/library.h"

namespace grains::py_bind {
namespace {

using library::Library;
using library::Particle;

library::Interval interval(const py::object& o, const std::string& name) {
  if (py::isinstance<py::float_>(o) || py::isinstance<py::int_>(o)) {
    const double v = o.cast<double>();
    return {v, v};
  }
  std::vector<double> v;
  try {
    v = o.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw py::type_error(name + ": expected (lo, hi) or a single number");
  }
  if (v.size() != 2) throw py::value_error(name + ": expected (lo, hi) or a single number");
  return {v[0], v[1]};
}

const Particle& particle_at(const Library& lib, const py::object& key) {
  if (py::isinstance<py::str>(key)) {
    const std::string id = key.cast<std::string>();
    if (const Particle* p = lib.find(id)) return *p;
    throw py::key_error("no particle with id \"" + id + "\"");
  }
  auto k = key.cast<std::ptrdiff_t>();
  const auto n = static_cast<std::ptrdiff_t>(lib.particles.size());
  if (k < 0) k += n;
  if (k < 0 || k >= n) throw py::index_error("particle index " + std::to_string(key.cast<std::ptrdiff_t>()) + " of " +
                                             std::to_string(n));
  return lib.particles[k];
}

py::dict to_arrays(const Library& lib) {
  const std::size_t n = lib.particles.size();
  const auto N = static_cast<py::ssize_t>(n);
  py::list ids, sources;
  DArray radii({N, py::ssize_t(6)}), eps({N, py::ssize_t(2)}), centre({N, py::ssize_t(3)}),
      orientation({N, py::ssize_t(4)}), volume(N), mass_centre({N, py::ssize_t(3)}),
      inertia({N, py::ssize_t(3), py::ssize_t(3)}), diameter(N);
  double *r = radii.mutable_data(), *e = eps.mutable_data(), *c = centre.mutable_data(),
         *q = orientation.mutable_data(), *v = volume.mutable_data(), *mc = mass_centre.mutable_data(),
         *in = inertia.mutable_data(), *d = diameter.mutable_data();
  for (std::size_t k = 0; k < n; ++k) {
    const Particle& p = lib.particles[k];
    ids.append(p.id);
    sources.append(p.source);
    std::copy(p.shape.radii().begin(), p.shape.radii().end(), r + 6 * k);
    e[2 * k] = p.shape.e1(), e[2 * k + 1] = p.shape.e2();
    for (int a = 0; a < 3; ++a) c[3 * k + a] = p.pose.centre[a], mc[3 * k + a] = p.properties.mass_centre[a];
    const auto& o = p.pose.orientation;
    q[4 * k] = o.w(), q[4 * k + 1] = o.x(), q[4 * k + 2] = o.y(), q[4 * k + 3] = o.z();
    v[k] = p.properties.volume;
    d[k] = library::equivalent_diameter(p.properties.volume);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) in[9 * k + 3 * a + b] = p.properties.inertia(a, b);
  }
  py::dict out;
  out["id"] = ids;
  out["source"] = sources;
  out["radii"] = radii;
  out["eps"] = eps;
  out["centre"] = centre;
  out["orientation"] = orientation;
  out["volume"] = volume;
  out["equivalent_diameter"] = diameter;
  out["mass_centre"] = mass_centre;
  out["inertia"] = inertia;
  return out;
}

}  // namespace

void bind_library(py::module_& m) {
  py::class_<Particle>(m, "Particle", "One grain of a library: shape, pose in its scan, unit-density properties, "
                                      "descriptors and (for fitted grains) the fit report.")
      .def_readonly("id", &Particle::id)
      .def_readonly("source", &Particle::source, "Scan file it was fitted from, \"generated\" or \"resampled:<id>\".")
      .def_readonly("shape", &Particle::shape)
      .def_property_readonly(
          "centre", [](const Particle& p) { return to_array(p.pose.centre); },
          "Geometric centre in the scan's frame.")
      .def_property_readonly(
          "orientation", [](const Particle& p) { return quat_array(p.pose.orientation); },
          "[w, x, y, z]: shape frame -> scan frame.")
      .def_property_readonly("properties", [](const Particle& p) {
            py::dict d;
            d["volume"] = p.properties.volume;
            d["mass_centre"] = to_array(p.properties.mass_centre);
            d["inertia"] = to_array(p.properties.inertia);
            return d;
          }, "Unit-density volume, mass_centre (shape frame) and inertia (about the mass centre).")
      .def_property_readonly("descriptors", [](const Particle& p) { return to_python(p.descriptors); })
      .def_property_readonly(
          "fit", [](const Particle& p) -> py::object {
            return p.fit ? to_python(library::to_json(*p.fit)) : py::none();
          }, "The fit report (dict), or None for generated grains.")
      .def("to_dict", [](const Particle& p) { return to_python(library::to_json(p)); },
           "The particle's JSON object in the library file, as a dict.")
      .def("__repr__", [](const Particle& p) { return "<grains.Particle " + p.id + ">"; });

  py::class_<Library>(m, "Library", R"doc(
A particle library (docs/library.md): Library.read(path), lib.write(path), len(lib),
lib[i] or lib["id"] (a grains.Particle), iteration over particles, lib.to_arrays().
Library() is empty; lib.append(...) adds fitted grains.
)doc")
      .def(py::init<>())
      .def_static("read", [](const Path& path) {
            py::gil_scoped_release release;
            return library::read_library(path.string());
          }, py::arg("path"),
          "Reads and validates a library file; grains.LibraryError names the file, particle and key otherwise.")
      .def("write", [](const Library& lib, const Path& path) {
            py::gil_scoped_release release;
            library::write_library(lib, path.string());
          }, py::arg("path"), "Writes atomically (temporary file beside it, then renamed).")
      .def_property("info", [](const Library& lib) { return to_python(lib.info); },
          [](Library& lib, const py::dict& d) {
            lib.info = nlohmann::json::parse(py::module_::import("json").attr("dumps")(d).cast<std::string>());
          }, "Free provenance (generator, seed, ...) as a dict (a copy; assign a dict to replace it).")
      .def("__len__", [](const Library& lib) { return lib.particles.size(); })
      .def("__getitem__", &particle_at, py::return_value_policy::reference_internal)
      .def("__iter__", [](const Library& lib) { return py::make_iterator(lib.particles.begin(), lib.particles.end()); },
           py::keep_alive<0, 1>())
      .def("__contains__", [](const Library& lib, const std::string& id) { return lib.find(id) != nullptr; })
      .def("append", [](Library& lib, const std::string& id, const fit::FitResult& f, const std::string& source) {
            if (lib.find(id)) throw py::value_error("the library holds a particle with id \"" + id + "\" already");
            lib.particles.push_back(library::particle_from_fit(id, source, f));
          }, py::arg("id"), py::arg("fit"), py::arg("source") = "",
          "Adds a grain from a grains.FitResult (pose and report from the fit, properties from the closed form).")
      .def("extend", [](Library& lib, const Library& other) {
            for (const Particle& p : other.particles)
              if (lib.find(p.id)) throw py::value_error("the library holds a particle with id \"" + p.id + "\" already");
            for (const Particle& p : other.particles) lib.particles.push_back(p);
          }, py::arg("other"), "Appends another library's particles (ids must stay unique).")
      .def("to_arrays", &to_arrays, R"doc(
The library as a dict of arrays, one row per particle: id and source (lists of str),
radii (N, 6), eps (N, 2) [e1, e2], centre (N, 3), orientation (N, 4) [w, x, y, z], volume (N,),
equivalent_diameter (N,), mass_centre (N, 3), inertia (N, 3, 3) (unit density).
)doc")
      .def("to_dict", [](const Library& lib) { return to_python(library::to_json(lib)); },
           "The library file's JSON as a dict.")
      .def_static("from_dict", [](const py::dict& d, const std::string& name) {
            nlohmann::json j;
            try {
              j = nlohmann::json::parse(py::module_::import("json").attr("dumps")(d).cast<std::string>());
            } catch (const nlohmann::json::exception& e) {  // NaN or infinity: not JSON
              throw library::LibraryError(name + ": not valid JSON: " + e.what());
            }
            return library::library_from_json(j, name);
          }, py::arg("data"), py::arg("name") = "<dict>", "From the file's JSON as a dict, validated as read() does.")
      .def("to_csv", [](const Library& lib) { return library::to_csv(lib); },
           "`grains library export`'s table as text.")
      .def("export_csv", [](const Library& lib, const Path& path) { library::export_csv(lib, path.string()); },
           py::arg("path"), "`grains library export LIB -o PATH`: the flat table, written atomically.")
      .def("__repr__", [](const Library& lib) {
        return "<grains.Library of " + std::to_string(lib.particles.size()) + " particles>";
      });

  m.def("shape_presets", &library::shape_preset_names, "Names of the shape distributions generate_library knows.");
  m.def("generate_library", [](std::size_t count, std::uint64_t seed, const std::string& preset,
                               const py::object& e1, const py::object& e2, const py::object& ratio_y,
                               const py::object& ratio_z, const py::object& length, const py::object& eccentricity,
                               const py::object& gsd, const std::string& gsd_basis, const py::object& diameter,
                               const py::object& from, const std::vector<std::string>& exclude,
                               const std::string& id_prefix) {
        if (gsd_basis != "mass" && gsd_basis != "number")
          throw py::value_error("gsd_basis \"" + gsd_basis + "\": expected mass or number");
        library::GenerateOptions o;
        o.count = count;
        o.seed = seed;
        o.id_prefix = id_prefix;
        o.shapes = library::shape_preset(preset);
        if (!e1.is_none()) o.shapes.e1 = interval(e1, "e1");
        if (!e2.is_none()) o.shapes.e2 = interval(e2, "e2");
        if (!ratio_y.is_none()) o.shapes.ratio_y = interval(ratio_y, "ratio_y"), o.shapes.use_ratios = true;
        if (!ratio_z.is_none()) o.shapes.ratio_z = interval(ratio_z, "ratio_z"), o.shapes.use_ratios = true;
        if (!length.is_none()) o.shapes.length = interval(length, "length"), o.shapes.use_ratios = false;
        if (!eccentricity.is_none()) o.shapes.eccentricity = interval(eccentricity, "eccentricity");
        std::string gsd_file;
        if (!gsd.is_none()) {
          if (!diameter.is_none()) throw py::value_error("give gsd or diameter, not both");
          gsd_file = py::str(gsd).cast<std::string>();
          o.sizes = library::read_sieve_curve(gsd_file, gsd_basis == "mass");
        } else {
          o.diameter = diameter.is_none() ? 1.0 : diameter.cast<double>();
        }
        Library source;
        std::string from_file;
        if (!from.is_none()) {
          if (py::isinstance<Library>(from)) {
            source = from.cast<const Library&>();
          } else {
            from_file = py::str(from).cast<std::string>();
            source = library::read_library(from_file);
          }
          o.resample_from = &source;
          o.exclude = exclude;
        } else if (!exclude.empty()) {
          throw py::value_error("exclude needs from_ (it names grains of the source library)");
        }
        Library lib;
        {
          py::gil_scoped_release release;
          lib = library::generate_library(o);
        }
        // The same provenance `grains library generate` records.
        if (!gsd_file.empty()) lib.info["sizes"]["file"] = gsd_file;
        if (!from_file.empty()) lib.info["resampled_from_file"] = from_file;
        else if (from.is_none()) lib.info["preset"] = preset;
        return lib;
      },
      py::arg("count") = 100, py::kw_only(), py::arg("seed") = 1, py::arg("preset") = "table2-poly",
      py::arg("e1") = py::none(), py::arg("e2") = py::none(), py::arg("ratio_y") = py::none(),
      py::arg("ratio_z") = py::none(), py::arg("length") = py::none(), py::arg("eccentricity") = py::none(),
      py::arg("gsd") = py::none(), py::arg("gsd_basis") = "mass", py::arg("diameter") = py::none(),
      py::arg("from_") = py::none(), py::arg("exclude") = std::vector<std::string>{}, py::arg("id_prefix") = "g",
      R"doc(
`grains library generate` as a function: `count` random grains (seeded, reproducible),
shapes from `preset` (grains.shape_presets(): the seed paper's Table 1/2 distributions),
each interval overridable ((lo, hi) or one number: e1, e2, ratio_y, ratio_z, length,
eccentricity), sizes from a sieve curve CSV `gsd` (percent by `gsd_basis` "mass" or
"number") or one equivalent `diameter` (default 1); `from_` (a Library or a library file)
resamples its shapes instead, leaving out the ids in `exclude`. Returns a grains.Library
(lib.info says what made it); raises grains.LibraryError with the CLI's messages.
)doc");
}

}  // namespace grains::py_bind
