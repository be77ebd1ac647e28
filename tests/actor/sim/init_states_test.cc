#include <gtest/gtest.h>

#include "actor/sim/init_states.h"

namespace evolve {
namespace {

TEST(InitStates, RangesAreDisjoint) {
  EXPECT_LT(InitSeed(SeedUse::kEval, kEvalInitStates - 1), InitSeed(SeedUse::kDemo, 0));
  EXPECT_LT(InitSeed(SeedUse::kDemo, kSeedRangeSize - 1), InitSeed(SeedUse::kCritic, 0));
  EXPECT_LT(InitSeed(SeedUse::kCritic, kSeedRangeSize - 1), InitSeed(SeedUse::kTtt, 0));
  EXPECT_LT(InitSeed(SeedUse::kTtt, kSeedRangeSize - 1), InitSeed(SeedUse::kValidation, 0));
  EXPECT_THROW(InitSeed(SeedUse::kEval, kEvalInitStates), std::out_of_range);
  EXPECT_THROW(InitSeed(SeedUse::kValidation, kEvalInitStates), std::out_of_range);
  EXPECT_THROW(InitSeed(SeedUse::kTtt, kSeedRangeSize), std::out_of_range);
}

TEST(InitStates, TheIterationOfATestTimeSeedIsRecovered) {
  for (uint64_t run : {0, 1, 2, 9, 17}) {
    for (int it : {0, 1, 15, 63, 999})
      for (int task : {0, 9})
        for (int attempt : {0, 2}) EXPECT_EQ(TttIterationOfInitSeed(run, TttInitSeed(run, it, task, attempt)), it) << run;
  }
  EXPECT_EQ(TttIterationOfInitSeed(0, InitSeed(SeedUse::kCritic, 5)), -1);
}

TEST(InitStates, PlacementSeedDependsOnTaskAndSeed) {
  EXPECT_EQ(InitStateRngSeed("a", 1), InitStateRngSeed("a", 1));
  EXPECT_NE(InitStateRngSeed("a", 1), InitStateRngSeed("a", 2));
  EXPECT_NE(InitStateRngSeed("a", 1), InitStateRngSeed("b", 1));
}

}  // namespace
}  // namespace evolve
