// SimEnv: action semantics, determinism, and unstable physics as a status, not a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "actor/sim/init_states.h"
#include "actor/sim/sim_env.h"
#include "actor/sim/suites.h"
#include "tests/actor/sim/test_env.h"

namespace evolve {
namespace {

using testing::MakeEnv;

TEST(SimEnv, PositionActionMovesTheGripperByTheScaledDelta) {
  auto env = MakeEnv("object", 0);
  const auto before = env->GetProprio().ee_pos;
  Action a{};
  a[0] = 1.0;  // full +x
  for (int i = 0; i < 5; ++i) ASSERT_EQ(env->Step(a), StepStatus::kOk);
  Action hold{};
  for (int i = 0; i < 5; ++i) env->Step(hold);
  const auto after = env->GetProprio().ee_pos;
  EXPECT_NEAR(after[0] - before[0], 5 * ControlSpec::kMaxDeltaPos, 0.01);
  EXPECT_NEAR(after[1] - before[1], 0.0, 0.005);
  EXPECT_EQ(env->steps(), 10);
}

TEST(SimEnv, GripperActionClosesAndOpensTheFingers) {
  auto env = MakeEnv("object", 0);
  Action a{};
  a[6] = 1.0;
  for (int i = 0; i < 10; ++i) env->Step(a);
  EXPECT_LT(env->GetProprio().gripper[0], 0.005);
  a[6] = -1.0;
  for (int i = 0; i < 10; ++i) env->Step(a);
  EXPECT_GT(env->GetProprio().gripper[0], 0.04);
}

TEST(SimEnv, ResetIsDeterministicPerSeedAndDiffersAcrossSeeds) {
  auto a = MakeEnv("spatial", 2), b = MakeEnv("spatial", 2);
  a->Reset(InitSeed(SeedUse::kEval, 7));
  b->Reset(InitSeed(SeedUse::kEval, 7));
  for (int i = 0; i < a->model()->nq; ++i) ASSERT_EQ(a->data()->qpos[i], b->data()->qpos[i]);
  b->Reset(InitSeed(SeedUse::kEval, 8));
  double diff = 0;
  for (int i = 0; i < a->model()->nq; ++i) diff += std::abs(a->data()->qpos[i] - b->data()->qpos[i]);
  EXPECT_GT(diff, 1e-3);
}

// The validation states are other placements than the evaluation states of the same index.
TEST(SimEnv, ValidationStatesAreNotTheEvaluationStates) {
  auto a = MakeEnv("object", 4), b = MakeEnv("object", 4);
  for (uint64_t k : {0, 49}) {
    a->Reset(InitSeed(SeedUse::kEval, k));
    b->Reset(InitSeed(SeedUse::kValidation, k));
    double diff = 0;
    for (int i = 0; i < a->model()->nq; ++i) diff += std::abs(a->data()->qpos[i] - b->data()->qpos[i]);
    EXPECT_GT(diff, 1e-3) << k;
  }
}

TEST(SimEnv, NonFiniteActionsAreIgnoredNotPropagated) {
  auto env = MakeEnv("goal", 8);
  Action a{};
  a[0] = std::numeric_limits<double>::quiet_NaN();
  a[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(env->Step(a), StepStatus::kOk);
  for (double v : env->GetProprio().ee_pos) EXPECT_TRUE(std::isfinite(v));
}

TEST(SimEnv, NanInTheStateEndsTheEpisodeWithUnstableStatus) {
  auto env = MakeEnv("goal", 8);
  env->mutable_data()->qvel[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(env->Step(Action{}), StepStatus::kUnstable);
  EXPECT_TRUE(env->unstable());
  EXPECT_EQ(env->Step(Action{}), StepStatus::kUnstable) << "stays over until Reset";
  env->Reset(0);
  EXPECT_FALSE(env->unstable());
  EXPECT_EQ(env->Step(Action{}), StepStatus::kOk);
}

TEST(SimEnv, ExplodingStateEndsTheEpisodeWithUnstableStatus) {
  auto env = MakeEnv("goal", 8);
  env->mutable_data()->qvel[env->model()->nv - 1] = 1e9;
  EXPECT_EQ(env->Step(Action{}), StepStatus::kUnstable);
}

TEST(SimEnv, LookupsNameWhatIsMissing) {
  auto env = MakeEnv("goal", 8);
  try {
    env->BodyPos("unicorn");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unicorn"), std::string::npos);
  }
}

}  // namespace
}  // namespace evolve
