// Hard cases of the fit, the two solvers' agreement, the distance report, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "fit/dense_distance.h"
#include "fit/fit_compare.h"
#include "grains/fit/fit.h"
#include "grains/fit/sample.h"
#include "grains/io/scan.h"

using namespace grains;
using namespace grains::fit;

namespace {

const Eigen::Quaterniond kPose(Eigen::AngleAxisd(0.9, Vec3(0.3, -0.5, 0.8).normalized()));
const Vec3 kCentre(2.0, -1.0, 0.5);

std::vector<Vec3> sample(const PolySuperellipsoid& s, std::size_t n, double noise = 0, std::uint64_t seed = 3) {
  SampleOptions o;
  o.n = n;
  o.noise = noise;
  o.seed = seed;
  return sample_surface(s, kCentre, kPose, o);
}

std::string error_of(const std::vector<Vec3>& pts) {
  try {
    fit_points(pts);
  } catch (const FitError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FitHard, NearSphereConvergesAndSaysOrientationIllPosed) {
  const auto s = PolySuperellipsoid({1.0, 1.0, 1.0, 1.0, 1.002, 1.002}, 1.0, 1.0);
  const FitResult f = fit_points(sample(s, 1000, 0.005));
  EXPECT_TRUE(f.report.orientation_ill_posed);
  // ... and the uncertainty says which rotations the data leave free.
  bool free_rotation = false;
  for (const auto& u : f.report.undetermined) free_rotation |= u.rfind("w", 0) == 0;
  EXPECT_TRUE(free_rotation) << ::testing::PrintToString(f.report.undetermined);
  for (double r : f.shape.radii()) EXPECT_NEAR(r, 1.0, 0.02);
  EXPECT_LT(f.report.rms_relative, 0.01);
  EXPECT_FALSE(f.report.notes.empty());
}

TEST(FitHard, FlatDiscNeedleAndBounds) {
  struct Case {
    const char* name;
    PolySuperellipsoid s;
    double e_tol;
  };
  const std::vector<Case> cases = {
      {"flat disc", PolySuperellipsoid({1.5, 1.5, 1.2, 1.2, 0.15, 0.15}, 1.0, 0.6), 0.05},
      {"needle 1:8", PolySuperellipsoid({1.6, 1.6, 0.2, 0.2, 0.23, 0.23}, 0.8, 1.2), 0.05},
      {"box-like e1 low", PolySuperellipsoid({1.2, 1.0, 0.8, 0.9, 0.6, 0.5}, 0.15, 0.5), 0.05},
      {"sharp e2 high", PolySuperellipsoid({1.2, 1.0, 0.8, 0.9, 0.6, 0.5}, 0.6, 1.85), 0.05},
      {"both extremes", PolySuperellipsoid({1.2, 1.0, 0.8, 0.9, 0.6, 0.5}, 1.85, 0.15), 0.05},
  };
  FitOptions radial;
  radial.objective = Objective::Radial;  // exact points: the radial optimum is the shape
  for (const auto& c : cases) {
    const FitResult f = fit_points(sample(c.s, 2000), radial);
    const auto cmp = fit_test::compare(c.s, kCentre, kPose, f);
    EXPECT_LT(cmp.max_radius_rel, 0.02) << c.name << ": " << cmp.describe();
    EXPECT_LT(cmp.e1_err, c.e_tol) << c.name << ": " << cmp.describe();
    EXPECT_LT(cmp.e2_err, c.e_tol) << c.name << ": " << cmp.describe();
    EXPECT_LT(f.report.rms_relative, 0.005) << c.name;
  }
}

TEST(FitHard, ThirtyPoints) {
  const auto s = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2);
  const FitResult f = fit_points(sample(s, 30));
  const auto cmp = fit_test::compare(s, kCentre, kPose, f);
  EXPECT_LT(cmp.max_radius_rel, 0.05) << cmp.describe();
  EXPECT_LT(f.report.rms_relative, 0.01);
}

TEST(FitHard, HalfTheSurfaceMissing) {
  // The missing side's radius is unobservable for a poly-superellipsoid: check the kept side.
  const auto s = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.5}, 0.7, 1.2);
  SampleOptions o;
  o.n = 2000;
  o.missing = 0.5;
  o.view = Vec3(0, 0, 1);
  const auto pts = sample_surface(s, kCentre, Eigen::Quaterniond::Identity(), o);
  // The missing side is free: the fit may put a radius far beyond the points there, which
  // the plausibility gate rejects by default (checked below).
  FitOptions fo;
  fo.reject_implausible = false;
  const FitResult f = fit_points(pts, fo);
  EXPECT_LT(f.report.rms_relative, 0.005);
  EXPECT_NE(f.report.implausible.find("extent"), std::string::npos) << f.report.implausible;
  EXPECT_THROW(fit_points(pts), ImplausibleFit);
  // Map the fit into the true frame and check the surface points of the kept half.
  double worst = 0;
  const Mat3 R = f.orientation.toRotationMatrix();
  const SurfaceDistance dist(f.shape);
  for (int i = 0; i < 200; ++i) {
    const double th = 2 * M_PI * i / 200.0, ph = 0.1 + 1.3 * ((i * 37) % 200) / 200.0;  // z > 0 side
    const Vec3 x_true = s.surface_point(th, ph) + kCentre;
    const Vec3 local = R.transpose() * (x_true - f.centre);
    worst = std::max(worst, std::abs(dist(local)));
  }
  EXPECT_LT(worst / s.mean_radius(), 0.02);
}

TEST(FitHard, FivePercentOutliersWithRobustLoss) {
  const auto s = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2);
  SampleOptions o;
  o.n = 2000;
  o.noise = 0.005;
  o.outliers = 0.05;
  const auto pts = sample_surface(s, kCentre, kPose, o);
  FitOptions fo;
  fo.loss = Loss::Cauchy;
  fo.objective = Objective::Radial;
  const FitResult f = fit_points(pts, fo);
  const auto cmp = fit_test::compare(s, kCentre, kPose, f);
  EXPECT_LT(cmp.max_radius_rel, 0.03) << cmp.describe();
  EXPECT_LT(cmp.e1_err, 0.1) << cmp.describe();
  EXPECT_LT(cmp.e2_err, 0.1) << cmp.describe();
  // Without the robust loss the outliers pull the fit off: the robust one is better.
  // (Its hull is the outliers' box: without a robust loss the gate calls the fit implausible.)
  FitOptions plain_opt;
  plain_opt.reject_implausible = false;
  plain_opt.objective = Objective::Radial;
  const FitResult plain = fit_points(pts, plain_opt);
  EXPECT_FALSE(plain.report.implausible.empty());
  EXPECT_EQ(f.report.scan_volume_source, "convex hull of inliers");
  EXPECT_GT(fit_test::compare(s, kCentre, kPose, plain).max_radius_rel, cmp.max_radius_rel);
}

TEST(FitHard, InsideOutsideObjectiveRecoversExactShape) {
  const auto s = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2);
  FitOptions fo;
  fo.objective = Objective::InsideOutside;
  const FitResult f = fit_points(sample(s, 1500), fo);
  const auto cmp = fit_test::compare(s, kCentre, kPose, f);
  EXPECT_LT(cmp.max_radius_rel, 0.01) << cmp.describe();
  EXPECT_LT(cmp.e1_err, 0.03) << cmp.describe();
  EXPECT_EQ(f.report.objective, "inside-outside");
}

TEST(FitSolvers, CeresAndIpoptReachTheSameOptimum) {
  const auto s = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2);
  const auto pts = sample(s, 1500, 0.01);
  for (Objective obj : {Objective::Distance, Objective::Radial, Objective::InsideOutside}) {
    SCOPED_TRACE(to_string(obj));
    FitOptions a, b;
    a.objective = b.objective = obj;
    b.solver = Solver::Ipopt;
    const FitResult fa = fit_points(pts, a), fb = fit_points(pts, b);
    EXPECT_TRUE(fb.report.converged) << fb.report.status;
    EXPECT_EQ(fb.report.solver, "ipopt");
    EXPECT_NEAR(fa.report.final_cost, fb.report.final_cost, 1e-6 * fa.report.final_cost + 1e-14);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(fa.shape.radii()[i], fb.shape.radii()[i], 1e-3) << i;
    EXPECT_NEAR(fa.shape.e1(), fb.shape.e1(), 1e-3);
    EXPECT_NEAR(fa.shape.e2(), fb.shape.e2(), 1e-3);
    EXPECT_LT((fa.centre - fb.centre).norm(), 1e-3);
    EXPECT_LT(fa.orientation.angularDistance(fb.orientation), 1e-3);
    EXPECT_NEAR(fa.report.rms_distance, fb.report.rms_distance, 1e-5);
  }
}

TEST(FitSolvers, BoundsAreRespected) {
  // A true e beyond the bound: the fit stops at the bound and says so.
  const auto s = PolySuperellipsoid({1.2, 1.0, 0.8, 0.9, 0.6, 0.5}, 0.6, 1.95);
  const auto pts = sample(s, 1000);
  for (Solver sv : {Solver::Ceres, Solver::Ipopt}) {
    FitOptions fo;
    fo.solver = sv;
    fo.e_max = 1.8;
    fo.objective = Objective::Radial;
    const FitResult f = fit_points(pts, fo);
    EXPECT_LE(f.shape.e2(), 1.8 + 1e-9);
    EXPECT_GT(f.shape.e2(), 1.79);
    bool noted = false;
    for (const auto& n : f.report.notes) noted |= n.find("e2 at its upper bound") != std::string::npos;
    EXPECT_TRUE(noted) << to_string(sv);
    bool flagged = false;
    for (const auto& u : f.report.undetermined) flagged |= u.rfind("e2: on its bound", 0) == 0;
    EXPECT_TRUE(flagged) << ::testing::PrintToString(f.report.undetermined);
  }
}

TEST(FitReport, TrueDistanceMatchesOffsetsAlongNormals) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g;
  const std::vector<PolySuperellipsoid> shapes = {PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2),
                                                  PolySuperellipsoid({1.2, 1.0, 0.8, 0.9, 0.6, 0.5}, 0.2, 1.8)};
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const auto& s = shapes[k];
    const SurfaceDistance dist(s);
    for (int i = 0; i < 300; ++i) {
      const Vec3 n = Vec3(g(rng), g(rng), g(rng)).normalized();
      const Vec3 x = s.support(n);
      // Outside: p = x + d n has distance d exactly (the supporting plane separates).
      const double d = 0.2 * std::abs(g(rng));
      double acc = 0;
      EXPECT_NEAR(dist(x + d * n, &acc), d, 1e-7) << i;
      // The bracket is tight on smooth shapes; at the near-edges of e = 0.2 / 1.8 the normal
      // turns so fast that it is loose even when the distance is right.
      if (k == 0) {
        EXPECT_LT(acc, 1e-6);
      }
      // Slightly inside: -di where di is below the local radius of curvature (the smooth
      // shape); on the sharp one the rims curve tighter than di, so the surface point x is
      // only an upper bound, and a dense sampling of the surface is the reference.
      const double di = 0.01;
      const Vec3 pin = x - di * n;
      const double got = dist(pin);
      if (k == 0) {
        EXPECT_NEAR(got, -di, 2e-4) << i;
      } else if (s.inside_outside(pin) < 1 - 1e-9) {
        // The returned distance is always that of a real surface point (or of a supporting
        // plane): never farther than x itself or than any sampled surface point.
        EXPECT_LT(got, 0.0) << i;
        EXPECT_LE(-got, di + 1e-12) << i;
        if (i < 10) {
          double best = 1e9;
          for (int a = 0; a < 1000; ++a)
            for (int b = 0; b <= 500; ++b)
              best = std::min(best, (s.surface_point(2 * M_PI * a / 1000.0, -M_PI / 2 + M_PI * b / 500.0) - pin).norm());
          EXPECT_LE(-got, best + 1e-6) << i;
        }
      }
    }
  }
}

TEST(FitReport, TrueDistancesAgreeWithDenseSampling) {
  // Blocky, sharp, flat and elongated grains with 3 % noise: every reported distance is the
  // globally closest surface point (never farther than a dense sampling's), RMS within 2 %,
  // max within 5 %.
  const std::vector<std::pair<const char*, PolySuperellipsoid>> cases = {
      {"blocky", PolySuperellipsoid({1.2, 1.0, 0.8, 0.9, 0.6, 0.5}, 0.15, 0.2)},
      {"sharp", PolySuperellipsoid({1.2, 1.0, 0.8, 0.9, 0.6, 0.5}, 1.8, 1.85)},
      {"flat", PolySuperellipsoid({1.5, 1.4, 1.2, 1.3, 0.15, 0.12}, 0.5, 0.3)},
      {"elongated", PolySuperellipsoid({1.6, 1.8, 0.2, 0.25, 0.22, 0.2}, 0.8, 1.4)},
  };
  for (const auto& [name, s] : cases) {
    SCOPED_TRACE(name);
    const auto pts = sample(s, 800, 0.03);
    const FitResult f = fit_points(pts);
    fit_test::expect_true_distances(f, pts);
    // Relative to the scan's own size: here the hull of the points.
    EXPECT_EQ(f.report.scan_volume_source, "convex hull");
    EXPECT_NEAR(f.report.rms_relative * f.report.scan_equivalent_radius, f.report.rms_distance, 1e-12);
  }
}

TEST(FitReport, StandardErrorsMatchMonteCarloRefits) {
  // Refit 24 noisy scans of one grain (1 % noise, 300 points): the spread of the fitted e1,
  // e2 and centre (labelling-free parameters) matches the standard errors the fit reports.
  const auto s = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2);
  FitOptions fo;
  fo.objective = Objective::Radial;
  const int n = 24;
  const int ids[5] = {6, 7, 8, 9, 10};
  double sum[5] = {}, sum2[5] = {}, se[5] = {};
  for (int k = 0; k < n; ++k) {
    const FitResult f = fit_points(sample(s, 300, 0.01, 100 + k), fo);
    ASSERT_EQ(f.report.std_errors.size(), 14u);
    EXPECT_TRUE(f.report.undetermined.empty()) << ::testing::PrintToString(f.report.undetermined);
    const double v[5] = {f.shape.e1(), f.shape.e2(), f.centre.x(), f.centre.y(), f.centre.z()};
    for (int i = 0; i < 5; ++i) sum[i] += v[i], sum2[i] += v[i] * v[i], se[i] += f.report.std_errors[ids[i]] / n;
  }
  for (int i = 0; i < 5; ++i) {
    const double mean = sum[i] / n, sd = std::sqrt(std::max(sum2[i] / n - mean * mean, 0.0) * n / (n - 1));
    // 24 refits estimate a standard deviation to ~15 %: allow 0.6..1.6.
    EXPECT_GT(sd / se[i], 0.6) << parameter_names()[ids[i]] << ": Monte Carlo " << sd << ", reported " << se[i];
    EXPECT_LT(sd / se[i], 1.6) << parameter_names()[ids[i]] << ": Monte Carlo " << sd << ", reported " << se[i];
  }
}

TEST(FitReport, FieldsAreFilled) {
  const auto s = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2);
  const FitResult f = fit_points(sample(s, 500, 0.01));
  const auto& r = f.report;
  EXPECT_EQ(r.solver, "ceres");
  EXPECT_EQ(r.objective, "distance");
  ASSERT_TRUE(r.radial_rms_distance.has_value());
  EXPECT_LE(r.rms_distance, *r.radial_rms_distance);
  EXPECT_EQ(r.n_points, 500u);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.time_s, 0);
  EXPECT_GT(r.max_distance, r.rms_distance);
  EXPECT_NEAR(r.rms_relative, r.rms_distance / r.scan_equivalent_radius, 1e-12);
  EXPECT_GT(r.fitted_volume, 0);
  // Euler angles reproduce the rotation.
  const auto e = r.euler_zyx_deg;
  const double k = M_PI / 180;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(e[0] * k, Vec3::UnitZ()) * Eigen::AngleAxisd(e[1] * k, Vec3::UnitY()) *
                               Eigen::AngleAxisd(e[2] * k, Vec3::UnitX());
  EXPECT_LT(q.angularDistance(f.orientation), 1e-9);
}

TEST(FitInput, DegenerateInputsGiveClearErrors) {
  std::vector<Vec3> few(5, Vec3(1, 2, 3));
  EXPECT_NE(error_of(few).find("at least 10"), std::string::npos);
  auto pts = sample(PolySuperellipsoid::sphere(1), 100);
  pts[17].y() = std::nan("");
  EXPECT_NE(error_of(pts).find("point 17 is not finite"), std::string::npos) << error_of(pts);
  std::vector<Vec3> planar, line, same(20, Vec3(1, 1, 1));
  for (int i = 0; i < 50; ++i) planar.emplace_back(i % 7, i / 7, 3.0), line.emplace_back(i, 2 * i, -i);
  EXPECT_NE(error_of(planar).find("coplanar"), std::string::npos) << error_of(planar);
  EXPECT_NE(error_of(line).find("collinear"), std::string::npos) << error_of(line);
  EXPECT_NE(error_of(same).find("coincide"), std::string::npos) << error_of(same);
  FitOptions bad;
  bad.e_min = 1.5;
  bad.e_max = 1.0;
  EXPECT_THROW(fit_points(sample(PolySuperellipsoid::sphere(1), 100), bad), FitError);
  EXPECT_THROW(parse_solver("newton"), FitError);
  EXPECT_EQ(parse_objective("inside-outside"), Objective::InsideOutside);
}

TEST(FitBigCloud, VoxelGridSubsampleIsSpreadAndDeterministic) {
  const auto s = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2);
  const auto pts = sample(s, 20000, 0.01);
  double spread = 0;
  const auto idx = io::voxel_grid_subsample(pts, 1000, &spread);
  EXPECT_GT(idx.size(), 800u);
  EXPECT_LT(idx.size(), 1250u);
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  EXPECT_EQ(idx, io::voxel_grid_subsample(pts, 1000));
  // Every point lies within `spread` of a kept one, and spread is of the order of the cell.
  double far = 0;
  for (const Vec3& p : pts) {
    double near = 1e300;
    for (std::size_t i : idx) near = std::min(near, (pts[i] - p).norm());
    far = std::max(far, near);
  }
  EXPECT_LE(far, spread + 1e-12);
  EXPECT_LT(spread, 0.3);
  EXPECT_EQ(io::voxel_grid_subsample(pts, 30000).size(), pts.size());
}

TEST(FitBigCloud, GrownSubsampleFitsAsCloseAsAllPointsAndReportsAll) {
  // A cloud above subsample_above: the final solve on a grown subsample, the report over every
  // point, as close in true distance as the fit on all points, and the report true (dense
  // sampling).
  const auto s = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2);
  const auto pts = sample(s, 12000, 0.01, 5);
  FitOptions grown;
  grown.subsample_above = 5000;
  grown.subsample_start = 1000;
  const FitResult g = fit_points(pts, grown);
  EXPECT_EQ(g.report.n_points, pts.size());
  EXPECT_LT(g.report.solve_points, pts.size());
  EXPECT_GE(g.report.solve_points, 1500u);
  FitOptions all;
  all.subsample_above = 0;
  const FitResult a = fit_points(pts, all);
  EXPECT_EQ(a.report.solve_points, pts.size());
  EXPECT_LT(g.report.rms_distance, 1.02 * a.report.rms_distance);
  fit_test::expect_true_distances(g, pts);
}
