// grains.read_scan / make_scan / fit / fit_files / describe: scan IO, the 14-parameter fit
// and the morphology descriptors. The solvers run without the GIL.
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <omp.h>

#include "common.h"
#include "grains/fit/fit.h"
#include "grains/io/scan.h"
#include "grains/from_scan/from_scan.h"
#include "grains/library/library.h"
#include "grains/morphology/descriptors.h"

namespace grains::py_bind {
namespace {

// The CLI's fit options (`grains fit --help`), validated as there (FitError).
fit::FitOptions fit_options(const std::string& solver, const std::string& objective, const std::string& loss,
                            double loss_scale, double e_min, double e_max, double tolerance, int max_iterations,
                            std::size_t max_points, int starts, int threads, double plausible_factor) {
  fit::FitOptions o;
  o.solver = fit::parse_solver(solver);
  o.objective = fit::parse_objective(objective);
  o.loss = fit::parse_loss(loss);
  o.loss_scale = loss_scale;
  o.e_min = e_min;
  o.e_max = e_max;
  o.tolerance = tolerance;
  o.max_iterations = max_iterations;
  o.max_points = max_points;
  o.starts = starts;
  o.threads = threads;
  o.plausible_factor = plausible_factor;
  o.validate();
  return o;
}

py::array_t<std::int32_t> faces_array(const std::vector<std::array<int, 3>>& t) {
  py::array_t<std::int32_t> f({static_cast<py::ssize_t>(t.size()), py::ssize_t(3)});
  std::memcpy(f.mutable_data(), t.data(), t.size() * sizeof(t[0]));
  return f;
}

std::vector<std::array<int, 3>> faces_from(const py::object& faces, std::size_t n_points) {
  std::vector<std::array<int, 3>> out;
  if (faces.is_none()) return out;
  auto f = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(faces);
  if (!f || (!(f.ndim() == 2 && f.shape(1) == 3) && f.size() != 0))
    throw py::value_error("faces must be an (M, 3) array of vertex indices");
  out.resize(f.size() / 3);
  const std::int64_t* d = f.data();
  for (std::size_t k = 0; k < out.size() * 3; ++k) {
    if (d[k] < 0 || static_cast<std::size_t>(d[k]) >= n_points)
      throw py::value_error("faces[" + std::to_string(k / 3) + "] refers to vertex " + std::to_string(d[k]) + " of " +
                            std::to_string(n_points));
    out[k / 3][k % 3] = static_cast<int>(d[k]);
  }
  return out;
}

}  // namespace

void bind_scan_fit(py::module_& m) {
  py::class_<io::Scan>(m, "Scan", R"doc(
A scan read and repaired by grains (what every command that reads scans sees): points
finite, centred (the centroid removed into `offset`), unused mesh vertices dropped, exact
duplicates welded, closed meshes wound outwards.
)doc")
      .def_readonly("path", &io::Scan::path)
      .def_property_readonly("format", [](const io::Scan& s) { return std::string(io::to_string(s.format)); })
      .def_property_readonly(
          "points",
          [](const io::Scan& s) {
            DArray a = to_array(s.points);
            Vec3* p = vec3_data(a);
            for (std::size_t k = 0; k < s.points.size(); ++k) p[k] += s.offset;
            return a;
          },
          "(N, 3) points in the file's frame (a new array).")
      .def_property_readonly(
          "centred_points", [](const io::Scan& s) { return to_array(s.points); },
          "(N, 3) points minus `offset` (what the fit works on; a new array).")
      .def_property_readonly("offset", [](const io::Scan& s) { return to_array(s.offset); })
      .def_property_readonly(
          "faces", [](const io::Scan& s) { return faces_array(s.triangles); },
          "(M, 3) int32 vertex indices into `points` ((0, 3) for a point cloud).")
      .def_readonly("closed", &io::Scan::closed, "Watertight, edge-manifold, consistently wound mesh.")
      .def_readonly("notes", &io::Scan::notes, "What was repaired or is undefined.")
      .def_property_readonly("is_mesh", &io::Scan::is_mesh)
      .def_readonly("vertices_in_file", &io::Scan::vertices_in_file)
      .def_readonly("unused_vertices", &io::Scan::unused_vertices)
      .def_readonly("welded_vertices", &io::Scan::welded_vertices)
      .def_readonly("boundary_edges", &io::Scan::boundary_edges)
      .def_readonly("nonmanifold_edges", &io::Scan::nonmanifold_edges)
      .def_readonly("components", &io::Scan::components)
      .def_readonly("flipped", &io::Scan::flipped)
      .def("__len__", [](const io::Scan& s) { return s.points.size(); })
      .def("__repr__", [](const io::Scan& s) {
        return "<grains.Scan " + s.path + ": " + std::to_string(s.points.size()) + " points, " +
               std::to_string(s.triangles.size()) + " faces" + (s.closed ? ", closed" : "") + ">";
      });

  m.def("read_scan", [](const Path& path) {
        py::gil_scoped_release release;
        return io::read_scan(path.string());
      }, py::arg("path"), R"doc(
Reads a scan (PLY, PCD, STL, OBJ, OFF, XYZ/CSV/TXT/PTS) into a grains.Scan: .points (file
frame) and .faces. Raises grains.ScanError naming the file and the reason (unreadable,
unknown format, fewer than 10 points, non-finite values, collinear or coplanar points).
)doc");
  m.def("make_scan", [](const DArray& points, const py::object& faces, const std::string& name) {
        const std::size_t n = rows_of(points, 3, "points", false);
        const auto rows = as_vec3(points, n);
        std::vector<Vec3> pts(rows.begin(), rows.end());
        auto tri = faces_from(faces, n);
        py::gil_scoped_release release;
        return io::make_scan(std::move(pts), std::move(tri), name);
      }, py::arg("points"), py::arg("faces") = py::none(), py::arg("name") = "<memory>",
      "A grains.Scan from arrays (points (N, 3), faces (M, 3) or None), with read_scan's checks and repairs.");

  py::class_<fit::FitResult>(m, "FitResult", "A fitted poly-superellipsoid with its pose and fit report.")
      .def_readonly("shape", &fit::FitResult::shape)
      .def_property_readonly(
          "centre", [](const fit::FitResult& r) { return to_array(r.centre); },
          "Geometric centre (origin of the shape frame) in the input's frame (a scan's file frame).")
      .def_property_readonly(
          "orientation", [](const fit::FitResult& r) { return quat_array(r.orientation); },
          "Unit quaternion [w, x, y, z] turning shape axes into the input's axes.")
      .def_property_readonly(
          "rotation", [](const fit::FitResult& r) { return to_array(Mat3(r.orientation.toRotationMatrix())); },
          "The same rotation as a 3x3 matrix (input <- shape).")
      .def_property_readonly(
          "report", [](const fit::FitResult& r) { return to_python(library::to_json(r.report)); },
          "The fit report as a dict, the keys of a library's \"fit\" object (docs/fit.md).")
      .def("__repr__", [](const fit::FitResult& r) {
        return "<grains.FitResult " + py::repr(py::cast(r.shape)).cast<std::string>() + ", rms " +
               std::to_string(r.report.rms_distance) + ">";
      });

  m.def("fit", [](const py::object& data, const std::string& solver, const std::string& objective,
                  const std::string& loss, double loss_scale, double e_min, double e_max, double tolerance,
                  int max_iterations, std::size_t max_points, int starts, int threads, double plausible_factor) {
        const fit::FitOptions o = fit_options(solver, objective, loss, loss_scale, e_min, e_max, tolerance,
                                              max_iterations, max_points, starts, threads, plausible_factor);
        if (py::isinstance<py::str>(data) || py::hasattr(data, "__fspath__")) {
          const std::string path = data.cast<Path>().string();
          py::gil_scoped_release release;
          return fit::fit_scan(io::read_scan(path), o);
        }
        if (py::isinstance<io::Scan>(data)) {
          const io::Scan& scan = data.cast<const io::Scan&>();
          py::gil_scoped_release release;
          return fit::fit_scan(scan, o);
        }
        const DArray pts = data.cast<DArray>();
        const std::size_t n = rows_of(pts, 3, "points", false);
        const auto rows = as_vec3(pts, n);
        py::gil_scoped_release release;
        return fit::fit_points(rows, o);
      },
      py::arg("data"), py::kw_only(), py::arg("solver") = "ceres", py::arg("objective") = "distance",
      py::arg("loss") = "none", py::arg("loss_scale") = 0.02, py::arg("e_min") = 0.1, py::arg("e_max") = 1.9,
      py::arg("tolerance") = 1e-10, py::arg("max_iterations") = 200, py::arg("max_points") = 0, py::arg("starts") = 3,
      py::arg("threads") = 1, py::arg("plausible_factor") = 3.0, R"doc(
Fits a poly-superellipsoid (14 unknowns) to a grains.Scan, a scan file's path, or points
(N, 3) in any frame;
returns a grains.FitResult (shape, centre, orientation, report). The options are the CLI's
(`grains fit --help`): solver "ceres"|"ipopt", objective "distance" (the default: true
distance)|"radial"|"inside-outside", loss "none"|"huber"|"cauchy", loss_scale, e_min, e_max,
tolerance, max_iterations, max_points, starts (1..3), plausible_factor (a fit whose volume,
extents or radii differ from the scan's by more than this factor raises grains.FitError);
threads: threads inside this one solve. A Scan gives the CLI's fit exactly
(its centre is in the file's frame). Raises grains.FitError for bad options or unfittable
points. Runs without the GIL.
)doc");

  m.def("fit_files", [](const std::vector<Path>& input_paths, const std::string& solver, const std::string& objective,
                        const std::string& loss, double loss_scale, double e_min, double e_max, double tolerance,
                        int max_iterations, std::size_t max_points, int starts, int threads,
                        double plausible_factor, const py::object& progress) {
        const fit::FitOptions o = fit_options(solver, objective, loss, loss_scale, e_min, e_max, tolerance,
                                              max_iterations, max_points, starts, 1, plausible_factor);
        if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
          throw py::type_error("progress must be callable: progress(done, total)");
        std::vector<std::string> inputs;
        for (const Path& p : input_paths) inputs.push_back(p.string());
        const std::vector<std::string> files = io::expand_inputs(inputs);
        if (files.empty()) throw io::ScanError("no input files");
        std::vector<std::string> ids(files.size());
        std::map<std::string, int> seen;  // unique ids in input order, as `grains fit` makes them
        for (std::size_t i = 0; i < files.size(); ++i) {
          const std::string stem = library::id_from_path(files[i]);
          const int k = ++seen[stem];
          ids[i] = k == 1 ? stem : stem + "-" + std::to_string(k);
        }
        std::vector<std::optional<library::Particle>> results(files.size());
        std::vector<std::string> errors(files.size());
        std::optional<py::error_already_set> progress_error;
        {
          py::gil_scoped_release release;
          const int nt = threads > 0 ? threads : omp_get_max_threads();
          std::size_t done = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
          for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(files.size()); ++i) {
            try {
              results[i] = library::particle_from_scan_file(files[i], ids[i], o);
            } catch (const std::exception& e) {
              const std::string msg = e.what();
              errors[i] = msg.find(files[i]) == std::string::npos ? files[i] + ": " + msg : msg;
            }
#pragma omp critical(grains_fit_progress)
            {
              ++done;
              if (!progress.is_none() && !progress_error) {
                py::gil_scoped_acquire acquire;
                try {
                  progress(done, files.size());
                } catch (py::error_already_set& e) {
                  progress_error.emplace(std::move(e));  // raised after the batch
                }
              }
            }
          }
        }
        if (progress_error) throw std::move(*progress_error);
        library::Library lib;
        lib.info = {{"generator", "grains fit"}, {"solver", solver}, {"objective", objective}, {"loss", loss},
                    {"e_bounds", {e_min, e_max}}};
        py::dict failures;
        for (std::size_t i = 0; i < files.size(); ++i)
          if (results[i]) lib.particles.push_back(std::move(*results[i]));
          else failures[py::str(files[i])] = errors[i];
        return py::make_tuple(std::move(lib), failures);
      },
      py::arg("inputs"), py::kw_only(), py::arg("solver") = "ceres", py::arg("objective") = "distance",
      py::arg("loss") = "none", py::arg("loss_scale") = 0.02, py::arg("e_min") = 0.1, py::arg("e_max") = 1.9,
      py::arg("tolerance") = 1e-10, py::arg("max_iterations") = 200, py::arg("max_points") = 0, py::arg("starts") = 3,
      py::arg("threads") = 0, py::arg("plausible_factor") = 3.0, py::arg("progress") = py::none(), R"doc(
`grains fit INPUT...` without the file: fits every scan of `inputs` (files, directories,
globs), `threads` grains at a time (0: all cores), and returns (library, failures): a
grains.Library of the successes (ids from the file names, made unique as the CLI does; each
with its fit report and scan/fitted descriptors) and a dict {file: message} of the failures
(a batch goes on past them). Write it with library.write(path). progress(done, total), if
given, is called after each file (with the GIL; its exception is raised after the batch).
Runs without the GIL.
)doc");

  m.def("describe", [](const py::object& x, int resolution) {
        morphology::Descriptors d;
        if (py::isinstance<PolySuperellipsoid>(x)) {
          const PolySuperellipsoid s = x.cast<PolySuperellipsoid>();
          py::gil_scoped_release release;
          d = morphology::describe_shape(s, resolution);
        } else if (py::isinstance<io::Scan>(x)) {
          const io::Scan& scan = x.cast<const io::Scan&>();
          py::gil_scoped_release release;
          d = morphology::describe_scan(scan);
        } else {
          if (!py::isinstance<py::str>(x) && !py::hasattr(x, "__fspath__"))
            throw py::type_error("describe(): data must be a scan file's path, a grains.Scan or a grains.PolySuperellipsoid");
          const std::string path = x.cast<Path>().string();
          py::gil_scoped_release release;
          d = morphology::describe_scan(io::read_scan(path));
        }
        return to_python(nlohmann::json(d));
      }, py::arg("data"), py::arg("resolution") = 64, R"doc(
Morphology descriptors (docs/morphology.md) of a scan file path, a grains.Scan or a
grains.PolySuperellipsoid (surface meshes of `resolution`), as the dict `grains describe
--json` prints under "descriptors": undefined descriptors are None with the reason under
"undefined". Raises grains.ScanError for unreadable scans or degenerate hulls.
)doc");
}

}  // namespace grains::py_bind
