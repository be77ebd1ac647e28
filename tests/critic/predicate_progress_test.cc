#include "critic/predicate_progress.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace evolve {
namespace {

void ExpectLabels(const std::vector<float>& fraction, const std::vector<float>& want) {
  const std::vector<float> got = PredicateProgressLabels(fraction);
  ASSERT_EQ(got.size(), want.size());
  for (size_t t = 0; t < want.size(); ++t) EXPECT_NEAR(got[t], want[t], 1e-6) << "frame " << t;
}

TEST(PredicateProgress, ASuccessRisesLinearlyBetweenItsSubGoals) {
  // Two predicates: the first holds from frame 4, both from frame 6, then held.
  ExpectLabels({0, 0, 0, 0, 0.5, 0.5, 1, 1}, {0, 0.125, 0.25, 0.375, 0.5, 0.75, 1, 1});
}

TEST(PredicateProgress, AFailureStaysFlatAfterItsLastSubGoal) {
  // One of two sub-goals by frame 2, then nothing more: the rest is no progress.
  ExpectLabels({0, 0, 0.5, 0.5, 0.5, 0.5}, {0, 0.25, 0.5, 0.5, 0.5, 0.5});
  // Nothing achieved: zero throughout, however long it looked busy.
  ExpectLabels({0, 0, 0, 0}, {0, 0, 0, 0});
}

TEST(PredicateProgress, AnUndoneSubGoalSendsProgressBack) {
  // The first sub-goal at frame 2 undone at frame 4 (a drop), redone at frame 5.
  ExpectLabels({0, 0, 0.5, 0.5, 0, 0.5, 0.5}, {0, 0.25, 0.5, 0.5, 0, 0.5, 0.5});
}

TEST(PredicateProgress, APredicateHoldingAtTheStartIsNoProgress) {
  // One of two predicates holds from the start (rebased to 0); the other at frame 2.
  ExpectLabels({0.5, 0.5, 1, 1}, {0, 0.5, 1, 1});
  // Undone below the start: clamped at zero, not negative.
  ExpectLabels({0.5, 0, 0.5}, {0, 0, 0});
}

TEST(PredicateProgress, EmptyAndOneFrame) {
  EXPECT_TRUE(PredicateProgressLabels({}).empty());
  ExpectLabels({1}, {1});
}

TEST(PredicateProgress, AFractionOutsideTheUnitIntervalIsRefusedWithItsFrame) {
  try {
    PredicateProgressLabels({0, 0.5, 1.5});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2 has goal fraction 1.5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace evolve
