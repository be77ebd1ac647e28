// The policy's own rollouts as critic training data: every stride-th frame kept with a
// label from the oracle's goal predicates, the same rollouts for the same seed, other init
// states for another seed, and bad options refused with their values.
#include "actor/policy_critic_rollouts.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "actor/sim/suites.h"

namespace evolve {
namespace {

class PolicyCriticRolloutsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    suite = FindSuite("object");
    suite.tasks.resize(1);
    policy.Init(&p, 3);
    o = {.per_task = 2, .image = 32, .seed = 0, .temperature = 1.0f, .stride = 4, .policy = &policy,
         .params = p.data()};
  }
  SuiteSpec suite;
  VlaPolicy policy{VlaPolicy::Config{64, 16}};
  nn::Vec p;
  PolicyCriticRolloutOptions o;
};

TEST_F(PolicyCriticRolloutsTest, EveryStrideThFrameWithALabelFromTheOracle) {
  int reported = 0;
  const auto made = BuildPolicyCriticRollouts(suite, o, [&](int done, int total) {
    ++reported;
    EXPECT_EQ(total, 2);
    EXPECT_EQ(done, reported);
  });
  ASSERT_EQ(made.size(), 2u);
  EXPECT_EQ(reported, 2);
  const int max_steps = suite.tasks[0].max_steps;
  for (const auto& r : made) {
    ASSERT_EQ(r.agentview.size(), r.progress.size());
    ASSERT_EQ(r.eye_in_hand.size(), r.progress.size());
    EXPECT_EQ(r.agentview[0].size(), 32u * 32 * 3);
    EXPECT_EQ(r.instruction, suite.tasks[0].instruction);
    EXPECT_EQ(r.progress[0], 0.0f);
    for (float v : r.progress) {
      EXPECT_GE(v, 0.0f);
      EXPECT_LE(v, 1.0f);
    }
    if (r.kind == "policy-failure") {
      // Frames 0, 4, 8, ... and the last step: a failure runs to the horizon.
      EXPECT_EQ(r.frames(), max_steps / 4 + 1 + (max_steps % 4 != 0)) << "max_steps " << max_steps;
      for (float v : r.progress) EXPECT_LT(v, 1.0f) << "a failure never reaches full progress";
    } else {
      ASSERT_EQ(r.kind, "policy-success");
      EXPECT_EQ(r.progress.back(), 1.0f);
    }
  }
  // Rollouts of different init states.
  EXPECT_NE(made[0].agentview[0], made[1].agentview[0]);
}

TEST_F(PolicyCriticRolloutsTest, TheSameSeedMakesTheSameRolloutsAndAnotherOtherOnes) {
  o.per_task = 1;
  const auto a = BuildPolicyCriticRollouts(suite, o, {});
  const auto b = BuildPolicyCriticRollouts(suite, o, {});
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a[0].agentview, b[0].agentview);
  EXPECT_EQ(a[0].eye_in_hand, b[0].eye_in_hand);
  EXPECT_EQ(a[0].progress, b[0].progress);
  o.seed = 1;
  const auto c = BuildPolicyCriticRollouts(suite, o, {});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NE(c[0].agentview[0], a[0].agentview[0]);
}

TEST_F(PolicyCriticRolloutsTest, ASuccessIsHeldStillAtFullProgressWhenAsked) {
  // goal's task 0 with a goal that holds from the start (the bottom drawer closed): the
  // untrained policy succeeds at its first step.
  SuiteSpec goal = FindSuite("goal");
  goal.tasks = {goal.tasks[0]};
  goal.tasks[0].goal = {{PredicateKind::kClosed, "cabinet_bottom_drawer", ""}};
  o.per_task = 1;
  const auto plain = BuildPolicyCriticRollouts(goal, o, {});
  ASSERT_EQ(plain.size(), 1u);
  ASSERT_EQ(plain[0].kind, "policy-success");
  o.success_hold = 32;
  const auto held = BuildPolicyCriticRollouts(goal, o, {});
  ASSERT_EQ(held.size(), 1u);
  ASSERT_EQ(held[0].kind, "policy-success");
  // The same rollout, then a frame every 4 steps of the hold, each at full progress.
  ASSERT_EQ(held[0].frames(), plain[0].frames() + 32 / 4);
  EXPECT_EQ(held[0].agentview[plain[0].frames() - 1], plain[0].agentview.back());
  for (int t = plain[0].frames(); t < held[0].frames(); ++t) EXPECT_EQ(held[0].progress[t], 1.0f) << "hold frame " << t;
  // A failure is not held: object's task 0 runs to the horizon either way.
  const auto failure = BuildPolicyCriticRollouts(suite, o, {});
  ASSERT_EQ(failure.size(), 1u);
  ASSERT_EQ(failure[0].kind, "policy-failure");
  const int max_steps = suite.tasks[0].max_steps;
  EXPECT_EQ(failure[0].frames(), max_steps / 4 + 1 + (max_steps % 4 != 0));
}

TEST_F(PolicyCriticRolloutsTest, BadOptionsAreRefusedWithTheirValues) {
  const std::pair<PolicyCriticRolloutOptions, const char*> bad[] = {
      {{.per_task = -1, .policy = &policy, .params = p.data()}, "per_task must be in [0, 1000], got -1"},
      {{.seed = 4, .policy = &policy, .params = p.data()}, "seed must be in [0, 4), got 4"},
      {{.stride = 0, .policy = &policy, .params = p.data()}, "stride must be in [1, 64], got 0"},
      {{.temperature = 0, .policy = &policy, .params = p.data()}, "temperature must be > 0"},
      {{.success_hold = 65, .policy = &policy, .params = p.data()}, "success_hold must be in [0, 64], got 65"},
      {{.policy = nullptr}, "no policy or no parameters"}};
  for (const auto& [options, want] : bad) {
    try {
      BuildPolicyCriticRollouts(suite, options, {});
      ADD_FAILURE() << "accepted: " << want;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace evolve
