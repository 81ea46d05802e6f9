#include "image.h"

#include <algorithm>
#include <cmath>

namespace grains::volume::detail {

void gaussian_blur(std::vector<float>& g, const std::array<std::int64_t, 3>& d, double sigma) {
  if (sigma <= 0) return;
  const int rad = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  std::vector<float> k(2 * rad + 1);
  float sum = 0;
  for (int i = -rad; i <= rad; ++i) sum += k[i + rad] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
  for (auto& x : k) x /= sum;
  const std::int64_t stride[3] = {1, d[0], d[0] * d[1]};
  std::vector<float> line, out;
  for (int axis = 0; axis < 3; ++axis) {
    const std::int64_t n = d[axis];
    line.resize(static_cast<std::size_t>(n));
    out.resize(static_cast<std::size_t>(n));
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (std::int64_t u = 0; u < d[a1]; ++u)
      for (std::int64_t w = 0; w < d[a2]; ++w) {
        const std::int64_t base = u * stride[a1] + w * stride[a2];
        for (std::int64_t i = 0; i < n; ++i) line[i] = g[base + i * stride[axis]];
        for (std::int64_t i = 0; i < n; ++i) {
          float acc = 0;
          for (int t = -rad; t <= rad; ++t) {
            const std::int64_t j = std::clamp<std::int64_t>(i + t, 0, n - 1);  // edge values repeat
            acc += k[t + rad] * line[j];
          }
          out[i] = acc;
        }
        for (std::int64_t i = 0; i < n; ++i) g[base + i * stride[axis]] = out[i];
      }
  }
}

}  // namespace grains::volume::detail
