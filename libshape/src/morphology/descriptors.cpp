// Morphology descriptors (definitions and references: docs/morphology.md). No CGAL here: the
// hull and the box come through geometry.h.
#include "grains/morphology/descriptors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "geometry.h"
#include "grains/shape/mass_properties.h"

namespace grains::morphology {
namespace detail {

MeshIntegrals integrate(const std::vector<Vec3>& points, const std::vector<Tri>& tris) {
  MeshIntegrals m;
  for (const Tri& t : tris) {
    const Vec3& a = points[t[0]];
    const Vec3& b = points[t[1]];
    const Vec3& c = points[t[2]];
    // Signed tetrahedron (origin, a, b, c): det = 6 V. Its second moment is
    // V/20 (sum of v v^T over the four corners + s s^T), s = sum of the corners (the origin adds 0).
    const double det = a.dot(b.cross(c));
    const Vec3 s = a + b + c;
    m.volume += det / 6.0;
    m.first += det / 24.0 * s;
    m.second += det / 120.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    const Vec3 n2 = (b - a).cross(c - a);  // |n2| = 2 A_f
    const double len = n2.norm();
    if (len > 0) {
      m.area += 0.5 * len;
      m.orientation += (0.5 / len) * (n2 * n2.transpose());  // A_f n n^T
    }
  }
  if (m.area > 0) m.orientation /= m.area;
  return m;
}

void shape_surface_mesh(const PolySuperellipsoid& shape, int n, std::vector<Vec3>& points, std::vector<Tri>& tris) {
  if (n < 1) throw std::invalid_argument("shape_surface_mesh: resolution must be >= 1");
  points.clear();
  tris.clear();
  // Vertices are keyed by integer lattice coordinates on the cube [-n, n]^3 (step 2), so the
  // edges shared by two cube faces get one vertex: the mesh is watertight by construction.
  // A hash map, not a (2n+1)^3 array: only the 6 n^2 + 2 surface sites are ever used.
  const long long side = 2LL * n + 1;
  auto key = [&](int x, int y, int z) { return ((x + n) * side + (y + n)) * side + (z + n); };
  std::unordered_map<long long, int> index;
  index.reserve(6 * static_cast<std::size_t>(n + 1) * (n + 1));
  auto vertex = [&](const std::array<int, 3>& c) {
    const auto [it, fresh] = index.try_emplace(key(c[0], c[1], c[2]), static_cast<int>(points.size()));
    if (!fresh) return it->second;
    // Equal-angle warp of the cube grid: cells of nearly equal solid angle.
    Vec3 d;
    for (int k = 0; k < 3; ++k) d[k] = std::tan(M_PI / 4 * static_cast<double>(c[k]) / n);
    // F is homogeneous of degree 2/e2 along a ray, so t d with t = F(d)^(-e2/2) lies on F = 1.
    const double F = shape.inside_outside(d);
    Vec3 p = d * std::pow(F, -0.5 * shape.e2());
    // A second scaling removes the rounding left by the powers at extreme exponents.
    const double F1 = shape.inside_outside(p);
    if (std::abs(F1 - 1) > 1e-12) p *= std::pow(F1, -0.5 * shape.e2());
    points.push_back(p);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int sgn : {-1, 1}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          std::array<int, 4> q{};
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            std::array<int, 3> c{};
            c[axis] = sgn * n;
            c[u] = 2 * (i + di[k]) - n;
            c[v] = 2 * (j + dj[k]) - n;
            q[k] = vertex(c);
          }
          for (const Tri& t : {Tri{q[0], q[1], q[2]}, Tri{q[0], q[2], q[3]}}) {
            Tri o = t;
            // The shape is convex and contains the origin: a face is outward when its normal
            // points away from the origin.
            const Vec3 nrm = (points[o[1]] - points[o[0]]).cross(points[o[2]] - points[o[0]]);
            if (nrm.dot(points[o[0]] + points[o[1]] + points[o[2]]) < 0) std::swap(o[1], o[2]);
            tris.push_back(o);
          }
        }
    }
}

}  // namespace detail

const char* to_string(Zingg z) {
  switch (z) {
    case Zingg::Disc: return "disc";
    case Zingg::Spheroid: return "spheroid";
    case Zingg::Blade: return "blade";
    case Zingg::Rod: return "rod";
  }
  return "?";
}

Zingg zingg_class(double elongation_ratio, double flatness_ratio) {
  const double t = 2.0 / 3.0;
  if (elongation_ratio > t) return flatness_ratio > t ? Zingg::Spheroid : Zingg::Disc;
  return flatness_ratio > t ? Zingg::Rod : Zingg::Blade;
}

AxisDescriptors make_axis_descriptors(const Vec3& lengths, const Mat3& directions) {
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return lengths[a] > lengths[b]; });
  AxisDescriptors a;
  a.L = lengths[order[0]];
  a.I = lengths[order[1]];
  a.S = lengths[order[2]];
  for (int k = 0; k < 3; ++k) a.axes.col(k) = directions.col(order[k]);
  if (a.axes.determinant() < 0) a.axes.col(2) *= -1;  // right-handed, for readers that build a rotation
  a.elongation = a.I / a.L;
  a.flatness = a.S / a.I;
  a.s_over_l = a.S / a.L;
  a.zingg = zingg_class(a.elongation, a.flatness);
  a.krumbein_sphericity = std::cbrt(a.I * a.S / (a.L * a.L));
  a.sneed_folk_sphericity = std::cbrt(a.S * a.S / (a.L * a.I));
  return a;
}

double angularity_of_exponent(double e) {
  // Area of the unit superellipse |x|^(2/e) + |y|^(2/e) <= 1: 4 Gamma(1+e/2)^2 / Gamma(1+e).
  // pi at e = 1 (ellipse), 4 as e -> 0 (square), 2 at e = 2 (rhombus). The angularity is the
  // fraction of the way from the ellipse to the cornered limit on that side.
  const double area = 4.0 * std::exp(2.0 * std::lgamma(1.0 + e / 2.0) - std::lgamma(1.0 + e));
  if (e <= 1.0) return std::clamp((area - M_PI) / (4.0 - M_PI), 0.0, 1.0);
  return std::clamp((M_PI - area) / (M_PI - 2.0), 0.0, 1.0);
}

std::string Descriptors::why_undefined(const std::string& key) const {
  for (const auto& [k, why] : undefined)
    if (k == key) return why;
  return {};
}

namespace {

OrientationTensor orientation_of(const Mat3& N) {
  OrientationTensor o;
  Vec3 ev = Eigen::SelfAdjointEigenSolver<Mat3>(N, Eigen::EigenvaluesOnly).eigenvalues();
  o.eigenvalues = Vec3(ev[2], ev[1], ev[0]);
  const double tr = ev.sum();
  double dev2 = 0;
  for (int k = 0; k < 3; ++k) dev2 += std::pow(ev[k] / tr - 1.0 / 3.0, 2);
  o.anisotropy = std::sqrt(1.5 * dev2);
  return o;
}

// Inertia-equivalent ellipsoid: the solid ellipsoid with the same volume-normalised second
// central moments has semi-axes a_k = sqrt(5 lambda_k) (lambda: covariance eigenvalues).
AxisDescriptors inertia_axes(double volume, const Vec3& first, const Mat3& second) {
  const Vec3 c = first / volume;
  const Mat3 cov = second / volume - c * c.transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
  Vec3 len;
  for (int k = 0; k < 3; ++k) len[k] = 2.0 * std::sqrt(5.0 * std::max(es.eigenvalues()[k], 0.0));
  return make_axis_descriptors(len, es.eigenvectors());
}

// Hull vertices given to CGAL's box optimiser at most: its randomised search costs grow with
// the points (a sphere-like scan of 1e6 points is nearly all hull), and the box orientation
// is set by the hull's overall shape, which a spread subset already has.
constexpr std::size_t kBoxPoints = 100;
// Points above which a scan's convex hull is that of a voxel-grid subsample (describe_scan).
constexpr std::size_t kHullPoints = 50000;

AxisDescriptors box_axes(const std::vector<Vec3>& pts) {
  Vec3 len;
  Mat3 dirs;
  if (pts.size() <= kBoxPoints) {
    detail::min_volume_box(pts, len, dirs);
    return make_axis_descriptors(len, dirs);
  }
  // The orientation from an evenly strided subset (the hull's vertices come sorted, so the
  // stride spans the whole hull), the extents exactly from every vertex along it: a true
  // enclosing box of all points, at most as large as the subset's optimum suggests.
  std::vector<Vec3> sub;
  sub.reserve(kBoxPoints);
  const double step = static_cast<double>(pts.size()) / static_cast<double>(kBoxPoints);
  for (std::size_t i = 0; i < kBoxPoints; ++i) sub.push_back(pts[static_cast<std::size_t>(static_cast<double>(i) * step)]);
  detail::min_volume_box(sub, len, dirs);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const Mat3 R = dirs.transpose();
  for (const Vec3& p : pts) {
    const Vec3 q = R * p;
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  return make_axis_descriptors(hi - lo, dirs);
}

void set_solid(Descriptors& d, double volume, double area) {
  d.volume = volume;
  d.surface_area = area;
  d.equivalent_diameter = std::cbrt(6.0 * volume / M_PI);
  d.wadell_sphericity = std::cbrt(M_PI) * std::pow(6.0 * volume, 2.0 / 3.0) / area;
}

void undefined_for_scan_shape_params(Descriptors& d) {
  d.undefined.emplace_back("asymmetry", "defined from a fitted poly-superellipsoid's radii: describe the fit");
  d.undefined.emplace_back("angularity", "defined from a fitted poly-superellipsoid's e1, e2: describe the fit");
}

}  // namespace

double convex_hull_volume(const std::vector<Vec3>& points) {
  std::vector<Vec3> hp;
  std::vector<detail::Tri> ht;
  detail::convex_hull(points, hp, ht);
  return detail::integrate(hp, ht).volume;
}

Descriptors describe_scan(const io::Scan& scan) {
  Descriptors d;
  d.points = scan.points.size();
  d.triangles = scan.triangles.size();
  d.closed = scan.closed;
  d.notes = scan.notes;
  std::vector<Vec3> hp;
  std::vector<detail::Tri> ht;
  // A big scan's hull is taken over a voxel-grid subsample: the hull of a million points
  // lying on a rounded surface has nearly a million vertices, and CGAL's hull then needs
  // close to a gigabyte. Every point lies within `spread` of a kept one, so the full hull lies
  // within `spread` of this one (its volume is short by at most about area x spread).
  double spread = 0;
  std::vector<Vec3> sub;
  if (scan.points.size() > kHullPoints) {
    for (std::size_t i : io::voxel_grid_subsample(scan.points, kHullPoints, &spread)) sub.push_back(scan.points[i]);
  }
  try {
    detail::convex_hull(sub.empty() ? scan.points : sub, hp, ht);
  } catch (const std::exception& e) {
    throw io::ScanError(scan.path + ": " + e.what());
  }
  const detail::MeshIntegrals hull = detail::integrate(hp, ht);
  if (!sub.empty()) {
    std::ostringstream note;
    note.precision(3);
    note << "convex hull of a voxel-grid subsample of " << sub.size() << " of the " << scan.points.size()
         << " points: every point within " << spread << " of it, so the hull volume is short by at most about "
         << hull.area * spread << " (" << 100.0 * hull.area * spread / hull.volume << " %)";
    d.notes.push_back(note.str());
  }
  d.hull_volume = hull.volume;
  d.hull_area = hull.area;
  // The box from the hull's vertices: the same box, far fewer points for the optimiser.
  d.min_volume_box = box_axes(hp);

  if (scan.is_mesh() && scan.closed) {
    d.source = "closed mesh";
    const detail::MeshIntegrals m = detail::integrate(scan.points, scan.triangles);
    set_solid(d, m.volume, m.area);
    d.convexity = m.volume / hull.volume;
    d.inertia_ellipsoid = inertia_axes(m.volume, m.first, m.second);
    d.orientation = orientation_of(m.orientation);
  } else if (!scan.is_mesh()) {
    d.source = "point cloud (convex hull)";
    d.notes.push_back("no faces: volume, area, sphericity, inertia axes and orientation tensor are those "
                      "of the convex hull of the points");
    set_solid(d, hull.volume, hull.area);
    d.inertia_ellipsoid = inertia_axes(hull.volume, hull.first, hull.second);
    d.orientation = orientation_of(hull.orientation);
    d.undefined.emplace_back("convexity", "point cloud: only its convex hull is known (V/V_hull = 1 by construction)");
  } else {
    d.source = "open mesh";
    std::string why;
    if (scan.boundary_edges) why = "open mesh (" + std::to_string(scan.boundary_edges) + " boundary edges)";
    if (scan.nonmanifold_edges)
      why += std::string(why.empty() ? "" : ", ") + "non-manifold mesh (" + std::to_string(scan.nonmanifold_edges) +
             " edges with more than two faces)";
    if (why.empty()) why = "mesh is not consistently orientable";
    why += ": no enclosed solid";
    for (const char* key : {"volume", "surface_area", "equivalent_diameter", "wadell_sphericity", "convexity",
                            "inertia_ellipsoid", "orientation_tensor"})
      d.undefined.emplace_back(key, why);
    d.notes.push_back("min_volume_box and convex_hull_* describe the scanned points only, a lower bound on the grain");
  }
  undefined_for_scan_shape_params(d);
  return d;
}

Descriptors describe_shape(const PolySuperellipsoid& shape, int resolution) {
  if (resolution < 2) throw std::invalid_argument("describe_shape: resolution must be >= 2");
  Descriptors d;
  d.source = "poly-superellipsoid";
  d.closed = true;
  std::vector<Vec3> pts;
  std::vector<detail::Tri> tris;
  // The inscribed mesh's area converges as h^2; one Richardson step over the meshes with n/2
  // and n cells removes that term (sphere: error 1e-4 at n = 64 becomes 1e-7).
  const int coarse = resolution / 2;
  detail::shape_surface_mesh(shape, coarse, pts, tris);
  const double area_coarse = detail::integrate(pts, tris).area;
  detail::shape_surface_mesh(shape, 2 * coarse, pts, tris);
  const detail::MeshIntegrals m = detail::integrate(pts, tris);
  const double area = (4.0 * m.area - area_coarse) / 3.0;
  d.points = pts.size();
  d.triangles = tris.size();
  const RawMoments raw = raw_moments(shape);
  set_solid(d, raw.volume, area);
  d.hull_volume = raw.volume;
  d.hull_area = area;
  d.convexity = 1.0;
  d.inertia_ellipsoid = inertia_axes(raw.volume, raw.first, raw.second);
  d.orientation = orientation_of(m.orientation);
  // Minimum-volume box of the shape. CGAL's optimiser (a randomised search whose cost grows
  // with the hull's vertex count, and every vertex of a convex mesh is on its hull) proposes an
  // orientation from a coarse 218-vertex mesh; the shape's own axes are the other candidate.
  // For either, the extents come exactly from the support function, h(u) + h(-u) with
  // h(u) = u . support(u), so the inscribed mesh does not shrink the box; the smaller box wins.
  {
    std::vector<Vec3> bp;
    std::vector<detail::Tri> bt;
    detail::shape_surface_mesh(shape, 6, bp, bt);
    Vec3 unused;
    Mat3 cgal_dirs;
    detail::min_volume_box(bp, unused, cgal_dirs);
    auto extents = [&](const Mat3& dirs) {
      Vec3 len;
      for (int k = 0; k < 3; ++k) {
        const Vec3 u = dirs.col(k).normalized();
        len[k] = u.dot(shape.support(u)) - u.dot(shape.support(-u));
      }
      return len;
    };
    const Vec3 own = extents(Mat3::Identity()), cgal = extents(cgal_dirs);
    d.min_volume_box = own.prod() <= cgal.prod() ? make_axis_descriptors(own, Mat3::Identity())
                                                 : make_axis_descriptors(cgal, cgal_dirs);
  }
  const auto& r = shape.radii();
  d.asymmetry = std::array<double, 3>{(r[RxPos] - r[RxNeg]) / (r[RxPos] + r[RxNeg]),
                                      (r[RyPos] - r[RyNeg]) / (r[RyPos] + r[RyNeg]),
                                      (r[RzPos] - r[RzNeg]) / (r[RzPos] + r[RzNeg])};
  Angularity a;
  a.e1 = angularity_of_exponent(shape.e1());
  a.e2 = angularity_of_exponent(shape.e2());
  a.index = std::max(a.e1, a.e2);
  d.angularity = a;
  d.notes.push_back("volume and inertia exact (closed form); area from " + std::to_string(tris.size()) +
                    "- and " + std::to_string(tris.size() / 4) +
                    "-triangle surface meshes (Richardson); orientation tensor from the finer; box extents exact (support function)");
  return d;
}

void to_json(nlohmann::json& j, const AxisDescriptors& a) {
  j = nlohmann::json{{"L", a.L},
                     {"I", a.I},
                     {"S", a.S},
                     {"elongation_I_over_L", a.elongation},
                     {"flatness_S_over_I", a.flatness},
                     {"S_over_L", a.s_over_l},
                     {"zingg", to_string(a.zingg)},
                     {"krumbein_sphericity", a.krumbein_sphericity},
                     {"sneed_folk_sphericity", a.sneed_folk_sphericity},
                     {"axes", {{"L", {a.axes(0, 0), a.axes(1, 0), a.axes(2, 0)}},
                               {"I", {a.axes(0, 1), a.axes(1, 1), a.axes(2, 1)}},
                               {"S", {a.axes(0, 2), a.axes(1, 2), a.axes(2, 2)}}}}};
}

void to_json(nlohmann::json& j, const Descriptors& d) {
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  j = nlohmann::json::object();
  j["source"] = d.source;
  j["points"] = d.points;
  j["triangles"] = d.triangles;
  j["closed"] = d.closed;
  j["volume"] = opt(d.volume);
  j["surface_area"] = opt(d.surface_area);
  j["equivalent_diameter"] = opt(d.equivalent_diameter);
  j["wadell_sphericity"] = opt(d.wadell_sphericity);
  j["convexity"] = opt(d.convexity);
  j["convex_hull_volume"] = opt(d.hull_volume);
  j["convex_hull_area"] = opt(d.hull_area);
  j["inertia_ellipsoid"] = d.inertia_ellipsoid ? nlohmann::json(*d.inertia_ellipsoid) : nlohmann::json(nullptr);
  j["min_volume_box"] = d.min_volume_box ? nlohmann::json(*d.min_volume_box) : nlohmann::json(nullptr);
  if (d.orientation)
    j["orientation_tensor"] = {{"eigenvalues", {d.orientation->eigenvalues[0], d.orientation->eigenvalues[1],
                                                d.orientation->eigenvalues[2]}},
                               {"anisotropy", d.orientation->anisotropy}};
  else
    j["orientation_tensor"] = nullptr;
  j["asymmetry"] = d.asymmetry ? nlohmann::json(*d.asymmetry) : nlohmann::json(nullptr);
  if (d.angularity)
    j["angularity"] = {{"e1", d.angularity->e1}, {"e2", d.angularity->e2}, {"index", d.angularity->index}};
  else
    j["angularity"] = nullptr;
  nlohmann::json why = nlohmann::json::object();
  for (const auto& [k, reason] : d.undefined) why[k] = reason;
  j["undefined"] = why;
  j["notes"] = d.notes;
}

}  // namespace grains::morphology
