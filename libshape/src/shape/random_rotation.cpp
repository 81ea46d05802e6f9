#include "grains/shape/random_rotation.h"

namespace grains {

Quat random_rotation(std::mt19937_64& rng) {
  // One expression, one compiled copy: the order in which the four deviates are drawn is
  // the compiler's, and every caller must see the same one (scenes are bit-identical).
  std::normal_distribution<double> N(0.0, 1.0);
  Quat q(N(rng), N(rng), N(rng), N(rng));
  q.normalize();
  return q;
}

}  // namespace grains
