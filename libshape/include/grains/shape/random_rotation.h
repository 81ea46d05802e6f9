// The project's one random rotation: a uniformly distributed unit quaternion (four normal
// deviates, normalised), used by scene placement, the contact validation cases, synthetic
// CT volumes and `grains sample --random-rotation`. The deviates come from libstdc++'s
// std::normal_distribution, so a seed gives the same rotation with this toolchain (the
// standard fixes mt19937_64's output, not the distribution's).
#pragma once

#include <random>

#include "grains/shape/posed_shape.h"

namespace grains {

Quat random_rotation(std::mt19937_64& rng);

}  // namespace grains
