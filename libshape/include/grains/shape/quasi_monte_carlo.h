// Quasi-Monte-Carlo mass properties: an independent check of the closed form
// (mass_properties.h) and a way to show what accuracy costs.
//
// Points come from a 3-D Sobol sequence (our own generator, Joe-Kuo direction numbers for
// the first three dimensions), optionally randomised by a random linear matrix scramble
// plus a random digital shift (Matousek 1998). Each randomised replicate is an unbiased
// estimate; the spread over independent replicates gives a standard error, which is what
// tests derive their tolerances from.
//
// The integrand is the indicator of F <= 1 over the shape's tight box
// [-rx-, rx+] x [-ry-, ry+] x [-rz-, rz+] (at least 1/6 of the box is inside for any
// parameters, so no sample budget is wasted on elongated shapes).
#pragma once

#include <array>
#include <cstdint>

#include "grains/shape/mass_properties.h"

namespace grains {

// 3-D Sobol sequence in Gray-code order, 32-bit digits (up to 2^32 points).
// Unscrambled, the first 2^m points are a (t, m, 3)-net in base 2 and start at the origin.
class Sobol3 {
 public:
  Sobol3();                              // the plain sequence
  explicit Sobol3(std::uint64_t seed);   // linear matrix scramble + digital shift from seed
  // Next point in [0, 1)^3.
  std::array<double, 3> next();
  std::uint64_t index() const { return n_; }

 private:
  void init_directions();
  std::array<std::array<std::uint32_t, 32>, 3> v_{};
  std::array<std::uint32_t, 3> x_{};
  std::uint64_t n_ = 0;
};

struct QmcOptions {
  std::uint64_t samples = 1u << 16;  // points per replicate (a power of two keeps the net property)
  int replicates = 8;                // independent randomisations (>= 2 for an error estimate)
  std::uint64_t seed = 1;            // replicate r uses seed + r
  bool scramble = true;              // false: the plain Sobol sequence (replicates must be 1)
};

struct QmcEstimate {
  RawMoments moments;             // pooled over all replicates (unit density)
  MassProperties properties;      // from the pooled moments, with the requested density
  // Standard errors of the pooled estimate (replicate spread / sqrt(replicates)); infinite
  // when there is only one replicate.
  double volume_error = 0;
  Vec3 mass_centre_error = Vec3::Zero();
  Mat3 inertia_error = Mat3::Zero();
  std::uint64_t evaluations = 0;  // inside-outside evaluations in total
};

// Throws std::invalid_argument for samples == 0, replicates < 1, or an unscrambled run with
// more than one replicate (the replicates would be identical).
QmcEstimate qmc_mass_properties(const PolySuperellipsoid& shape, const QmcOptions& options = {},
                                double density = 1.0);

}  // namespace grains
