// Helpers shared by the binding files: NumPy array checks (shapes, finiteness) that raise
// ValueError naming the argument, conversions of Eigen vectors to arrays, and JSON -> Python.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/operators.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::py_bind {

namespace py = pybind11;
// Paths accept str and os.PathLike.
using Path = std::filesystem::path;

// C-contiguous double array (any numeric input is converted; a copy only when needed).
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// "(5, 2)" for messages.
std::string shape_text(const py::array& a);

// Checks that `a` is (N, cols) (or a single row (cols,) when `allow_single`), every value
// finite; returns N. Throws py::value_error naming `what`.
std::size_t rows_of(const DArray& a, std::size_t cols, const std::string& what, bool allow_single = true);

// (N, 3) rows viewed as Vec3 (the array is C-contiguous doubles: Vec3 has no padding).
inline std::span<const Vec3> as_vec3(const DArray& a, std::size_t n) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  return {reinterpret_cast<const Vec3*>(a.data()), n};
}

// A new (n, 3) array (or (3,) when `single`), filled by the caller through the pointer.
DArray new_rows(std::size_t n, std::size_t cols, bool single);
inline Vec3* vec3_data(DArray& a) { return reinterpret_cast<Vec3*>(a.mutable_data()); }

DArray to_array(const Vec3& v);
DArray to_array(const Mat3& m);
DArray to_array(const std::vector<Vec3>& v);
// [w, x, y, z], the order of library files and the CLI.
DArray quat_array(const Eigen::Quaterniond& q);

// JSON value -> Python (dict, list, float, int, str, bool, None).
py::object to_python(const nlohmann::json& j);

// Registered exception classes (module.cpp), for bindings that raise them themselves.
struct Exceptions {
  py::object error, shape, scan, fit, library, scene, checkpoint;
};
Exceptions& exceptions();

// One binding file each, called by module.cpp in this order.
void bind_shape(py::module_& m);
void bind_scan_fit(py::module_& m);
void bind_library(py::module_& m);
void bind_contact(py::module_& m);
void bind_dem(py::module_& m);

}  // namespace grains::py_bind
