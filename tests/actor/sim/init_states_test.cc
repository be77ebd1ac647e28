#include <gtest/gtest.h>

#include "actor/sim/init_states.h"

namespace evolve {
namespace {

TEST(InitStates, RangesAreDisjoint) {
  EXPECT_LT(InitSeed(SeedUse::kEval, kEvalInitStates - 1), InitSeed(SeedUse::kDemo, 0));
  EXPECT_LT(InitSeed(SeedUse::kDemo, kSeedRangeSize - 1), InitSeed(SeedUse::kCritic, 0));
  EXPECT_LT(InitSeed(SeedUse::kCritic, kSeedRangeSize - 1), InitSeed(SeedUse::kTtt, 0));
  EXPECT_THROW(InitSeed(SeedUse::kEval, kEvalInitStates), std::out_of_range);
  EXPECT_THROW(InitSeed(SeedUse::kTtt, kSeedRangeSize), std::out_of_range);
}

TEST(InitStates, PlacementSeedDependsOnTaskAndSeed) {
  EXPECT_EQ(InitStateRngSeed("a", 1), InitStateRngSeed("a", 1));
  EXPECT_NE(InitStateRngSeed("a", 1), InitStateRngSeed("a", 2));
  EXPECT_NE(InitStateRngSeed("a", 1), InitStateRngSeed("b", 1));
}

}  // namespace
}  // namespace evolve
