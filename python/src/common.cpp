#include "common.h"

#include <cmath>

namespace grains::py_bind {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::size_t rows_of(const DArray& a, std::size_t cols, const std::string& what, bool allow_single) {
  const bool single = allow_single && a.ndim() == 1 && a.shape(0) == static_cast<py::ssize_t>(cols);
  if (!single && !(a.ndim() == 2 && a.shape(1) == static_cast<py::ssize_t>(cols)))
    throw py::value_error(what + " must be an (N, " + std::to_string(cols) + ") array" +
                          (allow_single ? " or one row of " + std::to_string(cols) : std::string()) + ", got shape " +
                          shape_text(a));
  const std::size_t n = single ? 1 : static_cast<std::size_t>(a.shape(0));
  const double* d = a.data();
  for (std::size_t k = 0; k < n * cols; ++k)
    if (!std::isfinite(d[k]))
      throw py::value_error(what + "[" + std::to_string(k / cols) + "] is not finite (" + std::to_string(d[k]) + ")");
  return n;
}

DArray new_rows(std::size_t n, std::size_t cols, bool single) {
  if (single) return DArray(static_cast<py::ssize_t>(cols));
  return DArray({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(cols)});
}

DArray to_array(const Vec3& v) {
  DArray a(3);
  for (int k = 0; k < 3; ++k) a.mutable_at(k) = v[k];
  return a;
}

DArray to_array(const Mat3& m) {
  DArray a({3, 3});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a.mutable_at(i, j) = m(i, j);
  return a;
}

DArray to_array(const std::vector<Vec3>& v) {
  DArray a = new_rows(v.size(), 3, false);
  std::copy(v.begin(), v.end(), vec3_data(a));
  return a;
}

DArray quat_array(const Eigen::Quaterniond& q) {
  DArray a(4);
  a.mutable_at(0) = q.w(), a.mutable_at(1) = q.x(), a.mutable_at(2) = q.y(), a.mutable_at(3) = q.z();
  return a;
}

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(to_python(x));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = to_python(it.value());
      return d;
    }
    default: return py::none();
  }
}

Exceptions& exceptions() {
  // Never destroyed: the interpreter is gone by the time static destructors run.
  static Exceptions* e = new Exceptions;
  return *e;
}

}  // namespace grains::py_bind
