// The extension module grains._core (re-exported by the package grains; docs/python.md).
// Each part of the library is bound in its own file; this one registers the exceptions,
// which carry the same messages the CLI prints after "grains <command>: ".
#include "common.h"

#include "grains/checkpoint/checkpoint.h"
#include "grains/scene/scene.h"
#include "grains/fit/fit.h"
#include "grains/io/scan.h"
#include "grains/library/library.h"

namespace py = pybind11;
using namespace grains::py_bind;

PYBIND11_MODULE(_core, m) {
  m.doc() = "grains: poly-superellipsoid geometry, scan fitting, particle libraries and DEM (docs/python.md)";
  m.attr("__version__") = GRAINS_VERSION;

  Exceptions& ex = exceptions();
  ex.error = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
      "grains.Error", "Bad input to grains (the CLI's exit code 2); a subclass of ValueError.", PyExc_ValueError,
      nullptr));
  m.attr("Error") = ex.error;
  ex.shape = py::register_exception<grains::ShapeError>(m, "ShapeError", ex.error.ptr());
  ex.scan = py::register_exception<grains::io::ScanError>(m, "ScanError", ex.error.ptr());
  ex.fit = py::register_exception<grains::fit::FitError>(m, "FitError", ex.error.ptr());
  ex.library = py::register_exception<grains::library::LibraryError>(m, "LibraryError", ex.error.ptr());
  ex.scene = py::register_exception<grains::dem::SceneError>(m, "SceneError", ex.error.ptr());
  ex.checkpoint = py::register_exception<grains::dem::CheckpointError>(m, "CheckpointError", ex.error.ptr());

  bind_shape(m);
  bind_scan_fit(m);
  bind_library(m);
  bind_contact(m);
  bind_dem(m);
}
