// Morphology descriptors of a grain, from a scan (its mesh, or the convex hull of a point
// cloud) or from a fitted poly-superellipsoid. Every descriptor is defined, with its
// reference, in docs/morphology.md. A descriptor that is undefined for the input (e.g. the
// volume of an open mesh) is empty, and `undefined` says why; JSON writes it as null.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "grains/io/scan.h"
#include "grains/shape/poly_superellipsoid.h"

namespace grains::morphology {

// Zingg (1935) form classes from the ratios I/L and S/I, both split at 2/3.
enum class Zingg { Disc, Spheroid, Blade, Rod };
const char* to_string(Zingg z);
Zingg zingg_class(double elongation_ratio, double flatness_ratio);

// Principal dimensions L >= I >= S (full lengths, not semi-axes) by one labelled method, and
// the form descriptors computed from them.
struct AxisDescriptors {
  double L = 0, I = 0, S = 0;
  Mat3 axes = Mat3::Identity();  // columns: directions of L, I, S (scan frame)
  double elongation = 0;           // I / L  (1 = not elongated; some tools report 1 - I/L)
  double flatness = 0;             // S / I  (1 = not flat;      some tools report 1 - S/I)
  double s_over_l = 0;             // S / L
  Zingg zingg = Zingg::Spheroid;
  double krumbein_sphericity = 0;  // (I S / L^2)^(1/3), Krumbein (1941)
  double sneed_folk_sphericity = 0;// (S^2 / (L I))^(1/3), Sneed & Folk (1958)
};
// Sorts three lengths (and their directions) into L >= I >= S and fills the ratios.
AxisDescriptors make_axis_descriptors(const Vec3& lengths, const Mat3& directions);

struct OrientationTensor {
  Vec3 eigenvalues = Vec3::Zero();  // descending; they sum to 1; 1/3 each for a sphere
  double anisotropy = 0;            // sqrt(3/2 |N - I/3|^2): 0 sphere, 1 flat plate
};

struct Angularity {
  double e1 = 0, e2 = 0;  // per exponent: 0 for e = 1 (ellipse), -> 1 as e -> 0 (square) or 2 (rhombus)
  double index = 0;       // max(e1, e2): a grain is as angular as its sharpest edges
};
// Angularity of one superellipse exponent, from its area (closed form; docs/morphology.md).
double angularity_of_exponent(double e);

struct Descriptors {
  std::string source;        // "closed mesh", "open mesh", "point cloud (convex hull)", "poly-superellipsoid"
  std::size_t points = 0, triangles = 0;
  bool closed = false;

  std::optional<double> volume, surface_area, equivalent_diameter;
  std::optional<double> wadell_sphericity, convexity;
  std::optional<double> hull_volume, hull_area;  // convex hull of the points (or the shape)
  std::optional<AxisDescriptors> inertia_ellipsoid;  // L, I, S of the ellipsoid with the same second moments
  std::optional<AxisDescriptors> min_volume_box;     // CGAL's minimum-volume oriented bounding box
  std::optional<OrientationTensor> orientation;      // surface orientation (fabric) tensor
  std::optional<std::array<double, 3>> asymmetry;    // (r+ - r-)/(r+ + r-) per axis (shapes)
  std::optional<Angularity> angularity;              // from e1, e2 (shapes)

  std::vector<std::pair<std::string, std::string>> undefined;  // JSON key -> reason
  std::vector<std::string> notes;

  // Reason a descriptor (by JSON key) is undefined, or empty when it is defined.
  std::string why_undefined(const std::string& key) const;
};

// From a scan: a closed mesh is the solid; a point cloud's solid is its convex hull (so
// convexity is undefined); an open or non-manifold mesh has no solid (volume, area,
// sphericity, convexity, inertia axes and orientation tensor undefined; the box and the hull
// of its points are given). Throws io::ScanError if the hull is degenerate.
Descriptors describe_scan(const io::Scan& scan);

// Volume of the convex hull of points (the fit's reference volume for a cloud). Throws
// std::runtime_error if the hull is degenerate (coplanar points).
double convex_hull_volume(const std::vector<Vec3>& points);

// From a fitted shape (shape frame): exact volume and inertia (closed form); surface area
// from watertight surface meshes with resolution/2 and `resolution` cells per cube-face edge
// and one Richardson step (the default 64's relative errors per shape kind are measured in
// bench/scanio.md); orientation tensor from the finer mesh;
// minimum-volume box with exact extents (support function); convexity 1 (a
// poly-superellipsoid with 0 < e1, e2 < 2 is convex); asymmetry and angularity from the
// parameters. Throws std::invalid_argument for resolution < 2.
Descriptors describe_shape(const PolySuperellipsoid& shape, int resolution = 64);

// nlohmann ADL serialisers. Undefined descriptors are null, with the reason under "undefined".
void to_json(nlohmann::json& j, const AxisDescriptors& a);
void to_json(nlohmann::json& j, const Descriptors& d);

}  // namespace grains::morphology
