#pragma once
/// @file
/// sin/cos and atan2 as straight-line arithmetic, for the batched inner loops of the kinematics
/// (ForwardKinematicsBatch, the GA's fitness). They give the same values as the C library to
/// within an ulp or two, but contain no calls and no branches, so a loop over them vectorises;
/// the C library's versions are calls the compiler cannot vectorise (without -ffast-math).
/// Coefficients are Cephes' (S. Moshier) double-precision minimax polynomials.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

/// Marks a function whose loops use these: it is compiled twice, for AVX2 and for the baseline
/// x86-64 (SSE2), and the loader picks the one the CPU runs (GCC/Clang function multiversioning,
/// ELF ifunc). The same operations in the same order either way, so the results are identical
/// (the build is ISO C++, so no multiply-adds are fused). Elsewhere it is empty, and in a build
/// with -DGRASPKIT_NO_SIMD_CLONES (the baseline of the speed-up log, docs/kinematics.md).
#if defined(__x86_64__) && defined(__linux__) && (defined(__GNUC__) || defined(__clang__)) && \
    !defined(GRASPKIT_NO_SIMD_CLONES)
#define GRASPKIT_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define GRASPKIT_SIMD_CLONES
#endif

namespace graspkit::fast_math {

namespace detail {
inline std::uint64_t Bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
inline double FromBits(std::uint64_t b) {
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}
}  // namespace detail

/// sin(x) and cos(x): a three-part Cody-Waite reduction by π/2, then minimax polynomials on
/// [−π/4, π/4]. Within 1 ulp of std::sin/std::cos for |x| < 1e6 (beyond, the reduction loses
/// accuracy).
inline void SinCos(double x, double* s, double* c) {
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kP1 = 1.57079625129699707031, kP2 = 7.54978941586159635336e-8,
                   kP3 = 5.39030285815811905290e-15;
  constexpr double kRound = 6755399441055744.0;  // 1.5·2⁵²: adding it rounds to an integer
  // t carries k = round(2x/π) in its low mantissa bits, so k mod 4 is t's bit pattern mod 4.
  const double t = x * kTwoOverPi + kRound;
  const double k = t - kRound;
  const double r = ((x - k * kP1) - k * kP2) - k * kP3;
  const double z = r * r;
  const double ps = ((((1.58962301576546568060e-10 * z - 2.50507477628578072866e-8) * z +
                       2.75573136213857245213e-6) * z - 1.98412698295895385996e-4) * z +
                     8.33333333332211858878e-3) * z - 1.66666666666666307295e-1;
  const double pc = ((((-1.13585365213876817300e-11 * z + 2.08757008419747316778e-9) * z -
                       2.75573141792967388112e-7) * z + 2.48015872888517045348e-5) * z -
                     1.38888888888730564116e-3) * z + 4.16666666666665929218e-2;
  const std::uint64_t sb = detail::Bits(r + r * z * ps);
  const std::uint64_t cb = detail::Bits(1.0 - 0.5 * z + z * z * pc);
  // Quadrant k mod 4: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s): swap on odd k, then
  // flip the sign bits.
  const std::uint64_t kb = detail::Bits(t);
  const std::uint64_t swap = 0 - (kb & 1);
  *s = detail::FromBits(((cb & swap) | (sb & ~swap)) ^ ((kb & 2) << 62));
  *c = detail::FromBits(((sb & swap) | (cb & ~swap)) ^ (((kb + 1) & 2) << 62));
}

/// All ones when a < b (a − b negative), else zero: a comparison without a floating-point
/// compare instruction, which keeps loops vectorisable under the default -ftrapping-math.
inline std::uint64_t LessMask(double a, double b) { return 0 - (detail::Bits(a - b) >> 63); }

/// a where mask is all ones, b where it is zero.
inline double Select(std::uint64_t mask, double a, double b) {
  return detail::FromBits((detail::Bits(a) & mask) | (detail::Bits(b) & ~mask));
}

/// atan2(y, x) in [−π, π]: atan of min(|x|, |y|)/max(|x|, |y|) ∈ [0, 1] by Cephes' polynomial
/// (with its reduction about 1 for t > 0.66), then the octant and quadrant by selects.
/// Absolute error below 5e-16 against std::atan2 for finite arguments; atan2(±0, x ≥ +0) = ±0,
/// atan2(±0, −0 or x < 0) = ±π as in C. Infinities and NaN are not treated.
inline double Atan2(double y, double x) {
  constexpr double kPi = 3.14159265358979323846, kPiOver2 = 1.57079632679489661923,
                   kPiOver4 = 0.78539816339744830962, kMoreBits = 6.123233995736765886130e-17;
  const double ax = std::abs(x), ay = std::abs(y);
  const double t = std::min(ax, ay) / std::max(std::max(ax, ay), 1e-300);
  const std::uint64_t mid = LessMask(0.66, t);
  const double w = Select(mid, (t - 1.0) / (t + 1.0), t);
  const double z = w * w;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z -
                     7.500855792314704667340e1) * z - 1.228866684490136173410e2) * z -
                   6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                     4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z +
                   1.945506571482613964425e2;
  double r = Select(mid, kPiOver4, 0.0) + (w * (z * p / q) + w + Select(mid, 0.5 * kMoreBits, 0.0));
  r = Select(LessMask(ax, ay), kPiOver2 - r, r);               // |y| > |x|: the other octant
  r = Select(0 - (detail::Bits(x) >> 63), kPi - r, r);          // x negative (sign bit)
  return std::copysign(r, y);
}

}  // namespace graspkit::fast_math
