#pragma once
/// @file
/// Seed ranges of init states. Every task draws its init states from one distribution, and
/// the ranges below keep the uses apart: a gain measured on the 50 evaluation states is a
/// gain on states never used for demonstrations, critic data or test-time training.
/// Pure functions; thread-safe.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace evolve {

/// What an init state is for.
enum class SeedUse { kEval, kDemo, kCritic, kTtt, kValidation };

/// Evaluation states: seeds [0, 50). Demonstrations: [1e6, 2e6). Critic data: [2e6, 3e6).
/// Test-time training: [3e6, 4e6). Validation states: [4e6, 4e6 + 50), as many as the
/// evaluation's, for choosing a setting (an evaluation option, say) without looking at the
/// states it is then reported on.
inline constexpr int kEvalInitStates = 50;
inline constexpr uint64_t kSeedRangeSize = 1000000;

inline uint64_t SeedRangeBase(SeedUse use) {
  switch (use) {
    case SeedUse::kEval: return 0;
    case SeedUse::kDemo: return 1 * kSeedRangeSize;
    case SeedUse::kCritic: return 2 * kSeedRangeSize;
    case SeedUse::kTtt: return 3 * kSeedRangeSize;
    case SeedUse::kValidation: return 4 * kSeedRangeSize;
  }
  return 0;
}

/// The init seed of the `index`-th state for `use`. Throws when index leaves the range.
inline uint64_t InitSeed(SeedUse use, uint64_t index) {
  const uint64_t limit = use == SeedUse::kEval || use == SeedUse::kValidation ? kEvalInitStates : kSeedRangeSize;
  if (index >= limit) {
    throw std::out_of_range("init-state index must be < " + std::to_string(limit) + ", got " +
                            std::to_string(index));
  }
  return SeedRangeBase(use) + index;
}

/// The test-time init state of a group: run seed, TTT iteration, task index and refill
/// attempt (dynamic sampling) pick a state of the TTT range, never an evaluation state.
/// The single-process loop and the coordinator use the same one, so their runs compare.
inline uint64_t TttInitSeed(uint64_t run_seed, int iteration, int task, int attempt) {
  return InitSeed(SeedUse::kTtt, (run_seed * 100003 + static_cast<uint64_t>(iteration) * 1000 +
                                  static_cast<uint64_t>(task) * 10 + static_cast<uint64_t>(attempt)) %
                                     kSeedRangeSize);
}

/// The TTT iteration a test-time init seed of run `run_seed` was drawn for (the inverse of
/// TttInitSeed in its iteration, for iterations below 1000); -1 for a seed outside the
/// test-time range.
inline int TttIterationOfInitSeed(uint64_t run_seed, uint64_t init_seed) {
  const uint64_t base = SeedRangeBase(SeedUse::kTtt);
  if (init_seed < base || init_seed >= base + kSeedRangeSize) return -1;
  const uint64_t offset = (run_seed * 100003) % kSeedRangeSize;
  const uint64_t index = (init_seed - base + kSeedRangeSize - offset) % kSeedRangeSize;
  return static_cast<int>(index / 1000);
}

/// The sampling seed of member `member` of a group started from `init_seed`.
inline uint64_t TttRolloutSeed(uint64_t run_seed, uint64_t init_seed, int member) {
  return init_seed * 31 + static_cast<uint64_t>(member) + 7919 * run_seed;
}

/// SplitMix64-style mix of the task name and the init seed: the RNG seed of the placement.
inline uint64_t InitStateRngSeed(const std::string& task_name, uint64_t init_seed) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : task_name) h = (h ^ c) * 1099511628211ull;
  uint64_t z = h ^ (init_seed + 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace evolve
