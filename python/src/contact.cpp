// grains.contact: the contact detector of `grains contact`, vectorised over arrays of poses.
#include <cmath>
#include <map>
#include <memory>

#include "common.h"
#include "grains/contact/contact.h"
#include "grains/shape/mass_properties.h"

namespace grains::py_bind {
namespace {

// Distinct shapes of a call, each with its mass centre and prefilter bound computed once
// (the bound costs ~1600 support calls).
struct Shapes {
  std::vector<std::unique_ptr<PolySuperellipsoid>> shapes;
  std::vector<Vec3> centres;
  std::vector<contact::Bound> bounds;
  std::map<std::array<double, 8>, std::size_t> index;
  std::size_t get(const PolySuperellipsoid& s) {
    const auto p = s.params();
    if (auto it = index.find(p); it != index.end()) return it->second;
    shapes.push_back(std::make_unique<PolySuperellipsoid>(s));
    centres.push_back(mass_properties(s).mass_centre);
    bounds.push_back(contact::bound(s, centres.back()));
    index.emplace(p, shapes.size() - 1);
    return shapes.size() - 1;
  }
};

// One shape for every pair, or a sequence of n_or_zero shapes (returned as indices).
std::vector<std::size_t> shape_list(const py::object& o, const std::string& what, Shapes& table) {
  if (py::isinstance<PolySuperellipsoid>(o)) return {table.get(o.cast<const PolySuperellipsoid&>())};
  std::vector<std::size_t> out;
  for (const py::handle h : o) {
    if (!py::isinstance<PolySuperellipsoid>(h))
      throw py::type_error(what + " must be a grains.PolySuperellipsoid or a sequence of them");
    out.push_back(table.get(h.cast<const PolySuperellipsoid&>()));
  }
  if (out.empty()) throw py::value_error(what + " is an empty sequence");
  return out;
}

std::size_t broadcast(std::size_t n, std::size_t rows, const std::string& what) {
  if (rows == 0) throw py::value_error(what + " has no rows");
  if (rows == 1 || rows == n || n == 1) return std::max(n, rows);
  throw py::value_error(what + " has " + std::to_string(rows) + " rows for " + std::to_string(n) + " pairs");
}

}  // namespace

void bind_contact(py::module_& m) {
  m.def("contact", [](const py::object& a, const DArray& position_a, const DArray& orientation_a, const py::object& b,
                      const DArray& position_b, const DArray& orientation_b, const std::string& method, double eps_l,
                      double eps_m, double eps_t, double eps_c, bool single_start, const py::object& warm) {
        contact::Options opt;
        if (method == "hybrid") opt.algorithm = contact::Options::Algorithm::Hybrid;
        else if (method == "lm") opt.algorithm = contact::Options::Algorithm::LM;
        else if (method == "gjk") opt.algorithm = contact::Options::Algorithm::GJK;
        else throw py::value_error("method \"" + method + "\": expected hybrid, lm or gjk");
        opt.eps_l = eps_l, opt.eps_m = eps_m, opt.eps_c = eps_c, opt.eps_t = eps_t;
        opt.cold_multistart = !single_start;
        std::string why;
        if (!opt.is_valid(&why)) throw py::value_error("bad tolerance: " + why);

        Shapes table;
        const auto sa = shape_list(a, "a", table), sb = shape_list(b, "b", table);
        const std::size_t npa = rows_of(position_a, 3, "position_a"), npb = rows_of(position_b, 3, "position_b");
        const std::size_t nqa = rows_of(orientation_a, 4, "orientation_a"),
                          nqb = rows_of(orientation_b, 4, "orientation_b");
        std::size_t n = 1;
        n = broadcast(n, sa.size(), "a");
        n = broadcast(n, sb.size(), "b");
        n = broadcast(n, npa, "position_a");
        n = broadcast(n, npb, "position_b");
        n = broadcast(n, nqa, "orientation_a");
        n = broadcast(n, nqb, "orientation_b");
        std::vector<Vec3> warm_n;
        if (!warm.is_none()) {
          const DArray w = warm.cast<DArray>();
          const std::size_t nw = rows_of(w, 3, "warm");
          if (nw != n && nw != 1)
            throw py::value_error("warm has " + std::to_string(nw) + " rows for " + std::to_string(n) + " pairs");
          for (std::size_t k = 0; k < n; ++k) warm_n.push_back(as_vec3(w, nw)[nw == 1 ? 0 : k]);
        }
        auto quat = [](const DArray& q, std::size_t rows, std::size_t k, const char* what) {
          const double* d = q.data() + 4 * (rows == 1 ? 0 : k);
          Quat out(d[0], d[1], d[2], d[3]);
          const double qn = out.norm();
          if (!(qn > 1e-12))
            throw py::value_error(std::string(what) + "[" + std::to_string(k) +
                                  "] must be a nonzero finite quaternion [w, x, y, z]");
          return out.normalized();
        };
        std::vector<Quat> qa(n), qb(n);
        for (std::size_t k = 0; k < n; ++k)
          qa[k] = quat(orientation_a, nqa, k, "orientation_a"), qb[k] = quat(orientation_b, nqb, k, "orientation_b");

        const auto N = static_cast<py::ssize_t>(n);
        py::array_t<bool> touching(N);
        py::array_t<std::int32_t> iterations(N), support_calls(N);
        DArray depth(N), normal({N, py::ssize_t(3)}), point_a({N, py::ssize_t(3)}), point_b({N, py::ssize_t(3)});
        std::vector<contact::Method> methods(n);
        std::vector<contact::Status> statuses(n);
        {
          bool* t = touching.mutable_data();
          double* d = depth.mutable_data();
          Vec3 *nn = vec3_data(normal), *pa = vec3_data(point_a), *pb = vec3_data(point_b);
          std::int32_t *it = iterations.mutable_data(), *sc = support_calls.mutable_data();
          const auto pos_a = as_vec3(position_a, npa), pos_b = as_vec3(position_b, npb);
          py::gil_scoped_release release;
          for (std::size_t k = 0; k < n; ++k) {
            const std::size_t ia = sa[sa.size() == 1 ? 0 : k], ib = sb[sb.size() == 1 ? 0 : k];
            const PosedShape A(*table.shapes[ia], table.centres[ia], pos_a[npa == 1 ? 0 : k], qa[k]);
            const PosedShape B(*table.shapes[ib], table.centres[ib], pos_b[npb == 1 ? 0 : k], qb[k]);
            Vec3 wn = warm_n.empty() ? Vec3::Zero() : warm_n[k];
            const contact::Result r = contact::collide(A, B, opt, &wn, &table.bounds[ia], &table.bounds[ib]);
            t[k] = r.touching, d[k] = r.depth, nn[k] = r.normal, pa[k] = r.point_a, pb[k] = r.point_b;
            it[k] = r.iterations, sc[k] = r.support_calls;
            methods[k] = r.method, statuses[k] = r.status;
          }
        }
        py::list ms, ss;
        for (std::size_t k = 0; k < n; ++k) ms.append(contact::to_string(methods[k])), ss.append(contact::to_string(statuses[k]));
        py::dict out;
        out["touching"] = touching;
        out["depth"] = depth;
        out["normal"] = normal;
        out["point_a"] = point_a;
        out["point_b"] = point_b;
        out["iterations"] = iterations;
        out["support_calls"] = support_calls;
        out["method"] = ms;
        out["status"] = ss;
        return out;
      },
      py::arg("a"), py::arg("position_a"), py::arg("orientation_a"), py::arg("b"), py::arg("position_b"),
      py::arg("orientation_b"), py::kw_only(), py::arg("method") = "hybrid", py::arg("eps_l") = contact::Options{}.eps_l,
      py::arg("eps_m") = contact::Options{}.eps_m, py::arg("eps_t") = contact::Options{}.eps_t,
      py::arg("eps_c") = contact::Options{}.eps_c, py::arg("single_start") = false, py::arg("warm") = py::none(),
      R"doc(
Contact detection of posed pairs (`grains contact`, docs/contact.md), vectorised: a and b are
grains.PolySuperellipsoid each (the same for every pair) or sequences of N shapes;
position_a/b (N, 3) are the MASS CENTRES in the world, orientation_a/b (N, 4) unit quaternions
[w, x, y, z] (shape axes -> world; normalised here); any of them may be a single row, used for
every pair. method "hybrid"|"lm"|"gjk", the tolerances and single_start are the CLI's options;
warm (N, 3): previous normals to start each pair from (the CLI's --warm).
Returns a dict of arrays: touching (N,) bool, depth (N,) (> 0 overlap, < 0 a proven gap),
normal (N, 3) (A -> B), point_a, point_b (N, 3), iterations, support_calls (N,) int32, and
method, status (lists of str). The same numbers as `grains contact`. Runs without the GIL.
)doc");
}

}  // namespace grains::py_bind
