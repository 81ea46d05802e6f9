// The fit on the real scans in ../shared/data/scans (CI has them beside the checkout).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "fit/dense_distance.h"
#include "fit/fit_compare.h"
#include "grains/fit/fit.h"
#include "grains/io/scan.h"

using namespace grains;
using namespace grains::fit;
namespace fs = std::filesystem;

namespace {

const std::string kScans = std::string(GRAINS_SHARED_DIR) + "/data/scans";

std::string scan_path(const std::string& rel) { return kScans + "/" + rel; }

#define NEED_SCANS()                                                                   \
  if (!fs::exists(kScans)) GTEST_SKIP() << kScans << " missing (real scans not available)"

FitOptions quick(Objective obj = Objective::Distance) {
  FitOptions o;
  o.objective = obj;
  o.max_points = 3000;  // the solve sees 3000 points; the report uses all of them
  return o;
}

// Shapes compared without poses: the radii of the best signed axis relabelling.
fit_test::Comparison compare_shapes(const FitResult& a, const FitResult& b) {
  FitResult b0 = b;
  b0.centre = a.centre;
  return fit_test::compare(a.shape, a.centre, a.orientation, b0, std::abs(a.shape.e1() - a.shape.e2()) < 0.15);
}

}  // namespace

TEST(FitReal, EveryScanReadsAndFits) {
  NEED_SCANS();
  int n = 0, n_compared = 0;
  for (const auto& dir : fs::directory_iterator(kScans)) {
    for (const auto& f : fs::directory_iterator(dir.path())) {
      if (io::format_of(f.path().string()) == io::ScanFormat::Unknown) continue;
      if (f.path().filename().string().rfind("LICENSE", 0) == 0) continue;
      SCOPED_TRACE(f.path().string());
      const io::Scan scan = io::read_scan(f.path().string());
      const FitResult r = fit_scan(scan, quick());
      ++n;
      EXPECT_TRUE(r.report.converged) << r.report.status;
      // Real stones are no poly-superellipsoids: a fit within ~15 % (RMS) of the size.
      EXPECT_LT(r.report.rms_relative, 0.15);
      EXPECT_GT(r.report.rms_relative, 0.0);
      // The default distance stage is never farther in true distance than its radial start,
      // and on the flat slab A0 and on AAA it is clearly closer.
      ASSERT_TRUE(r.report.radial_rms_distance.has_value());
      EXPECT_LE(r.report.rms_distance, *r.report.radial_rms_distance);
      const std::string name = f.path().filename().string();
      if (name.find("_A0_") != std::string::npos || name.find("_AAA_") != std::string::npos) {
        EXPECT_TRUE(r.report.distance_stage_kept);
        EXPECT_LT(r.report.rms_distance, 0.95 * *r.report.radial_rms_distance);
      }
      // At least as close as the best independent fit (bench/fit_independent.py: its own
      // readers, residual, multistart and dense true distance; the best of its optima in true
      // distance), RMS as a fraction of the scan's r_eq, rounded up in the last digit. The
      // radial start alone, or the first-order stage from it, is far above on A0 and E34.
      const std::map<std::string, double> independent = {
          {"eesd_stone15_scan_closed_mesh.stl", 0.10018},    {"eesd_stone15_scan_pointcloud_normals.ply", 0.09300},
          {"eesd_stoneB_iphone_lidar_OPEN_mesh.stl", 0.05794}, {"eesd_test_stone_768f_ascii.stl", 0.07358},
          {"geotaichi_sand_250f_ascii.stl", 0.05981},        {"ibois_stone_A0_decimated500_mesh.ply", 0.03778},
          {"ibois_stone_AAA_lowres_mesh.ply", 0.05333},      {"ibois_stone_E22_lowres_mesh.ply", 0.06122},
          {"ibois_stone_E34_lowres_mesh.ply", 0.08079}};
      const auto ind = independent.find(name);
      if (ind != independent.end()) {
        EXPECT_LE(r.report.rms_relative, ind->second) << name;
        ++n_compared;
      }
      // The fit's centre lies in the file's frame, inside the grain's extent.
      Vec3 lo = scan.points[0], hi = lo;
      for (const Vec3& p : scan.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      const Vec3 c = r.centre - scan.offset;
      EXPECT_TRUE((c.array() > lo.array()).all() && (c.array() < hi.array()).all());
      // The true distances are the globally closest points (checked against a dense sampling
      // of the posed surface), relative to the scan's own size.
      fit_test::expect_true_distances(r, scan.points, scan.offset);
      const double v_ref = scan.closed ? *r.report.mesh_volume : *r.report.hull_volume;
      EXPECT_EQ(r.report.scan_volume_source, scan.closed ? "closed mesh" : "convex hull");
      EXPECT_NEAR(r.report.scan_equivalent_radius, std::cbrt(3 * v_ref / (4 * M_PI)), 1e-12 * r.report.scan_equivalent_radius);
      EXPECT_NEAR(r.report.rms_relative, r.report.rms_distance / r.report.scan_equivalent_radius, 1e-12);
      if (scan.closed) {
        ASSERT_TRUE(r.report.mesh_volume.has_value());
        // Same grain: the fitted volume within 25 % of the mesh's.
        EXPECT_NEAR(r.report.fitted_volume / *r.report.mesh_volume, 1.0, 0.25);
      }
    }
  }
  EXPECT_GE(n, 9);
  EXPECT_EQ(n_compared, 9);
}

TEST(FitReal, SameStoneAtTwoResolutions) {
  NEED_SCANS();
  // The radial engine's resolution independence (the distance stage moves e by ~0.1 here).
  const auto aaa = fit_scan(io::read_scan(scan_path("ibois_stones_MIT/ibois_stone_AAA_lowres_mesh.ply")),
                            quick(Objective::Radial));
  const auto e22 = fit_scan(io::read_scan(scan_path("ibois_stones_MIT/ibois_stone_E22_lowres_mesh.ply")),
                            quick(Objective::Radial));
  const auto cmp = compare_shapes(aaa, e22);
  // Radii compared to the grain's size (largest radius): this stone's thinnest radius is a
  // tenth of its longest, and there the two fits differ by ~20 % of that small radius.
  EXPECT_LT(cmp.max_radius_size, 0.05) << cmp.describe();
  EXPECT_LT(cmp.e1_err, 0.1) << cmp.describe();
  EXPECT_LT(cmp.e2_err, 0.1) << cmp.describe();
  EXPECT_NEAR(aaa.report.fitted_volume / e22.report.fitted_volume, 1.0, 0.03);
}

TEST(FitReal, StoneFifteenCloudAgreesWithMesh) {
  NEED_SCANS();
  const auto mesh = fit_scan(io::read_scan(scan_path("eesd_stones_GPL3/eesd_stone15_scan_closed_mesh.stl")),
                             quick(Objective::Radial));
  const auto cloud = fit_scan(io::read_scan(scan_path("eesd_stones_GPL3/eesd_stone15_scan_pointcloud_normals.ply")),
                              quick(Objective::Radial));
  const auto cmp = compare_shapes(mesh, cloud);
  EXPECT_LT(cmp.max_radius_size, 0.05) << cmp.describe();
  EXPECT_LT(cmp.e1_err, 0.1) << cmp.describe();
  EXPECT_LT(cmp.e2_err, 0.1) << cmp.describe();
  EXPECT_NEAR(mesh.report.fitted_volume / cloud.report.fitted_volume, 1.0, 0.05);
  EXPECT_LT((mesh.centre - cloud.centre).norm(), 0.05 * mesh.report.equivalent_radius);
}

TEST(FitReal, StoredAndRecentredGiveTheSameFit) {
  NEED_SCANS();
  const io::Scan scan = io::read_scan(scan_path("ibois_stones_MIT/ibois_stone_E22_lowres_mesh.ply"));
  ASSERT_GT(scan.offset.norm(), 100.0);  // the file sits hundreds of metres out
  std::vector<Vec3> stored;
  for (const Vec3& p : scan.points) stored.push_back(p + scan.offset);
  const auto far = fit_points(stored, quick(Objective::Radial));
  const auto near = fit_points(scan.points, quick(Objective::Radial));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(far.shape.radii()[i] / near.shape.radii()[i], 1.0, 1e-6) << i;
  EXPECT_NEAR(far.shape.e1(), near.shape.e1(), 1e-6);
  EXPECT_NEAR(far.shape.e2(), near.shape.e2(), 1e-6);
  EXPECT_LT((far.centre - (near.centre + scan.offset)).norm(), 1e-6 * near.report.equivalent_radius);
  EXPECT_LT(far.orientation.angularDistance(near.orientation), 1e-6);
  EXPECT_NEAR(far.report.rms_distance, near.report.rms_distance, 1e-6 * near.report.rms_distance);
}

TEST(FitReal, CeresAndIpoptAgreeOnARealStone) {
  NEED_SCANS();
  const io::Scan scan = io::read_scan(scan_path("ibois_stones_MIT/ibois_stone_AAA_lowres_mesh.ply"));
  FitOptions a = quick(Objective::Radial), b = quick(Objective::Radial);
  b.solver = Solver::Ipopt;
  const auto fa = fit_scan(scan, a), fb = fit_scan(scan, b);
  EXPECT_NEAR(fa.report.final_cost, fb.report.final_cost, 1e-5 * fa.report.final_cost);
  const auto cmp = compare_shapes(fa, fb);
  EXPECT_LT(cmp.max_radius_rel, 1e-3) << cmp.describe();
  EXPECT_LT(cmp.e1_err, 1e-3) << cmp.describe();
  EXPECT_LT(cmp.e2_err, 1e-3) << cmp.describe();
}

TEST(FitReal, FlatSlabAtLeastAsCloseAsTheIndependentFit) {
  NEED_SCANS();
  // The flat slab A0 (252 points, seconds): the radial start and the first-order stage from
  // it end in a basin far above the best independent fit (bench/fit_independent.py, 0.03778
  // of the scan's r_eq); the exponent-start screening and the exact stage reach below it,
  // with either solver.
  const io::Scan scan = io::read_scan(scan_path("ibois_stones_MIT/ibois_stone_A0_decimated500_mesh.ply"));
  for (Solver s : {Solver::Ceres, Solver::Ipopt}) {
    FitOptions o = quick();
    o.solver = s;
    const FitResult r = fit_scan(scan, o);
    SCOPED_TRACE(to_string(s));
    EXPECT_TRUE(r.report.converged) << r.report.status;
    EXPECT_TRUE(r.report.distance_stage_kept);
    EXPECT_LE(r.report.rms_relative, 0.03778);
    // The exact stage moved it beyond the first-order optimum's 0.03778 by a clear margin.
    EXPECT_LT(r.report.rms_relative, 0.0345);
    EXPECT_NE(r.report.status.find("closest-point updates"), std::string::npos) << r.report.status;
  }
}
