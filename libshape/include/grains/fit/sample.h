// Synthetic scans of known shapes: surface points, area-uniform, with noise, missing parts
// and outliers. Used by the fit tests, the bench and `grains sample` (data/scans).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::fit {

struct SampleOptions {
  std::size_t n = 2000;         // points returned (outliers included)
  double noise = 0;             // Gaussian noise per coordinate, as a fraction of the equivalent radius
  double missing = 0;           // fraction of the surface removed (the side facing -view)
  Vec3 view = Vec3(0, 0, 1);    // world direction of the kept side
  double outliers = 0;          // fraction of points replaced by uniform points in 1.5x the box
  std::uint64_t seed = 1;
};

// Points on the surface of `shape` posed with geometric centre `centre` and rotation q
// (shape -> world). Area-uniform: ray samples are accepted with probability proportional
// to the area element per solid angle, r^2 / (n . u).
std::vector<Vec3> sample_surface(const PolySuperellipsoid& shape, const Vec3& centre, const Eigen::Quaterniond& q,
                                 const SampleOptions& options);

}  // namespace grains::fit
