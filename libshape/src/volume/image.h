// Small image operations shared by the synthetic specimens and the surface extraction.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace grains::volume::detail {

// Separable Gaussian blur in place of a float image with x fastest (kernel radius 3 sigma,
// edge values repeated). sigma in voxels; <= 0 does nothing.
void gaussian_blur(std::vector<float>& g, const std::array<std::int64_t, 3>& d, double sigma);

}  // namespace grains::volume::detail
