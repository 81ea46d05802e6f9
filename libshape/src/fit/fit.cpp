// The fit's driver: validate and normalise the points, PCA starts, screening, final solve,
// and the report. The solvers themselves are in ceres_solver.cpp and ipopt_solver.cpp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <ceres/jet.h>

#include "grains/fit/fit.h"
#include "grains/io/scan.h"
#include "grains/morphology/descriptors.h"
#include "grains/shape/mass_properties.h"
#include "residual.h"

namespace grains::fit {

const char* to_string(Solver s) { return s == Solver::Ceres ? "ceres" : "ipopt"; }
const char* to_string(Objective o) {
  switch (o) {
    case Objective::Distance: return "distance";
    case Objective::Radial: return "radial";
    case Objective::InsideOutside: return "inside-outside";
  }
  return "distance";
}
const char* to_string(Loss l) {
  switch (l) {
    case Loss::None: return "none";
    case Loss::Huber: return "huber";
    case Loss::Cauchy: return "cauchy";
  }
  return "none";
}

Solver parse_solver(const std::string& s) {
  if (s == "ceres") return Solver::Ceres;
  if (s == "ipopt") return Solver::Ipopt;
  throw FitError("unknown solver \"" + s + "\" (expected ceres or ipopt)");
}
Objective parse_objective(const std::string& s) {
  if (s == "distance") return Objective::Distance;
  if (s == "radial") return Objective::Radial;
  if (s == "inside-outside") return Objective::InsideOutside;
  throw FitError("unknown objective \"" + s + "\" (expected distance, radial or inside-outside)");
}
Loss parse_loss(const std::string& s) {
  if (s == "none") return Loss::None;
  if (s == "huber") return Loss::Huber;
  if (s == "cauchy") return Loss::Cauchy;
  throw FitError("unknown loss \"" + s + "\" (expected none, huber or cauchy)");
}

void FitOptions::validate() const {
  auto bad = [](const std::string& what) { throw FitError("fit option " + what); };
  if (!(e_min > 0 && e_min < 2)) bad("e_min = " + std::to_string(e_min) + " must lie in (0, 2)");
  if (!(e_max > 0 && e_max < 2)) bad("e_max = " + std::to_string(e_max) + " must lie in (0, 2)");
  if (!(e_min < e_max)) bad("e_min must be < e_max");
  if (!(radius_floor > 0 && radius_floor < 1)) bad("radius_floor = " + std::to_string(radius_floor) + " must lie in (0, 1)");
  if (!(loss_scale > 0)) bad("loss_scale must be > 0");
  if (max_iterations < 1) bad("max_iterations must be >= 1");
  if (!(tolerance > 0 && tolerance < 1)) bad("tolerance must lie in (0, 1)");
  if (starts < 1 || starts > 3) bad("starts = " + std::to_string(starts) + " must be 1, 2 or 3");
  if (threads < 1) bad("threads must be >= 1");
  if (!(plausible_factor > 1)) bad("plausible_factor = " + std::to_string(plausible_factor) + " must be > 1");
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kRadiusUpper = 100.0;  // normalised units: 100x the grain's RMS size
// A rotation by 1 rad about an axis that changes the distances by less than this fraction
// of the equivalent radius (RMS) leaves the orientation about that axis undetermined.
constexpr double kIllPosedSensitivity = 0.01;

std::vector<Vec3> stride_subsample(std::span<const Vec3> pts, std::size_t max_n) {
  if (max_n == 0 || pts.size() <= max_n) return {pts.begin(), pts.end()};
  std::vector<Vec3> out;
  out.reserve(max_n);
  const double step = static_cast<double>(pts.size()) / static_cast<double>(max_n);
  for (std::size_t i = 0; i < max_n; ++i) out.push_back(pts[static_cast<std::size_t>(i * step)]);
  return out;
}

double quantile(std::vector<double> v, double q) {
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Start k puts principal axis (k: smallest, largest, middle variance) on the shape's z.
// Swapping x and y, or flipping an axis's sign, maps a poly-superellipsoid onto another
// one (radii relabelled), so these three are the only distinct axis assignments.
Mat3 start_frame(const Mat3& axes_desc, int k) {
  static const int order[3][3] = {{0, 1, 2}, {1, 2, 0}, {0, 2, 1}};
  Mat3 R;
  for (int i = 0; i < 3; ++i) R.col(i) = axes_desc.col(order[k][i]);
  if (R.determinant() < 0) R.col(1) = -R.col(1);
  return R;
}

std::vector<Vec3> rotate_all(std::span<const Vec3> u, const Mat3& R0) {
  std::vector<Vec3> v;
  v.reserve(u.size());
  const Mat3 Rt = R0.transpose();
  for (const Vec3& p : u) v.push_back(Rt * p);
  return v;
}

detail::Params initial_params(std::span<const Vec3> v, const detail::Problem& pr) {
  detail::Params x;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> c;
    c.reserve(v.size());
    for (const Vec3& p : v) c.push_back(p[k]);
    // Near-extreme quantiles rather than max/min: one outlier must not set a radius.
    const double hi = quantile(c, 0.995), lo = quantile(c, 0.005);
    x.shape[2 * k] = std::clamp(hi, pr.lower[2 * k] * 1.5, pr.upper[2 * k] * 0.5);
    x.shape[2 * k + 1] = std::clamp(-lo, pr.lower[2 * k + 1] * 1.5, pr.upper[2 * k + 1] * 0.5);
  }
  x.shape[6] = std::clamp(1.0, pr.lower[6], pr.upper[6]);
  x.shape[7] = std::clamp(1.0, pr.lower[7], pr.upper[7]);
  return x;
}

// Covariance of the 14 parameters (shape, centre, rotation vector w composed as q exp(w),
// i.e. about the shape's own axes) at x, in normalised units: s^2 (J^T J)^-1 from Jets over
// the same residual the solvers minimise. Directions the data leave flat get a huge variance
// (eigenvalues floored), which the caller flags.
Eigen::Matrix<double, 14, 14> covariance_at(const detail::Problem& pr, const detail::Params& x) {
  using Jet = ceres::Jet<double, 14>;
  Jet s[8], c[3], w[3], qw[4], q0[4], q[4];
  for (int i = 0; i < 8; ++i) s[i] = Jet(x.shape[i], i);
  for (int i = 0; i < 3; ++i) c[i] = Jet(x.centre[i], 8 + i), w[i] = Jet(0.0, 11 + i);
  ceres::AngleAxisToQuaternion(w, qw);
  for (int i = 0; i < 4; ++i) q0[i] = Jet(x.quat[i]);
  ceres::QuaternionProduct(q0, qw, q);
  Eigen::Matrix<double, 14, 14> JtJ = Eigen::Matrix<double, 14, 14>::Zero();
  double ss = 0;
  for (std::size_t i = 0; i < pr.points.size(); ++i) {
    const Jet r = detail::problem_residual(pr, i, s, c, q);
    ss += r.a * r.a;
    JtJ.selfadjointView<Eigen::Lower>().rankUpdate(r.v);
  }
  const double n = static_cast<double>(pr.points.size());
  const double s2 = ss / std::max(n - 14.0, 1.0);
  JtJ = JtJ.selfadjointView<Eigen::Lower>();
  // Jacobi scaling, then an eigen-inverse with the tiny eigenvalues floored.
  Eigen::Matrix<double, 14, 1> d;
  for (int i = 0; i < 14; ++i) d[i] = JtJ(i, i) > 0 ? 1.0 / std::sqrt(JtJ(i, i)) : 1.0;
  const Eigen::Matrix<double, 14, 14> A = d.asDiagonal() * JtJ * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 14, 14>> eig(A);
  Eigen::Matrix<double, 14, 1> inv = eig.eigenvalues();
  const double lmax = inv.maxCoeff();
  for (int i = 0; i < 14; ++i) inv[i] = 1.0 / std::max(inv[i], 1e-16 * lmax);
  const Eigen::Matrix<double, 14, 14> Ainv = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  return s2 * d.asDiagonal() * Ainv * d.asDiagonal();
}

detail::SolveOutcome run_solver(Solver s, const detail::Problem& pr, const detail::Params& x0) {
  return s == Solver::Ceres ? detail::solve_ceres(pr, x0) : detail::solve_ipopt(pr, x0);
}

// Big clouds (docs/fit.md, "Big clouds"): the final solve on a voxel-grid subsample of
// subsample_start points, doubled (each solve starting from the last) until the fitted
// surface moves by less than subsample_tolerance between two sizes: the RMS change of the
// points' signed radial distances (a change of the surface where the data are, blind to
// the rotations a symmetric grain leaves free). `used` receives the last subsample rotated
// into the start frame R0, `used_u` the same points unrotated.
detail::SolveOutcome solve_growing(std::span<const Vec3> u, const Mat3& R0, detail::Problem& pr,
                                   const detail::Params& x0, const FitOptions& opt, std::vector<Vec3>& used,
                                   std::vector<Vec3>& used_u) {
  std::size_t m = std::max<std::size_t>(opt.subsample_start, 100);
  detail::SolveOutcome last;
  bool have = false;
  for (;;) {
    // Within a factor 2 of every point: solve on all of them.
    const bool all = 2 * m >= u.size();
    std::vector<Vec3> sub_u;
    if (all) {
      sub_u.assign(u.begin(), u.end());
    } else {
      for (std::size_t i : io::voxel_grid_subsample(u, m)) sub_u.push_back(u[i]);
    }
    std::vector<Vec3> sub = rotate_all(sub_u, R0);
    pr.points = sub;
    const detail::SolveOutcome next = run_solver(opt.solver, pr, have ? last.params : x0);
    if (!std::isfinite(next.cost)) throw FitError("the final solve ended at a non-finite cost: " + next.status);
    bool settled = false;
    if (have) {
      double ss = 0;
      for (const Vec3& p : sub) {
        const auto& a = next.params;
        const auto& b = last.params;
        const double ra = detail::point_residual(a.shape.data(), a.centre.data(), a.quat.data(), p.data(), Objective::Radial);
        const double rb = detail::point_residual(b.shape.data(), b.centre.data(), b.quat.data(), p.data(), Objective::Radial);
        ss += (ra - rb) * (ra - rb);
      }
      settled = std::sqrt(ss / static_cast<double>(sub.size())) <= opt.subsample_tolerance;
    }
    last = next, have = true;
    used = std::move(sub), used_u = std::move(sub_u);
    if (settled || all) break;
    m *= 2;
  }
  pr.points = used;
  return last;
}

// Parameters x expressed in the start frame `from` (points R_from^T p) re-expressed in the
// start frame `to`: the same posed shape.
detail::Params change_frame(const detail::Params& x, const Mat3& from, const Mat3& to) {
  const Mat3 T = to.transpose() * from;
  detail::Params y = x;
  const Vec3 c = T * Vec3(x.centre[0], x.centre[1], x.centre[2]);
  const Quat q = (Quat(T) * Quat(x.quat[0], x.quat[1], x.quat[2], x.quat[3])).normalized();
  y.centre = {c[0], c[1], c[2]};
  const double sg = q.w() < 0 ? -1.0 : 1.0;
  y.quat = {sg * q.w(), sg * q.x(), sg * q.y(), sg * q.z()};
  return y;
}

// The closest surface points (fit frame) of the points `pts` (fit frame) on the posed shape
// x and their signed true distances (global: SurfaceDistance); returns mean rho(d^2).
double closest_points(const detail::Params& x, std::span<const Vec3> pts, const detail::LossFn& loss,
                      std::vector<Vec3>& feet, std::vector<double>& d) {
  const auto& xs = x.shape;
  const SurfaceDistance dist(PolySuperellipsoid({xs[0], xs[1], xs[2], xs[3], xs[4], xs[5]}, xs[6], xs[7]));
  const Mat3 R = Quat(x.quat[0], x.quat[1], x.quat[2], x.quat[3]).normalized().toRotationMatrix();
  const Vec3 c(x.centre[0], x.centre[1], x.centre[2]);
  feet.resize(pts.size());
  d.resize(pts.size());
  double sum = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Vec3 foot;
    d[i] = dist(R.transpose() * (pts[i] - c), nullptr, &foot);
    feet[i] = c + R * foot;
    sum += loss.rho(d[i] * d[i]);
  }
  return sum / static_cast<double>(pts.size());
}

// The exact stage: minimise the TRUE distance. For the closest surface point x*_i of point i
// (held fixed in the fit frame) and its signed distance d_i, the residual
// d_i + r_distance(x*_i; params) equals the true distance at the current parameters and has
// its gradient there (envelope theorem: moving x* along the surface changes the distance
// only to second order), so solving it is a Gauss-Newton step on the true distance. Then new
// closest points, until the true cost stops falling; a step that raises it is halved, twice.
// `feet` and `offs` receive the final closest points and distances (for the covariance).
detail::SolveOutcome exact_distance_stage(Solver solver, const detail::Problem& pd, const detail::SolveOutcome& start,
                                          int max_iterations, double tolerance, std::vector<Vec3>& feet,
                                          std::vector<double>& offs, int& updates) {
  constexpr int kMaxUpdates = 16;
  constexpr double kStall = 1e-3;  // relative fall of the true cost that ends the stage
  detail::SolveOutcome best = start;
  best.cost = closest_points(best.params, pd.points, pd.loss, feet, offs);
  updates = 0;
  bool stalled = false;
  std::vector<Vec3> f2;
  std::vector<double> d2;
  for (int it = 0; it < kMaxUpdates && !stalled; ++it) {
    detail::Problem pf = pd;
    pf.points = feet;
    pf.offsets = offs;
    // Each solve is one (nonlinear) Gauss-Newton step on the true distance; the stage's own
    // loop, not the inner solve's tolerance, decides convergence.
    pf.max_iterations = std::min(max_iterations, 30);
    pf.tolerance = std::max(tolerance, 1e-8);
    detail::SolveOutcome o = run_solver(solver, pf, best.params);
    if (!std::isfinite(o.cost)) break;
    double c2 = closest_points(o.params, pd.points, pd.loss, f2, d2);
    for (int half = 0; half < 2 && !(c2 < best.cost); ++half) {
      detail::Params& x = o.params;
      for (int i = 0; i < 8; ++i) x.shape[i] = 0.5 * (x.shape[i] + best.params.shape[i]);
      for (int i = 0; i < 3; ++i) x.centre[i] = 0.5 * (x.centre[i] + best.params.centre[i]);
      const Quat qa(best.params.quat[0], best.params.quat[1], best.params.quat[2], best.params.quat[3]);
      const Quat qb(x.quat[0], x.quat[1], x.quat[2], x.quat[3]);
      const Quat qh = qa.slerp(0.5, qb).normalized();
      x.quat = {qh.w(), qh.x(), qh.y(), qh.z()};
      c2 = closest_points(o.params, pd.points, pd.loss, f2, d2);
    }
    if (!(c2 < best.cost)) {
      stalled = true;
      break;
    }
    stalled = c2 > best.cost * (1 - kStall);
    o.cost = c2;
    best = o;
    feet.swap(f2);
    offs.swap(d2);
    ++updates;
  }
  // Converged: the true cost stopped falling within the update budget.
  best.converged = stalled;
  return best;
}

// Screening for the distance stage: every axis assignment x exponent starts in
// {0.3, 1, 1.7}^2 (blocky, ellipsoidal, pinched, and the mixtures: flat slabs want a blocky
// e2 with a rounded e1, which a start at e = 1 does not reach), each solved with the
// first-order distance on a small subsample with a loose budget. Returns the best few
// distinct optima, in the frame `to`, best first.
std::vector<detail::Params> distance_screening(std::span<const Vec3> u, const Mat3& axes, const detail::Problem& base,
                                               const FitOptions& opt, const Mat3& to) {
  constexpr std::size_t kPoints = 400;
  constexpr int kKeep = 2;
  const double e_starts[3] = {0.3, 1.0, 1.7};
  const std::vector<Vec3> small = stride_subsample(u, std::min(kPoints, opt.screening_points));
  struct Cand {
    double cost;
    detail::Params x;
  };
  std::vector<Cand> cands;
  for (int k = 0; k < opt.starts; ++k) {
    const Mat3 Rk = start_frame(axes, k);
    const std::vector<Vec3> v = rotate_all(small, Rk);
    detail::Problem pr = base;
    pr.objective = Objective::Distance;
    pr.points = v;
    pr.max_iterations = std::min(opt.max_iterations, 50);
    pr.tolerance = std::max(opt.tolerance, 1e-6);
    const detail::Params x_pca = initial_params(v, pr);
    for (double e1 : e_starts)
      for (double e2 : e_starts) {
        detail::Params x0 = x_pca;
        x0.shape[6] = std::clamp(e1, pr.lower[6], pr.upper[6]);
        x0.shape[7] = std::clamp(e2, pr.lower[7], pr.upper[7]);
        const detail::SolveOutcome o = run_solver(opt.solver, pr, x0);
        if (std::isfinite(o.cost)) cands.push_back({o.cost, change_frame(o.params, Rk, to)});
      }
  }
  std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.cost < b.cost; });
  std::vector<detail::Params> out;
  for (const Cand& c : cands) {
    // Distinct: the same minimum is reached from many starts (and in relabelled forms, which
    // the cost cannot tell apart); a cost within 1e-6 relative of one kept is the same.
    bool seen = false;
    for (const Cand& d : cands) {
      if (&d == &c) break;
      if (std::abs(d.cost - c.cost) <= 1e-6 * c.cost) seen = true;
    }
    if (seen) continue;
    out.push_back(c.x);
    if (static_cast<int>(out.size()) == kKeep) break;
  }
  return out;
}

}  // namespace

double detail::mean_cost(const Problem& pr, const Params& x) {
  double sum = 0;
  for (std::size_t i = 0; i < pr.points.size(); ++i) {
    const double r = problem_residual(pr, i, x.shape.data(), x.centre.data(), x.quat.data());
    sum += pr.loss.rho(r * r);
  }
  return sum / static_cast<double>(pr.points.size());
}

namespace {

FitResult fit_impl(std::span<const Vec3> points, const FitOptions& opt, std::optional<double> mesh_vol,
                   std::optional<double> known_hull) {
  const auto t0 = Clock::now();
  opt.validate();
  if (points.size() < 10)
    throw FitError("only " + std::to_string(points.size()) + " points; a fit needs at least 10");
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) {
      std::ostringstream s;
      s << "point " << i << " is not finite (" << points[i].transpose() << ")";
      throw FitError(s.str());
    }

  // Centre and scale: real scans sit hundreds of metres from the origin or come in mm, and
  // both the solver's tolerances and the power functions want order-one numbers.
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  double ms = 0;
  for (const Vec3& p : points) ms += (p - centroid).squaredNorm();
  const double scale = std::sqrt(ms / static_cast<double>(points.size()));
  if (!(scale > 0)) throw FitError("all points coincide");
  std::vector<Vec3> u;
  u.reserve(points.size());
  for (const Vec3& p : points) u.push_back((p - centroid) / scale);

  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : u) cov += p * p.transpose();
  cov /= static_cast<double>(u.size());
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  const Vec3 ev = eig.eigenvalues();  // ascending
  if (ev[1] < 1e-10 * ev[2]) throw FitError("points are collinear (they span no volume)");
  if (ev[0] < 1e-10 * ev[2]) throw FitError("points are coplanar (they span no volume)");
  Mat3 axes;  // descending variance
  for (int i = 0; i < 3; ++i) axes.col(i) = eig.eigenvectors().col(2 - i);

  detail::Problem base;
  // The distance objective starts from the radial fit: screening and the first final solve
  // are radial, then the distance stage (below).
  base.objective = opt.objective == Objective::Distance ? Objective::Radial : opt.objective;
  base.loss.kind = opt.loss;
  base.loss.a = opt.objective == Objective::InsideOutside ? 2.0 * opt.loss_scale : opt.loss_scale;
  for (int i = 0; i < 6; ++i) base.lower[i] = opt.radius_floor, base.upper[i] = kRadiusUpper;
  for (int i = 6; i < 8; ++i) base.lower[i] = opt.e_min, base.upper[i] = opt.e_max;
  base.threads = opt.threads;

  // Screening: every start on a subsample with a loose budget; keep the lowest cost.
  const std::vector<Vec3> screen = stride_subsample(u, opt.screening_points);
  int best_k = -1;
  detail::SolveOutcome best;
  for (int k = 0; k < opt.starts; ++k) {
    const Mat3 R0 = start_frame(axes, k);
    const std::vector<Vec3> v = rotate_all(screen, R0);
    detail::Problem pr = base;
    pr.points = v;
    pr.max_iterations = std::min(opt.max_iterations, 50);
    pr.tolerance = std::max(opt.tolerance, 1e-6);
    const detail::Params x0 = initial_params(v, pr);
    detail::SolveOutcome o = run_solver(opt.solver, pr, x0);
    if (!std::isfinite(o.cost)) continue;
    if (best_k < 0 || o.cost < best.cost) best = o, best_k = k;
  }
  if (best_k < 0) throw FitError("the solver failed from every start (non-finite cost)");

  // Final solve from the best start on all points (or the requested subsample).
  const Mat3 R0 = start_frame(axes, best_k);
  detail::Problem pr = base;
  pr.max_iterations = opt.max_iterations;
  pr.tolerance = opt.tolerance;
  // A big cloud solves on a grown subsample (`grown`); its true distances are then compared on
  // that subsample and reported over every point.
  const bool grown = opt.max_points == 0 && opt.subsample_above > 0 && u.size() > opt.subsample_above;
  std::vector<Vec3> used, used_u;
  detail::SolveOutcome fin;
  if (grown) {
    fin = solve_growing(u, R0, pr, best.params, opt, used, used_u);
  } else {
    used = rotate_all(stride_subsample(u, opt.max_points), R0);
    pr.points = used;
    fin = run_solver(opt.solver, pr, best.params);
  }
  if (!std::isfinite(fin.cost)) throw FitError("the final solve ended at a non-finite cost: " + fin.status);

  // The distance stage: from the radial optimum, minimise the first-order true distance;
  // keep whichever of the two is closer in TRUE distance over all points (the first-order
  // residual is a model of it, not it). The winner's statistics are the report's.
  auto stats_of = [&](const detail::Params& x, std::vector<double>* each) {
    const auto& xs = x.shape;
    const PolySuperellipsoid sh({xs[0], xs[1], xs[2], xs[3], xs[4], xs[5]}, xs[6], xs[7]);
    const Quat q = Quat(R0) * Quat(x.quat[0], x.quat[1], x.quat[2], x.quat[3]);
    return distance_stats(sh, R0 * Vec3(x.centre[0], x.centre[1], x.centre[2]), q,
                          grown ? std::span<const Vec3>(used_u) : std::span<const Vec3>(u), each);
  };
  std::optional<DistanceStats> stage_stats;
  std::vector<double> stage_each;
  std::optional<double> radial_rms;
  bool stage_kept = false;
  std::vector<Vec3> feet;      // the exact stage's closest points and true distances
  std::vector<double> feet_d;  // (for the covariance of its result)
  int exact_updates = 0;
  if (opt.objective == Objective::Distance) {
    detail::Problem pd = pr;
    pd.objective = Objective::Distance;
    // The first-order optimum is only the exact stage's start: a loose budget suffices.
    pd.max_iterations = std::min(opt.max_iterations, 50);
    pd.tolerance = std::max(opt.tolerance, 1e-6);
    // The first-order true distance has many local minima on real stones (flat faces or
    // rounded ones, which octant holds the centre), and the radial optimum usually lies in
    // the wrong basin: from it the stage stops far above the best minimum. So the stage
    // starts from the radial optimum AND from the best of a screening of every axis
    // assignment x a grid of exponent starts on a small subsample; the lowest cost wins.
    detail::SolveOutcome fd = run_solver(opt.solver, pd, fin.params);
    for (const detail::Params& x0 : distance_screening(u, axes, base, opt, R0)) {
      const detail::SolveOutcome o = run_solver(opt.solver, pd, x0);
      if (std::isfinite(o.cost) && !(o.cost >= fd.cost)) fd = o;
    }
    if (std::isfinite(fd.cost)) fd = exact_distance_stage(opt.solver, pd, fd, opt.max_iterations, opt.tolerance, feet, feet_d, exact_updates);
    std::vector<double> each_r, each_d;
    const DistanceStats sr = stats_of(fin.params, &each_r);
    radial_rms = sr.rms * scale;
    stage_stats = sr, stage_each = std::move(each_r);
    if (std::isfinite(fd.cost)) {
      const DistanceStats sd = stats_of(fd.params, &each_d);
      if (sd.rms <= sr.rms) fin = fd, stage_stats = sd, stage_each = std::move(each_d), stage_kept = true;
    }
  }

  const auto t_solved = Clock::now();
  const auto& xs = fin.params.shape;
  FitResult res;
  const PolySuperellipsoid shape_n({xs[0], xs[1], xs[2], xs[3], xs[4], xs[5]}, xs[6], xs[7]);
  res.shape = PolySuperellipsoid({xs[0] * scale, xs[1] * scale, xs[2] * scale, xs[3] * scale, xs[4] * scale,
                                  xs[5] * scale},
                                 xs[6], xs[7]);
  const Vec3 c_start(fin.params.centre[0], fin.params.centre[1], fin.params.centre[2]);
  const Quat q_start(fin.params.quat[0], fin.params.quat[1], fin.params.quat[2], fin.params.quat[3]);
  const Quat q_n = (Quat(R0) * q_start).normalized();
  const Vec3 c_n = R0 * c_start;
  res.centre = centroid + scale * c_n;
  res.orientation = q_n.w() < 0 ? Quat(-q_n.coeffs()) : q_n;

  FitReport& rep = res.report;
  rep.solver = to_string(opt.solver);
  rep.objective = to_string(opt.objective);
  rep.loss = to_string(opt.loss);
  rep.status = stage_kept ? "true distance after " + std::to_string(exact_updates) +
                                " closest-point updates; last solve " + fin.status
                          : fin.status;
  rep.converged = fin.converged;
  rep.iterations = fin.iterations;
  rep.starts = opt.starts;
  rep.final_cost = fin.cost;
  rep.n_points = points.size();
  rep.solve_points = used.size();
  // A grown subsample's statistics are the subsample's: the report measures every point.
  if (grown) stage_stats.reset();
  rep.radial_rms_distance = radial_rms;
  rep.distance_stage_kept = stage_kept;
  std::vector<double> dist_each;
  const DistanceStats ds = stage_stats ? *stage_stats : distance_stats(shape_n, c_n, q_n, u, &dist_each);
  if (stage_stats) dist_each = std::move(stage_each);
  const double volume = mass_properties(res.shape).volume;
  rep.fitted_volume = volume;
  rep.equivalent_radius = std::cbrt(3.0 * volume / (4.0 * M_PI));
  // The scan's own size: its mesh volume for a closed mesh, else its points' convex hull.
  // With a robust loss the points include outliers by assumption, and a hull would be
  // theirs: the cloud's size is then the hull of the inliers (within 5 loss scales).
  const double s3 = scale * scale * scale;
  auto hull_of = [&](const std::vector<Vec3>& pts) {
    try {
      return morphology::convex_hull_volume(pts) * s3;
    } catch (const std::exception& e) {
      throw FitError(std::string("the points' convex hull is degenerate: ") + e.what());
    }
  };
  rep.hull_volume = known_hull && *known_hull > 0 ? *known_hull : hull_of(u);
  std::vector<Vec3> inliers;
  if (opt.loss != Loss::None) {
    for (std::size_t i = 0; i < u.size(); ++i)
      if (dist_each[i] <= 5.0 * opt.loss_scale) inliers.push_back(u[i]);
  }
  if (mesh_vol && *mesh_vol > 0) {
    rep.mesh_volume = *mesh_vol;
    rep.scan_volume = *mesh_vol;
    rep.scan_volume_source = "closed mesh";
  } else if (opt.loss != Loss::None && inliers.size() >= 10) {
    rep.scan_volume = hull_of(inliers);
    rep.scan_volume_source = "convex hull of inliers";
  } else {
    rep.scan_volume = *rep.hull_volume;
    rep.scan_volume_source = "convex hull";
  }
  const std::vector<Vec3>& own = rep.scan_volume_source == "convex hull of inliers" ? inliers : u;
  rep.scan_equivalent_radius = std::cbrt(3.0 * rep.scan_volume / (4.0 * M_PI));
  rep.rms_distance = ds.rms * scale;
  rep.max_distance = ds.max * scale;
  rep.max_distance_index = ds.argmax;
  rep.distance_accuracy = ds.accuracy * scale;
  rep.rms_relative = rep.rms_distance / rep.scan_equivalent_radius;
  rep.max_relative = rep.max_distance / rep.scan_equivalent_radius;
  rep.euler_zyx_deg = euler_zyx_deg(res.orientation);

  // Orientation sensitivity: rotate the fitted shape by +-delta about each of its own axes
  // and see how much the radial residuals change. The mean of the two changes in mean r^2
  // is delta^2 * mean(g^2) to second order (the first-order terms cancel, also away from the
  // radial optimum, e.g. after an inside-outside fit), so sqrt(change)/delta is the RMS rate
  // at which the distances change per radian of rotation.
  {
    detail::Problem chk = base;
    chk.objective = Objective::Radial;
    chk.loss.kind = Loss::None;
    chk.points = used;
    const double c0 = detail::mean_cost(chk, fin.params);
    const double delta = 0.02;
    const double r_eq_n = rep.equivalent_radius / scale;
    const char* names[3] = {"x", "y", "z"};
    std::string ill;
    for (int a = 0; a < 3; ++a) {
      Vec3 axis = Vec3::Zero();
      axis[a] = 1;
      double change = 0;
      for (double sign : {-1.0, 1.0}) {
        const Quat qr = q_start * Quat(Eigen::AngleAxisd(sign * delta, axis));
        detail::Params xr = fin.params;
        xr.quat = {qr.w(), qr.x(), qr.y(), qr.z()};
        change += 0.5 * (detail::mean_cost(chk, xr) - c0);
      }
      const double rate = std::sqrt(std::max(change, 0.0)) / delta;
      if (rate < kIllPosedSensitivity * r_eq_n) ill += ill.empty() ? names[a] : std::string(", ") + names[a];
    }
    if (!ill.empty()) {
      rep.orientation_ill_posed = true;
      rep.notes.push_back("orientation ill-posed about shape axis " + ill +
                          " (the grain is nearly symmetric about it; the rotation there is arbitrary)");
    }
  }
  // Uncertainty of each parameter, for the objective of the result.
  {
    detail::Problem pc = pr;
    pc.objective = stage_kept ? Objective::Distance : base.objective;
    if (stage_kept && !feet.empty()) pc.points = feet, pc.offsets = feet_d;
    const Eigen::Matrix<double, 14, 14> C = covariance_at(pc, fin.params);
    rep.std_errors.assign(14, 0.0);
    for (int i = 0; i < 8; ++i) rep.std_errors[i] = std::sqrt(std::max(C(i, i), 0.0)) * (i < 6 ? scale : 1.0);
    const Mat3 Cc = R0 * C.block<3, 3>(8, 8) * R0.transpose();  // centre in the input frame
    for (int i = 0; i < 3; ++i) rep.std_errors[8 + i] = std::sqrt(std::max(Cc(i, i), 0.0)) * scale;
    for (int i = 0; i < 3; ++i) rep.std_errors[11 + i] = std::sqrt(std::max(C(11 + i, 11 + i), 0.0));
    const double size = rep.scan_equivalent_radius;
    const auto& nm = parameter_names();
    auto fmt = [](double v) {
      std::ostringstream o;
      o.precision(3);
      o << v;
      return o.str();
    };
    for (int i = 0; i < 14; ++i) {
      const double se = rep.std_errors[i];
      const bool length = i < 6 || (i >= 8 && i < 11);
      const double limit = length ? 0.25 * size : i < 8 ? 0.5 : 0.1;
      if (i == 6 || i == 7) {
        const double e = xs[i];
        if (e <= opt.e_min + 1e-6 || e >= opt.e_max - 1e-6) {
          rep.undetermined.push_back(std::string(nm[i]) + ": on its bound (the data want it beyond)");
          continue;
        }
      }
      if (!(se <= limit))
        rep.undetermined.push_back(std::string(nm[i]) + ": standard error " + fmt(se) +
                                   (length ? " (more than a quarter of the grain's size)"
                                           : i < 8 ? " (more than 0.5)" : " rad (the grain is nearly symmetric about it)"));
    }
  }
  const char* enames[2] = {"e1", "e2"};
  for (int i = 0; i < 2; ++i) {
    const double e = xs[6 + i];
    if (e <= opt.e_min + 1e-6)
      rep.notes.push_back(std::string(enames[i]) + " at its lower bound " + std::to_string(opt.e_min));
    if (e >= opt.e_max - 1e-6)
      rep.notes.push_back(std::string(enames[i]) + " at its upper bound " + std::to_string(opt.e_max));
  }
  for (int i = 0; i < 6; ++i)
    if (xs[i] <= opt.radius_floor * 1.0001) rep.notes.push_back("a radius sits at the floor (points may miss a side)");
  if (!fin.converged) rep.notes.push_back("solver did not report convergence: " + fin.status);

  // Plausibility gate: the fit against the scan's own volume and extents along the fitted
  // axes (normalised units). A radius may exceed the points' reach on its side (a partial
  // scan's missing side), so radii are bounded by the whole span, spans and volume both ways.
  {
    const double k = opt.plausible_factor;
    std::vector<std::string> why;
    auto num = [](double v) {
      std::ostringstream o;
      o.precision(4);
      o << v;
      return o.str();
    };
    const double vr = volume / rep.scan_volume;
    if (vr > k || vr < 1.0 / k)
      why.push_back("fitted volume " + num(volume) + " is " + num(vr) + " x the scan's " + rep.scan_volume_source +
                    " volume " + num(rep.scan_volume));
    const Mat3 Rn = q_n.toRotationMatrix();
    const char* axis[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      double lo = 1e300, hi = -1e300;
      for (const Vec3& p : own) {
        const double t = Rn.col(a).dot(p - c_n);
        lo = std::min(lo, t), hi = std::max(hi, t);
      }
      const double span = (hi - lo) * scale;
      const double rp = res.shape.radius(static_cast<Radius>(2 * a)), rm = res.shape.radius(static_cast<Radius>(2 * a + 1));
      const double fspan = rp + rm;
      if (fspan > k * span || fspan < span / k)
        why.push_back("fitted extent along " + std::string(axis[a]) + " " + num(fspan) + " against the scan's " +
                      num(span));
      for (int sgn = 0; sgn < 2; ++sgn) {
        const double r = sgn ? rm : rp;
        if (r > k * span)
          why.push_back("r" + std::string(axis[a]) + (sgn ? "-" : "+") + " = " + num(r) + " exceeds " + num(k) +
                        " x the scan's extent " + num(span) + " along that axis");
      }
    }
    for (std::size_t i = 0; i < why.size(); ++i) {
      if (i) rep.implausible += "; ";
      rep.implausible += why[i];
    }
  }
  rep.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  rep.solve_time_s = std::chrono::duration<double>(t_solved - t0).count();
  if (!rep.implausible.empty() && opt.reject_implausible)
    throw ImplausibleFit("implausible fit (" + rep.objective + " objective): " + rep.implausible, res);
  return res;
}

}  // namespace

FitResult fit_points(std::span<const Vec3> points, const FitOptions& options) {
  return fit_impl(points, options, std::nullopt, std::nullopt);
}

FitResult fit_scan(const io::Scan& scan, const FitOptions& options, std::optional<double> hull_volume) {
  std::optional<double> mv;
  if (scan.closed && !scan.triangles.empty()) mv = std::abs(mesh_volume(scan.points, scan.triangles));
  try {
    FitResult r = fit_impl(scan.points, options, mv, hull_volume);
    r.centre += scan.offset;
    return r;
  } catch (ImplausibleFit& e) {
    e.result.centre += scan.offset;
    throw;
  }
}

}  // namespace grains::fit
