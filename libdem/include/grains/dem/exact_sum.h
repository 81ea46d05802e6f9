// A sum of doubles that does not depend on the order of its terms: every term is added
// exactly into a fixed-point integer that spans the whole double range (a "long
// accumulator"), and only the final value is rounded. So a sum over particles gives the
// same bits for any particle order, thread count or number of MPI ranks (ranks add their
// accumulators' integer limbs exactly, Comm::sum), which is what makes a run's results
// independent of how it was split.
//
// Cost: a term is an exponent split and three integer additions (no branch on magnitude,
// no libm); an accumulator is ~560 bytes, so it is meant for the sums a step or an output
// takes (wall loads, energies, stresses), not for one per particle.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::dem {

class ExactSum {
 public:
  // A double is M 2^E with |M| < 2^53 and E >= -1074; bit 0 of the accumulator is 2^-1074
  // and the largest finite double's top bit is bit 2097. 32-bit digits held in 64-bit limbs
  // leave room for 2^31 terms before carries must be propagated (normalise() does it on
  // the way, long before).
  static constexpr int kLimbs = 68;
  static constexpr int kBias = 1074;

  void add(double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, 8);
    const int ex = static_cast<int>((u >> 52) & 0x7ff);
    std::uint64_t m = u & ((std::uint64_t{1} << 52) - 1);
    if (ex == 0x7ff) {  // inf or NaN: the sum is what a plain sum would have become
      special_ += x;
      return;
    }
    if (ex == 0) {
      if (m == 0) return;  // +-0
    } else {
      m |= std::uint64_t{1} << 52;
    }
    const int pos = (ex == 0 ? 1 : ex) - 1;  // bit position of M's lowest bit (E + kBias)
    const int limb = pos >> 5, shift = pos & 31;
    // M 2^shift < 2^85 as three 32-bit digits: the low 64 bits, and what the shift pushed out.
    const std::uint64_t low = m << shift, high = shift ? m >> (64 - shift) : 0;
    const auto d0 = static_cast<std::int64_t>(low & 0xffffffffu);
    const auto d1 = static_cast<std::int64_t>(low >> 32);
    const auto d2 = static_cast<std::int64_t>(high);
    if (u >> 63) {
      d_[limb] -= d0, d_[limb + 1] -= d1, d_[limb + 2] -= d2;
    } else {
      d_[limb] += d0, d_[limb + 1] += d1, d_[limb + 2] += d2;
    }
    if (++terms_ >= kTermsBeforeCarry) normalise();
  }
  ExactSum& operator+=(double x) {
    add(x);
    return *this;
  }
  // Exact: this + other (the other's limbs added; carries propagated when needed).
  void merge(const ExactSum& o) {
    ExactSum b = o;
    b.normalise();
    normalise();
    for (int k = 0; k < kLimbs; ++k) d_[k] += b.d_[k];  // digits < 2^32 each: no overflow
    special_ += o.special_;
    normalise();
  }
  // The sum rounded to a double: a function of the exact sum alone, so equal sums give equal
  // bits (within one unit in the last place of the correctly rounded sum).
  double value() const {
    if (special_ != 0 || std::isnan(special_)) return special_;
    ExactSum a = *this;
    a.normalise();
    bool negative = a.d_[kLimbs - 1] < 0;
    if (negative) {
      for (auto& d : a.d_) d = -d;
      a.normalise();
    }
    int top = kLimbs - 1;
    while (top >= 0 && a.d_[top] == 0) --top;
    if (top < 0) return 0.0;
    // The top 64 bits, made exactly, rounded once; the next digit's share added after.
    const std::uint64_t hi = (static_cast<std::uint64_t>(a.d_[top]) << 32) |
                             static_cast<std::uint64_t>(top > 0 ? a.d_[top - 1] : 0);
    const int e_hi = 32 * (top - 1) - kBias;
    double r = std::ldexp(static_cast<double>(hi), e_hi);
    if (top > 1) r += std::ldexp(static_cast<double>(a.d_[top - 2]), e_hi - 32);
    return negative ? -r : r;
  }
  // The limbs in a canonical form (carries propagated), for an exact sum over ranks:
  // Comm::sum of every rank's normalised limbs, then normalise() again.
  std::int64_t* limbs() { return d_.data(); }
  void normalise() {
    for (int k = 0; k + 1 < kLimbs; ++k) {
      const std::int64_t carry = d_[k] >> 32;  // floor division by 2^32
      d_[k] -= carry * (std::int64_t{1} << 32);
      d_[k + 1] += carry;
    }
    terms_ = 0;
  }
  void clear() { *this = ExactSum{}; }
  // The non-finite part (inf or NaN terms), kept beside the limbs (Comm carries it as a max
  // of flags: see sum_over()).
  double special() const { return special_; }
  void set_special(double s) { special_ = s; }

 private:
  static constexpr std::int64_t kTermsBeforeCarry = std::int64_t{1} << 30;
  std::array<std::int64_t, kLimbs> d_{};
  double special_ = 0;
  std::int64_t terms_ = 0;
};

// Three exact sums: a force or a torque.
struct ExactSum3 {
  ExactSum c[3];
  void add(const Vec3& v) {
    c[0].add(v.x());
    c[1].add(v.y());
    c[2].add(v.z());
  }
  void merge(const ExactSum3& o) {
    for (int k = 0; k < 3; ++k) c[k].merge(o.c[k]);
  }
  Vec3 value() const { return Vec3(c[0].value(), c[1].value(), c[2].value()); }
};

}  // namespace grains::dem
