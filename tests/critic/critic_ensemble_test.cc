#include "critic/critic_ensemble.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace evolve {
namespace {

TEST(CriticEnsemble, CombinesAsComputedByHand) {
  const std::vector<double> v = {90, 60, 30};  // mean 60, population sd sqrt(600) = 24.49
  EXPECT_DOUBLE_EQ(EnsembleRule::FromName("min").Combine(v), 30);
  EXPECT_DOUBLE_EQ(EnsembleRule::FromName("mean").Combine(v), 60);
  EXPECT_NEAR(EnsembleRule::FromName("mean-std", 1.0).Combine(v), 60 - 24.494897, 1e-5);
  EXPECT_DOUBLE_EQ(EnsembleRule::FromName("mean-std", 0.0).Combine(v), 60);
  // Never below the lowest member: mean - 3 sd = -13.5 is clamped to 30.
  EXPECT_DOUBLE_EQ(EnsembleRule::FromName("mean-std", 3.0).Combine(v), 30);
  // One member: every rule is that member.
  for (const char* n : {"min", "mean", "mean-std"}) EXPECT_DOUBLE_EQ(EnsembleRule::FromName(n).Combine({-42}), -42);
  // Members that agree: no penalty.
  EXPECT_DOUBLE_EQ(EnsembleRule::FromName("mean-std", 2.0).Combine({70, 70, 70}), 70);
}

TEST(CriticEnsemble, BadInputIsRefusedWithWhatWasWrong) {
  try {
    EnsembleRule::FromName("max");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'max' (accepted: min, mean, mean-std)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EnsembleRule::FromName("mean-std", -1), std::invalid_argument);
  EXPECT_THROW(EnsembleRule::FromName("min").Combine({}), std::invalid_argument);
  EXPECT_EQ(EnsembleRule::FromName("mean-std", 1.5).name(), "mean-std");
}

}  // namespace
}  // namespace evolve
