#include "grains/shape/quasi_monte_carlo.h"

#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace grains {

void Sobol3::init_directions() {
  // V_k = m_k / 2^k stored as 32-bit fixed point (digit k is bit 32 - k).
  // Dimension 1: van der Corput, m_k = 1.
  for (int k = 0; k < 32; ++k) v_[0][k] = 1u << (31 - k);
  // Dimension 2: primitive polynomial x + 1 (degree s = 1, a = 0), m_1 = 1:
  //   V_k = V_{k-1} ^ (V_{k-1} >> 1).
  v_[1][0] = 1u << 31;
  for (int k = 1; k < 32; ++k) v_[1][k] = v_[1][k - 1] ^ (v_[1][k - 1] >> 1);
  // Dimension 3: x^2 + x + 1 (s = 2, a = 1), m_1 = 1, m_2 = 3:
  //   V_k = V_{k-1} ^ V_{k-2} ^ (V_{k-2} >> 2).
  v_[2][0] = 1u << 31;
  v_[2][1] = 3u << 30;
  for (int k = 2; k < 32; ++k) v_[2][k] = v_[2][k - 1] ^ v_[2][k - 2] ^ (v_[2][k - 2] >> 2);
}

Sobol3::Sobol3() { init_directions(); }

Sobol3::Sobol3(std::uint64_t seed) {
  init_directions();
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0xD1B54A32D192ED03ull);
  for (int d = 0; d < 3; ++d) {
    // Random lower-triangular binary matrix with unit diagonal, in digit order (digit 0 is
    // the most significant bit): output digit i depends on input digits 0..i. Applying it to
    // every direction number scrambles the net while keeping its (t, m, s) property.
    std::array<std::uint32_t, 32> row{};
    for (int i = 0; i < 32; ++i) {
      const std::uint32_t diag = 1u << (31 - i);
      const std::uint32_t above = i == 0 ? 0u : ~((diag << 1) - 1u);  // more significant digits
      row[i] = diag | (static_cast<std::uint32_t>(rng()) & above);
    }
    for (int k = 0; k < 32; ++k) {
      std::uint32_t out = 0;
      for (int i = 0; i < 32; ++i)
        if (std::popcount(row[i] & v_[d][k]) & 1) out |= 1u << (31 - i);
      v_[d][k] = out;
    }
    x_[d] = static_cast<std::uint32_t>(rng());  // digital shift
  }
}

std::array<double, 3> Sobol3::next() {
  constexpr double scale = 1.0 / 4294967296.0;
  const std::array<double, 3> p{x_[0] * scale, x_[1] * scale, x_[2] * scale};
  // Gray-code update (Antonov-Saleev): flip the direction of the lowest zero bit of n.
  const int c = std::countr_one(n_);
  if (c < 32) {
    x_[0] ^= v_[0][c];
    x_[1] ^= v_[1][c];
    x_[2] ^= v_[2][c];
  }
  ++n_;
  return p;
}

namespace {

// One replicate: raw moments over the tight box with n points.
RawMoments replicate(const PolySuperellipsoid& shape, Sobol3& seq, std::uint64_t n) {
  const auto& r = shape.radii();
  const Vec3 lo(-r[RxNeg], -r[RyNeg], -r[RzNeg]);
  const Vec3 size(r[RxPos] + r[RxNeg], r[RyPos] + r[RyNeg], r[RzPos] + r[RzNeg]);
  // Accumulate about the box centre-ish origin (the geometric centre is inside the box),
  // in long double-free plain sums: n <= 2^32 and terms are O(r^2), so the relative
  // rounding of the sums stays far below the QMC error.
  double count = 0, sx = 0, sy = 0, sz = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto u = seq.next();
    const Vec3 p(lo.x() + size.x() * u[0], lo.y() + size.y() * u[1], lo.z() + size.z() * u[2]);
    if (shape.inside_outside(p) <= 1.0) {
      count += 1;
      sx += p.x(), sy += p.y(), sz += p.z();
      sxx += p.x() * p.x(), syy += p.y() * p.y(), szz += p.z() * p.z();
      sxy += p.x() * p.y(), sxz += p.x() * p.z(), syz += p.y() * p.z();
    }
  }
  const double w = size.prod() / static_cast<double>(n);
  RawMoments m;
  m.volume = w * count;
  m.first = w * Vec3(sx, sy, sz);
  m.second << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
  m.second *= w;
  return m;
}

}  // namespace

QmcEstimate qmc_mass_properties(const PolySuperellipsoid& shape, const QmcOptions& options, double density) {
  if (options.samples == 0) throw std::invalid_argument("qmc: samples must be > 0");
  if (options.samples > (std::uint64_t{1} << 32)) throw std::invalid_argument("qmc: samples must be <= 2^32");
  if (options.replicates < 1) throw std::invalid_argument("qmc: replicates must be >= 1");
  if (!options.scramble && options.replicates != 1)
    throw std::invalid_argument("qmc: an unscrambled sequence gives identical replicates; use replicates = 1");

  const int k = options.replicates;
  std::vector<MassProperties> reps;
  reps.reserve(k);
  QmcEstimate est;
  for (int i = 0; i < k; ++i) {
    Sobol3 seq = options.scramble ? Sobol3(options.seed + static_cast<std::uint64_t>(i)) : Sobol3();
    const RawMoments m = replicate(shape, seq, options.samples);
    est.moments.volume += m.volume / k;
    est.moments.first += m.first / k;
    est.moments.second += m.second / k;
    if (m.volume > 0) reps.push_back(mass_properties_from_moments(m, density));
  }
  est.evaluations = options.samples * static_cast<std::uint64_t>(k);
  est.properties = mass_properties_from_moments(est.moments, density);

  constexpr double inf = std::numeric_limits<double>::infinity();
  if (k < 2 || static_cast<int>(reps.size()) != k) {
    est.volume_error = inf;
    est.mass_centre_error.setConstant(inf);
    est.inertia_error.setConstant(inf);
    return est;
  }
  // Sample standard deviation over replicates, divided by sqrt(k): the standard error of the
  // pooled mean (each replicate is unbiased and the replicates are independent).
  auto se = [k](auto get) {
    double mean = 0, sq = 0;
    for (int i = 0; i < k; ++i) mean += get(i);
    mean /= k;
    for (int i = 0; i < k; ++i) sq += (get(i) - mean) * (get(i) - mean);
    return std::sqrt(sq / (k - 1) / k);
  };
  est.volume_error = se([&](int i) { return reps[i].volume; });
  for (int a = 0; a < 3; ++a) {
    est.mass_centre_error[a] = se([&](int i) { return reps[i].mass_centre[a]; });
    for (int b = 0; b < 3; ++b) est.inertia_error(a, b) = se([&](int i) { return reps[i].inertia(a, b); });
  }
  return est;
}

}  // namespace grains
