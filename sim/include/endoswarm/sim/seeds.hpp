// Seeds for runs: one run's seed derives from the experiment (or sweep) seed,
// its robot count and its repetition, so that a run can be rerun alone with
// `endoswarm run --seed` and gives the same result whatever else was swept.
#pragma once

#include <cstdint>

namespace endoswarm::sim {

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mix.
constexpr std::uint64_t mix_seed(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The seed of repetition `repetition` (0-based) with `robots` robots in an
/// experiment seeded with `experiment_seed`. Kept below 2^53 so that it
/// survives a round trip through JSON numbers in any client.
constexpr std::uint64_t run_seed(std::uint64_t experiment_seed, std::uint32_t robots,
                                 std::uint32_t repetition) noexcept {
  const std::uint64_t h =
      mix_seed(mix_seed(experiment_seed) ^ (std::uint64_t{robots} << 32 | repetition));
  return h >> 11;
}

}  // namespace endoswarm::sim
