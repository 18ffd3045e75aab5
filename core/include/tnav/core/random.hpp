#pragma once
/// @file
/// A fast generator of standard normal numbers for the Monte Carlo paths: xoshiro256++ (Blackman
/// and Vigna) for the bits and Marsaglia and Tsang's ziggurat (256 layers, the double-precision
/// form of Doornik's ZIGNOR) for the normal: about 98.8 % of the draws cost one 64-bit random
/// number, a table look-up and a multiply. Exact (not an approximation of the normal): the
/// rejection steps and the tail sampler make its distribution the normal's to the resolution of
/// the uniforms (2^-53). tests/core/random_test.cpp checks moments and tail probabilities.
///
/// Thread safety: a generator is used by one thread at a time; give each thread its own.

#include <array>
#include <cstdint>
#include <span>

namespace tnav
{

class NormalGenerator
{
public:
  /// Seeds the 256-bit state from `seed` through SplitMix64 (as the xoshiro authors advise).
  explicit NormalGenerator(std::uint64_t seed);

  /// 64 random bits.
  [[nodiscard]] std::uint64_t bits() noexcept
  {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// A uniform number in [0, 1) with 53 random bits.
  [[nodiscard]] double uniform() noexcept { return static_cast<double>(bits() >> 11) * 0x1.0p-53; }

  /// One N(0, 1) number.
  [[nodiscard]] double operator()() noexcept;

  /// Fills `out` with N(0, 1) numbers.
  void fill(std::span<double> out) noexcept;

private:
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  double slow(std::uint64_t r) noexcept;

  std::array<std::uint64_t, 4> s_{};
};

} // namespace tnav
