// Recovering known shapes from sampled surface points, in random poses, with noise.
#include <gtest/gtest.h>

#include <random>

#include "fit/fit_compare.h"
#include "grains/fit/fit.h"
#include "grains/fit/sample.h"
#include "grains/shape/random_rotation.h"

using namespace grains;
using namespace grains::fit;

namespace {

struct Case {
  const char* name;
  PolySuperellipsoid shape;
};

std::vector<Case> shapes() {
  return {
      {"poly-superellipsoid", PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2)},
      {"superellipsoid", PolySuperellipsoid::superellipsoid(2.0, 1.2, 0.7, 1.3, 0.6)},
      {"ellipsoid", PolySuperellipsoid::ellipsoid(1.5, 1.0, 0.6)},
      {"asymmetric", PolySuperellipsoid({3.26, 2.67, 1.66, 1.59, 1.81, 1.67}, 0.85, 1.0)},  // paper Fig. 5a
  };
}

}  // namespace

TEST(FitRecovery, ExactPointsRecoverShapeAndPose) {
  std::mt19937_64 rng(42);
  for (const auto& c : shapes()) {
    const Eigen::Quaterniond q = random_rotation(rng);
    const Vec3 centre(120.0, -45.0, 300.0);  // far from the origin, like real scans
    SampleOptions so;
    so.n = 1500;
    so.seed = 7;
    const auto pts = sample_surface(c.shape, centre, q, so);
    const FitResult f = fit_points(pts);
    const auto cmp = fit_test::compare(c.shape, centre, q, f, std::abs(c.shape.e1() - c.shape.e2()) < 0.05);
    EXPECT_LT(cmp.max_radius_rel, 0.01) << c.name << ": " << cmp.describe();
    EXPECT_LT(cmp.e1_err, 0.03) << c.name << ": " << cmp.describe();
    EXPECT_LT(cmp.e2_err, 0.03) << c.name << ": " << cmp.describe();
    EXPECT_LT(cmp.centre_err, 0.01) << c.name << ": " << cmp.describe();
    EXPECT_LT(f.report.rms_relative, 1e-3) << c.name;
    EXPECT_TRUE(f.report.converged) << c.name << ": " << f.report.status;
    EXPECT_FALSE(f.report.orientation_ill_posed) << c.name;
  }
}

TEST(FitRecovery, NoisyPointsRecoverWithinNoise) {
  std::mt19937_64 rng(5);
  for (double noise : {0.01, 0.03}) {
    for (const auto& c : shapes()) {
      const Eigen::Quaterniond q = random_rotation(rng);
      SampleOptions so;
      so.n = 2000;
      so.noise = noise;
      so.seed = 11;
      const auto pts = sample_surface(c.shape, Vec3(0.3, 0.2, -0.1), q, so);
      // The radial engine (the distance stage starting from it is tested in test_fit_real).
      FitOptions fo;
      fo.objective = Objective::Radial;
      const FitResult f = fit_points(pts, fo);
      // e1 = e2: the shape is symmetric under any axis relabelling, z included.
      const bool any_axis = std::abs(c.shape.e1() - c.shape.e2()) < 0.05;
      const auto cmp = fit_test::compare(c.shape, Vec3(0.3, 0.2, -0.1), q, f, any_axis);
      const double tol = noise < 0.02 ? 0.04 : 0.08;
      EXPECT_LT(cmp.max_radius_rel, tol) << c.name << " noise " << noise << ": " << cmp.describe();
      EXPECT_LT(cmp.e1_err, 0.15) << c.name << " noise " << noise << ": " << cmp.describe();
      EXPECT_LT(cmp.e2_err, 0.15) << c.name << " noise " << noise << ": " << cmp.describe();
      // The residual distance is the noise itself (isotropic noise: ~ its normal component).
      EXPECT_NEAR(f.report.rms_relative, noise, 0.4 * noise) << c.name;
    }
  }
}
