// The closed turning drum the mesh-motion tests share (tests/dem: dynamics; tests/demio: a
// resumed drum run's outputs): an n-gon cylinder of radius r along x from -L/2 to L/2,
// with end caps (fans about the axis), and a scene of grains at rest in its lower half.
#pragma once

#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace grains::testdem {

inline std::vector<std::array<Eigen::Vector3d, 3>> closed_drum(double r, double L, int n) {
  using Vec3 = Eigen::Vector3d;
  std::vector<std::array<Vec3, 3>> t;
  const Vec3 e0(-L / 2, 0, 0), e1(L / 2, 0, 0);
  for (int k = 0; k < n; ++k) {
    const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * ((k + 1) % n) / n;  // the last corner is the first, exactly
    const Vec3 q0(0, r * std::cos(a0), r * std::sin(a0)), q1(0, r * std::cos(a1), r * std::sin(a1));
    t.push_back({e0 + q0, e0 + q1, e1 + q1});
    t.push_back({e0 + q0, e1 + q1, e1 + q0});
    t.push_back({e0, e0 + q1, e0 + q0});
    t.push_back({e1, e1 + q0, e1 + q1});
  }
  return t;
}

inline const char* kMaterials = R"([[materials]]
name = "g"
kn = 2e4
kt = 1.5e4
friction = 0.5
rolling_friction = 0.1
restitution = 0.4
)";

// Spheres and poly-superellipsoids at rest in the lower half of a drum (r 0.1, L 0.1)
// turning about its axis (x) at `wx` rad/s.
inline std::string drum_scene(double wx, int steps) {
  std::ostringstream o;
  o << "[domain]\nmin = [-0.2, -0.2, -0.2]\nmax = [0.2, 0.2, 0.2]\n[time]\ndt = 1e-4\n" << kMaterials
    << "[[walls]]\ntype = \"mesh\"\nname = \"drum\"\nfile = \"drum.stl\"\nangular_velocity = [" << wx << ", 0, 0]\n"
    << "[[particles]]\nplacement = \"lattice\"\nlattice = [2, 3, 2]\n"
       "region = { min = [-0.04, -0.06, -0.07], max = [0.04, 0.06, -0.01] }\n"
       "shape = { kind = \"sphere\", radius = [0.012, 0.015] }\n"
       "[[particles]]\nplacement = \"lattice\"\nlattice = [1, 2, 1]\n"
       "region = { min = [-0.02, -0.04, 0.0], max = [0.02, 0.04, 0.03] }\n"
       "shape = { kind = \"poly_superellipsoid\", e1 = 0.8, e2 = 1.2, lx = 0.03, ly = 0.022, lz = 0.02, ex = 0.4, ey = 0.6, ez = 0.5 }\n"
       "[[effects]]\ntype = \"gravity\"\n[[stages]]\nstop = { steps = "
    << steps << " }\n";
  return o.str();
}

}  // namespace grains::testdem
