// Integrator checks against closed forms: free fall, a torque-free asymmetric top (energy,
// angular momentum, the intermediate-axis flip), a head-on elastic collision, the frames.
#include <gtest/gtest.h>

#include <cmath>

#include "grains/dem/effects.h"
#include "grains/dem/world.h"

using namespace grains;
using namespace grains::dem;

namespace {
Material mat(double kn = 1e5, double friction = 0) {
  Material m;
  m.name = "m";
  m.density = 1000;
  m.kn = kn;
  m.kt = 0.7 * kn;
  m.friction = friction;
  return m;
}

Vec3 angular_momentum(const World& w, std::size_t k) {
  const Mat3 R = w.particles().q[k].toRotationMatrix();
  return R * w.particles().inertia[k].cwiseProduct(R.transpose() * w.particles().omega[k]);
}
}  // namespace

TEST(DemIntegrator, BallUnderGravityFollowsParabola) {
  World w;
  w.materials.materials.push_back(mat());
  w.add_particle(w.add_shape(PolySuperellipsoid::sphere(0.1)), 0, Vec3(0, 0, 10), Quat::Identity());
  w.opt.dt = 1e-3;
  w.initialise();
  Gravity g({Vec3(0, 0, -9.81)});
  PhaseLists fx;
  fx.build({&g});
  w.compute_forces(fx);
  for (int s = 0; s < 1000; ++s) w.step(fx);
  const double t = w.time;
  EXPECT_NEAR(t, 1.0, 1e-12);
  // Velocity Verlet is exact for a constant force.
  EXPECT_NEAR(w.particles().x[0].z(), 10 - 0.5 * 9.81 * t * t, 1e-10);
  EXPECT_NEAR(w.particles().v[0].z(), -9.81 * t, 1e-10);
  EXPECT_EQ(w.particles().x[0].x(), 0);
}

TEST(DemIntegrator, TorqueFreeAsymmetricBodyConservesAndFlips) {
  World w;
  w.materials.materials.push_back(mat());
  // An asymmetric poly-superellipsoid: three distinct principal moments, principal axes not
  // aligned with the shape axes.
  const auto s = PolySuperellipsoid({0.3, 0.2, 0.15, 0.12, 0.06, 0.09}, 0.7, 1.2);
  const Quat q0 = Quat(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()));
  w.add_particle(w.add_shape(s), 0, Vec3::Zero(), q0);
  w.opt.dt = 1e-4;
  w.initialise();
  const Vec3 I = w.particles().inertia[0];
  ASSERT_LT(I.x(), I.y());
  ASSERT_LT(I.y(), I.z());
  // Spin mostly about the intermediate axis (principal axis 2), slightly perturbed.
  const Mat3 R0 = w.particles().q[0].toRotationMatrix();
  w.particles().omega[0] = R0 * Vec3(1e-3, 10.0, 1e-3);
  PhaseLists fx;
  w.compute_forces(fx);
  const Vec3 L0 = angular_momentum(w, 0);
  const double E0 = w.kinetic_rotational();
  double wmin = 1e9, wmax = -1e9;
  for (int s = 0; s < 40000; ++s) {
    w.step(fx);
    const Vec3 wb = w.particles().q[0].conjugate() * w.particles().omega[0];
    wmin = std::min(wmin, wb.y());
    wmax = std::max(wmax, wb.y());
  }
  const Vec3 L = angular_momentum(w, 0);
  EXPECT_LT((L - L0).norm() / L0.norm(), 1e-10) << "world angular momentum";
  EXPECT_LT(std::abs(w.kinetic_rotational() - E0) / E0, 1e-4) << "rotational energy";
  // The intermediate axis is unstable: the body-frame component flips sign.
  EXPECT_GT(wmax, 9.0);
  EXPECT_LT(wmin, -9.0);
  EXPECT_NEAR(w.particles().q[0].norm(), 1.0, 1e-12);
}

TEST(DemIntegrator, HeadOnElasticCollisionMatchesAnalyticContactTime) {
  World w;
  const double kn = 1e5;
  w.materials.materials.push_back(mat(kn));
  const double r = 0.05;
  const auto sid = w.add_shape(PolySuperellipsoid::sphere(r));
  w.add_particle(sid, 0, Vec3(-0.06, 0, 0), Quat::Identity());
  w.add_particle(sid, 0, Vec3(0.06, 0, 0), Quat::Identity());
  w.opt.dt = 1e-6;
  w.initialise();
  const double v0 = 0.5;
  w.particles().v[0] = Vec3(v0, 0, 0);
  w.particles().v[1] = Vec3(-v0, 0, 0);
  PhaseLists fx;
  w.compute_forces(fx);
  const double m = w.particles().mass[0], mstar = m / 2;
  bool was = false;
  double t_in = 0, t_out = 0;
  for (int s = 0; s < 200000; ++s) {
    w.step(fx);
    const bool now = w.stats.touching_pairs > 0;
    if (now && !was) t_in = w.time;
    if (!now && was) {
      t_out = w.time;
      break;
    }
    was = now;
  }
  ASSERT_GT(t_out, 0);
  const double expected = M_PI * std::sqrt(mstar / kn);
  EXPECT_NEAR(t_out - t_in, expected, 3 * w.opt.dt);
  const double e = (w.particles().v[1].x() - w.particles().v[0].x()) / (2 * v0);
  EXPECT_NEAR(e, 1.0, 1e-4);
  EXPECT_NEAR(w.particles().v[0].y(), 0, 1e-15);
}

TEST(DemIntegrator, ViscousRestitutionMatchesTheCoefficient) {
  World w;
  Material m = mat(1e5);
  m.restitution = 0.5;
  w.materials.materials.push_back(m);
  const auto sid = w.add_shape(PolySuperellipsoid::sphere(0.05));
  w.add_particle(sid, 0, Vec3(-0.051, 0, 0), Quat::Identity());
  w.add_particle(sid, 0, Vec3(0.051, 0, 0), Quat::Identity());
  w.opt.dt = 1e-6;
  w.initialise();
  w.particles().v[0] = Vec3(0.5, 0, 0);
  w.particles().v[1] = Vec3(-0.5, 0, 0);
  PhaseLists fx;
  w.compute_forces(fx);
  bool seen = false;
  for (int s = 0; s < 200000; ++s) {
    w.step(fx);
    if (w.stats.touching_pairs) seen = true;
    else if (seen) break;
  }
  const double e = (w.particles().v[1].x() - w.particles().v[0].x()) / 1.0;
  // beta is the damping ratio of the linear spring-dashpot that rebounds with e; without
  // attraction (the force is clamped at zero) the contact ends a little earlier, so the
  // rebound is a little faster: known, about +10 % at e = 0.5.
  EXPECT_GT(e, 0.5);
  EXPECT_LT(e, 0.58);
}

TEST(DemIntegrator, WorldFromShapeIsOrientationTimesPrincipalTransposed) {
  World w;
  w.materials.materials.push_back(mat());
  const auto s = PolySuperellipsoid({0.3, 0.1, 0.2, 0.25, 0.1, 0.15}, 0.6, 1.4);
  const Quat q = Quat(Eigen::AngleAxisd(1.1, Vec3(-1, 0.5, 2).normalized()));
  w.add_particle(w.add_shape(s), 0, Vec3(1, 2, 3), q);
  w.opt.dt = 1e-4;
  w.initialise();
  const ShapeEntry& e = w.shape_of(0);
  const Mat3 Rws = w.particles().rot[0];
  // The inertia tensor of the shape (shape axes) rotated into the world must equal the
  // principal moments rotated by the particle orientation.
  const Mat3 I_world_from_shape = Rws * e.unit.inertia * Rws.transpose();
  const Mat3 Rwp = w.particles().q[0].toRotationMatrix();
  const Mat3 I_world_from_principal = Rwp * e.unit.principal_moments.asDiagonal() * Rwp.transpose();
  EXPECT_LT((I_world_from_shape - I_world_from_principal).norm(), 1e-12 * I_world_from_shape.norm());
  EXPECT_NEAR(Rws.determinant(), 1.0, 1e-12);
  // The posed support point is on the surface: back in the shape frame F = 1.
  const PosedShape ps = w.posed(0);
  for (const Vec3& n : {Vec3(1, 0, 0), Vec3(0.3, -0.8, 0.5), Vec3(0, 0, -1)}) {
    const Vec3 x = ps.support(n);
    const Vec3 xs = Rws.transpose() * (x - w.particles().x[0]) + e.mass_centre();
    EXPECT_NEAR(s.inside_outside(xs), 1.0, 1e-9);
    // And it is the furthest point along n: compare with the shape-frame support.
    EXPECT_LT((xs - s.support(Rws.transpose() * n)).norm(), 1e-12);
  }
  // The mass centre is where the particle position is.
  EXPECT_LT((ps.to_world(e.mass_centre()) - w.particles().x[0]).norm(), 1e-12);
}

TEST(DemIntegrator, SphereRestsOnPlaneAtStaticOverlap) {
  World w;
  Material m = mat(1e5);
  m.restitution = 0.3;
  w.materials.materials.push_back(m);
  Wall floor;
  floor.name = "floor";
  floor.point = Vec3::Zero();
  floor.normal = Vec3::UnitZ();
  w.add_wall(floor);
  w.add_particle(w.add_shape(PolySuperellipsoid::sphere(0.05)), 0, Vec3(0, 0, 0.06), Quat::Identity());
  w.opt.dt = 1e-5;
  w.initialise();
  Gravity g({Vec3(0, 0, -9.81)});
  PhaseLists fx;
  fx.build({&g});
  w.compute_forces(fx);
  for (int s = 0; s < 100000; ++s) w.step(fx);
  const double overlap = w.particles().mass[0] * 9.81 / 1e5;
  EXPECT_NEAR(w.particles().x[0].z(), 0.05 - overlap, 1e-3 * overlap);
  EXPECT_NEAR(-w.wall(0).force.z(), w.particles().mass[0] * 9.81, 1e-3 * w.particles().mass[0] * 9.81);
  EXPECT_EQ(w.wall(0).contacts, 1);
}
