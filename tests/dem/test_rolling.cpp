// Rolling resistance (contacts.cpp): a constant torque M = mu_r R |Fn| against the relative
// angular velocity. A sphere rolling without slip on a plane then decelerates uniformly:
//   m a = F_t,  I dw/dt = -R F_t - M,  a = R dw/dt   =>   a = -M R / (I + m R^2) = -(5/7) mu_r g
// so it stops after t = v0 / a, having rolled v0^2 / (2 a). Without rolling friction it
// rolls on at v0.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "grains/scene/scene.h"

using namespace grains::dem;
using grains::Vec3;

namespace {

constexpr double kR = 0.05, kG = 9.81, kV0 = 0.5;

std::string scene(double mu_r) {
  return R"([domain]
min = [-1, -1, 0]
max = [2, 1, 1]
[time]
dt = 1e-4
[[materials]]
name = "g"
kn = 1e6
kt = 8e5
friction = 0.5
rolling_friction = )" +
         std::to_string(mu_r) + R"(
restitution = 0.3
[[walls]]
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
[[particles]]
count = 1
placement = "lattice"
lattice = [1, 1, 1]
region = { min = [-0.1, -0.1, 0], max = [0.1, 0.1, 0.1] }
shape = { kind = "sphere", radius = 0.05 }
[[effects]]
type = "gravity"
[[stages]]
stop = { time = 1.2 }
[output]
progress = false
)";
}

struct Track : Observer {
  double stop_time = -1, stop_x = 0, x0 = 0, max_slip = 0;
  void stepped(const World& w, const Stage&, int, std::int64_t) override {
    const double vx = w.particles().v[0].x();
    // Rolling without slip: the contact point is at rest (v_x = R w_y) until it stops (then
    // the torque's sign chatters and the tangential spring takes it up).
    if (stop_time < 0) max_slip = std::max(max_slip, std::abs(vx - kR * w.particles().omega[0].y()));
    if (stop_time < 0 && vx <= 0) {
      stop_time = w.time;
      stop_x = w.particles().x[0].x();
    }
  }
};

// The sphere rests on the plane (static overlap m g / kn) rolling at v0 without slip.
Track roll(double mu_r, Scene& sc) {
  sc = load_scene_text(scene(mu_r), "rolling.toml");
  World& w = sc.sim.world;
  const double m = w.particles().mass[0];
  w.particles().x[0] = Vec3(0, 0, kR - m * kG / 1e6);
  w.particles().v[0] = Vec3(kV0, 0, 0);
  w.particles().omega[0] = Vec3(0, kV0 / kR, 0);
  Track t;
  t.x0 = w.particles().x[0].x();
  sc.sim.run(&t);
  return t;
}

}  // namespace

TEST(DemRolling, RollingFrictionStopsASphereAtTheAnalyticDistanceAndTime) {
  const double mu_r = 0.1;
  Scene sc;
  const Track t = roll(mu_r, sc);
  const double a = 5.0 / 7.0 * mu_r * kG;
  ASSERT_GT(t.stop_time, 0) << "never stopped";
  EXPECT_NEAR(t.stop_time, kV0 / a, 0.01 * kV0 / a);
  EXPECT_NEAR(t.stop_x - t.x0, kV0 * kV0 / (2 * a), 0.01 * kV0 * kV0 / (2 * a));
  // It rolled, it did not slide: only the tangential spring's elastic ringing (~a / omega_t).
  EXPECT_LT(t.max_slip, 1e-2 * kV0);
  // Stopped for good: the torque only chatters about w = 0 (by ~ M dt / I per step).
  const World& w = sc.sim.world;
  EXPECT_LT(std::abs(w.particles().v[0].x()), 1e-3);
  EXPECT_NEAR(w.particles().x[0].x(), t.stop_x, 1e-3);
}

TEST(DemRolling, ZeroRollingFrictionRollsFree) {
  Scene sc;
  const Track t = roll(0.0, sc);
  const World& w = sc.sim.world;
  EXPECT_LT(t.stop_time, 0);
  EXPECT_NEAR(w.particles().v[0].x(), kV0, 1e-3 * kV0);
  EXPECT_NEAR(w.particles().x[0].x() - t.x0, kV0 * w.time, 1e-3 * kV0 * w.time);
}
