// The stress servo of a plane wall, one law for servo_walls and triaxial (see
// grains/dem/triaxial.h for why k_sum counts touching contacts only).
#pragma once

#include <algorithm>

#include "grains/dem/world.h"

namespace grains::dem {

// The servo's speed cap: max_velocity, or (0) 1e-3 of the mean bounding radius per step.
inline double servo_speed_cap(const World& w, double max_velocity) {
  ExactSum sum;  // over every rank's own grains
  for (std::size_t k = 0; k < w.owned(); ++k) sum.add(w.particles().radius[k]);
  const std::int64_t n = w.total(static_cast<std::int64_t>(w.owned()));
  const double r = n ? w.total(sum) / static_cast<double>(n) : 1;
  return max_velocity > 0 ? max_velocity : 1e-3 * r / w.opt.dt;
}

// Speed of wall W along its inward normal towards `target` stress from the measured `sigma`
// over `area`: gain (target - sigma) A / (k_sum dt), within +-vmax; no touching contact
// (k_sum = 0): approach at the cap.
inline double servo_speed(const Wall& W, double gain, double target, double sigma, double area, double dt,
                          double vmax) {
  const double v = W.stiffness_sum > 0 ? gain * (target - sigma) * area / (W.stiffness_sum * dt) : vmax;
  return std::clamp(v, -vmax, vmax);
}

// Area of wall k from the box extents (1 for a wall not of the box).
inline double plane_wall_area(const World& w, int k) {
  double area = 1;
  if (w.box)
    for (int b = 0; b < 6; ++b)
      if (w.box->wall[b] == k) area = w.box->area(w.walls(), b);
  return area;
}

// Normal stress on wall k (compressive > 0) over plane_wall_area.
inline double plane_wall_stress(const World& w, int k) {
  const Wall& W = w.wall(k);
  return -W.force.dot(W.normal) / plane_wall_area(w, k);
}

}  // namespace grains::dem
