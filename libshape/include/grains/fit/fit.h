// Fitting a poly-superellipsoid to a grain's surface points: 14 unknowns (8 shape, 3 centre,
// 3 rotation), solved by Ceres (default) or Ipopt. Derivations and every report field:
// docs/fit.md. Ceres and Ipopt stay private to the fit module; no solver type crosses here.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::io {
struct Scan;
}

namespace grains::fit {

using Quat = Eigen::Quaterniond;

// Thrown for input that cannot be fitted (too few points, non-finite, degenerate) or for
// invalid options; what() names the problem and the offending value.
class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Solver { Ceres, Ipopt };
// Distance (default): the radial fit, then a stage minimising the first-order true distance
// (|q| - d_s) cos(ray, normal), the distance to the tangent plane at the ray's surface
// point; the result with the smaller true RMS is kept. Radial: the radial Euclidean
// distance |q| (1 - F(q)^(-e2/2)) alone. InsideOutside: the paper's algebraic residual
// F(q)^e2 - 1 (its eq. 8).
enum class Objective { Distance, Radial, InsideOutside };
enum class Loss { None, Huber, Cauchy };

const char* to_string(Solver s);
const char* to_string(Objective o);
const char* to_string(Loss l);
// Names of the 14 parameters in FitReport::std_errors order (inline: the library format,
// which links no solver, writes them).
inline const std::array<const char*, 14>& parameter_names() {
  static const std::array<const char*, 14> n = {"rx+", "rx-", "ry+", "ry-", "rz+", "rz-", "e1",
                                                "e2",  "cx",  "cy",  "cz",  "wx",  "wy",  "wz"};
  return n;
}
// Parse the CLI spellings ("ceres"/"ipopt", "distance"/"radial"/"inside-outside", "none"/"huber"/"cauchy");
// throw FitError naming the value and the accepted spellings.
Solver parse_solver(const std::string& s);
Objective parse_objective(const std::string& s);
Loss parse_loss(const std::string& s);

struct FitOptions {
  Solver solver = Solver::Ceres;
  Objective objective = Objective::Distance;
  Loss loss = Loss::None;
  // Robust-loss scale, relative to the grain's size (the RMS distance of the points from
  // their centroid): residuals beyond it count less.
  double loss_scale = 0.02;
  // Box bounds on the exponents (both e1 and e2) and the radius floor relative to the size.
  double e_min = 0.1, e_max = 1.9;
  double radius_floor = 0.01;
  int max_iterations = 200;
  // Relative cost-change tolerance of the final solve (Ceres function_tolerance, Ipopt tol).
  double tolerance = 1e-10;
  // Starts tried: the 3 choices of which principal axis is the shape's z (see docs/fit.md).
  int starts = 3;
  // Points used by the start screening (the full set is used for the final solve).
  std::size_t screening_points = 2000;
  // If > 0, the final solve uses at most this many points (deterministic stride subsample);
  // the distance report always uses every point.
  std::size_t max_points = 0;
  // Big clouds (docs/fit.md, "Big clouds"): with max_points = 0 and more points than
  // subsample_above, the final solve runs on a voxel-grid subsample of subsample_start points,
  // doubled until the fitted surface moves by less than subsample_tolerance (of the grain's
  // RMS size, RMS over the subsample's points) between two sizes; the distances are still
  // reported over every point. 0 turns it off.
  std::size_t subsample_above = 20000;
  std::size_t subsample_start = 4000;
  double subsample_tolerance = 1e-3;
  int threads = 1;  // threads inside one solve (Ceres residual evaluation)
  // Plausibility gate (docs/fit.md): the fitted volume, the fitted span along each fitted
  // axis and each radius must lie within this factor of the scan's own (its mesh or hull
  // volume, the points' extent along that axis). A fit outside it throws ImplausibleFit
  // unless reject_implausible is false (then report.implausible says why).
  double plausible_factor = 3.0;
  bool reject_implausible = true;
  // Throws FitError if an option is out of range.
  void validate() const;
};

struct FitReport {
  std::string solver, objective, loss;
  std::string status;      // solver's own termination message
  // For the distance objective: the true RMS of the radial start (scan units), and whether
  // the distance stage improved on it (else the radial fit is the result).
  std::optional<double> radial_rms_distance;
  bool distance_stage_kept = false;
  bool converged = false;  // solver reports convergence (not an iteration/time limit)
  int iterations = 0;      // of the final solve
  int starts = 0;          // starts screened
  double time_s = 0;       // wall time of the whole fit (screening + final + report)
  double solve_time_s = 0; // of which in the solvers (screening + final solve)
  double final_cost = 0;   // objective value at the optimum (normalised units)
  std::size_t n_points = 0;
  // Points in the final solve (all, --max-points, or the grown subsample of a big cloud).
  std::size_t solve_points = 0;
  // True point-to-surface distances over every point (scan units: the globally closest
  // point of the posed fitted surface), and relative to the SCAN's equivalent-volume radius
  // (scan_equivalent_radius), never the fit's.
  double rms_distance = 0, max_distance = 0;
  std::size_t max_distance_index = 0;  // the farthest point (input order)
  double rms_relative = 0, max_relative = 0;
  double equivalent_radius = 0;       // of the fitted shape, (3 V_fit / 4 pi)^(1/3)
  double scan_volume = 0;             // mesh volume (closed mesh) or convex hull volume
  std::string scan_volume_source;     // "closed mesh" or "convex hull"
  double scan_equivalent_radius = 0;  // (3 scan_volume / 4 pi)^(1/3)
  // Largest disagreement between the two bounds that bracket each true distance (see
  // docs/fit.md): the accuracy of rms_distance and max_distance.
  double distance_accuracy = 0;
  double fitted_volume = 0;
  std::optional<double> mesh_volume;  // closed meshes only
  std::optional<double> hull_volume;  // convex hull of the points (when available)
  // Rotation as intrinsic Z-Y'-X'' Euler angles (yaw, pitch, roll) in degrees.
  std::array<double, 3> euler_zyx_deg{0, 0, 0};
  bool orientation_ill_posed = false;
  // Standard errors of the 14 parameters at the optimum, from the Jacobian of the final
  // objective's residuals: cov = s^2 (J^T J)^-1, s^2 = sum r^2 / (N - 14) (docs/fit.md).
  // Order: rx+, rx-, ry+, ry-, rz+, rz- (scan units), e1, e2, centre x, y, z (scan frame,
  // scan units), rotation about the shape's x, y, z axes (radians). Empty if not computed.
  std::vector<double> std_errors;
  // Parameters the data do not determine (standard error beyond a quarter of the grain's
  // size for lengths, 0.5 for exponents, 0.1 rad for rotations, or an exponent on its bound),
  // each with the reason.
  std::vector<std::string> undetermined;
  // Empty for a plausible fit; else why the fit is implausible against the scan (the
  // plausibility gate's reasons, "; "-separated).
  std::string implausible;
  std::vector<std::string> notes;
};

struct FitResult {
  PolySuperellipsoid shape = PolySuperellipsoid::sphere(1.0);
  Vec3 centre = Vec3::Zero();            // geometric centre, in the input points' frame
  Quat orientation = Quat::Identity();   // shape frame -> input frame
  FitReport report;
};

// A fit that converged to something the scan cannot be (FitOptions::plausible_factor); the
// result is kept for inspection, what() names the reasons.
class ImplausibleFit : public FitError {
 public:
  ImplausibleFit(const std::string& what, FitResult r) : FitError(what), result(std::move(r)) {}
  FitResult result;
};

// Fit points given in any frame (they are centred and scaled internally). Throws FitError
// for fewer than 10 points, non-finite coordinates, or points that span no volume, and
// ImplausibleFit (see FitOptions). The reference volume is the points' convex hull.
FitResult fit_points(std::span<const Vec3> points, const FitOptions& options = {});

// Fit a scan: the points are the scan's (already centred by scan.offset); the returned
// centre is in the file's frame (offset added back). A closed mesh's own volume is the
// reference volume (mesh_volume); otherwise the hull's.
// `hull_volume`, if known (the scan descriptors' hull), saves computing the points' hull
// again (a second of CGAL per million points).
FitResult fit_scan(const io::Scan& scan, const FitOptions& options = {},
                   std::optional<double> hull_volume = std::nullopt);

// Signed true distance (positive outside) from points in the shape frame to one shape's
// surface: the globally closest surface point. Built once per shape: a dense sampling of
// the surface (every surface point within about spacing/2 of a sample, spacing relative to
// the largest radius) brackets the closest point globally, then a local search from each
// candidate basin refines it (docs/fit.md, "True distance").
class SurfaceDistance {
 public:
  explicit SurfaceDistance(const PolySuperellipsoid& shape, double spacing = 0.03);
  // `accuracy` (if given) receives the gap between the two bounds that bracket the refined
  // distance (docs/fit.md), `closest` (if given) the closest surface point (shape frame).
  double operator()(const Vec3& p, double* accuracy = nullptr, Vec3* closest = nullptr) const;
  std::size_t samples() const;
  double spacing() const;  // absolute

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

// One-off SurfaceDistance(shape)(p): builds the sampling each call (use the class for many
// points).
double surface_distance(const PolySuperellipsoid& shape, const Vec3& p, double* accuracy = nullptr);

struct DistanceStats {
  double rms = 0, max = 0, accuracy = 0;
  std::size_t argmax = 0;  // index of the farthest point
};
// True-distance statistics of points (input frame) against a posed shape; `each` (if given)
// receives every point's unsigned distance.
DistanceStats distance_stats(const PolySuperellipsoid& shape, const Vec3& centre, const Quat& q,
                             std::span<const Vec3> points, std::vector<double>* each = nullptr);

// Intrinsic Z-Y'-X'' angles (yaw about z, then pitch about the new y, then roll), degrees.
std::array<double, 3> euler_zyx_deg(const Quat& q);

// Volume of a closed, outward-wound triangle mesh (divergence theorem).
double mesh_volume(std::span<const Vec3> vertices, std::span<const std::array<int, 3>> triangles);

}  // namespace grains::fit
