// Recovery demonstrations: taking over at step 0 is the expert's own demonstration byte for
// byte; taking over later, or where the policy stalls, records only the expert's part, from
// the state the policy left, and still finishes the task; bad takeovers are refused with
// their values.
#include "actor/takeover_recorder.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "actor/sim/init_states.h"
#include "tests/actor/sim/test_env.h"

namespace evolve {
namespace {

class TakeoverRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    policy.Init(&params, 3);
    env = testing::MakeEnv("object", 2, 64);
    ASSERT_NE(env, nullptr);
    std::string error;
    renderer = SceneRenderer::Create(env->model(), 64, &error);
    ASSERT_NE(renderer, nullptr) << error;
    rollout = std::make_unique<PolicyRollout>(policy, *env, *renderer);
    o.expert.retries = 2;
  }
  VlaPolicy policy{VlaPolicy::Config{64, 16}};
  nn::Vec params;
  std::unique_ptr<SimEnv> env;
  std::unique_ptr<SceneRenderer> renderer;
  std::unique_ptr<PolicyRollout> rollout;
  TakeoverOptions o;
  const uint64_t init = InitSeed(SeedUse::kDemo, 900);
};

TEST_F(TakeoverRecorderTest, AtStepZeroItIsTheExpertsDemonstration) {
  o.expert.retries = 0;
  Demo taken, own;
  const TakeoverOutcome t = RecordTakeoverEpisode(*env, *renderer, *rollout, params.data(), init, 11, o, &taken);
  const EpisodeOutcome e = RecordExpertEpisode(*env, renderer.get(), init, 11, &own);
  ASSERT_TRUE(e.success);
  EXPECT_EQ(t.policy_steps, 0);
  EXPECT_FALSE(t.policy_finished);
  EXPECT_EQ(t.expert.steps, e.steps);
  EXPECT_EQ(taken.actions, own.actions);
  EXPECT_EQ(taken.agentview, own.agentview);
  EXPECT_EQ(taken.init_seed, init);
}

TEST_F(TakeoverRecorderTest, LaterItRecordsTheExpertFromThePolicysState) {
  env->Reset(init);
  const auto reset_ee = env->GetProprio().ee_pos;
  o.takeover_step = 60;
  o.temperature = 1.0f;  // the untrained policy, sampled: it moves the arm away
  o.policy_seed = 5;
  Demo demo;
  const TakeoverOutcome t = RecordTakeoverEpisode(*env, *renderer, *rollout, params.data(), init, 11, o, &demo);
  ASSERT_FALSE(t.policy_finished);
  EXPECT_EQ(t.policy_steps, 60);
  EXPECT_TRUE(t.expert.success) << "the expert finishes from where the policy left it";
  EXPECT_LE(t.policy_steps + t.expert.steps, env->task().max_steps);
  ASSERT_EQ(demo.num_samples(), t.expert.steps) << "only the expert's part is recorded";
  double moved = 0;
  for (int i = 0; i < 3; ++i) moved += std::abs(demo.ee_pos[i] - reset_ee[i]);
  EXPECT_GT(moved, 0.01) << "the first recorded frame is the policy's last state, not the reset";
  EXPECT_EQ(demo.agentview.size(), static_cast<size_t>(demo.num_samples()) * 64 * 64 * 3);
}

TEST_F(TakeoverRecorderTest, AtAStallTheExpertTakesOverWhereThePolicyStopped) {
  // The untrained policy's argmax drives the hand to a limit of its reach and keeps it
  // there: a stall, 20 steps within 3 cm with no sub-goal changing.
  o.stall_window = 20;
  Demo demo;
  const TakeoverOutcome t = RecordTakeoverEpisode(*env, *renderer, *rollout, params.data(), init, 11, o, &demo);
  ASSERT_FALSE(t.policy_finished);
  ASSERT_FALSE(t.no_stall) << "the policy ran " << t.policy_steps << " steps without a stall";
  EXPECT_GE(t.policy_steps, 20);
  EXPECT_LT(t.policy_steps, env->task().max_steps);
  EXPECT_TRUE(t.expert.success);
  ASSERT_EQ(demo.num_samples(), t.expert.steps);
  // With a reach of zero no hand keeps still enough: the policy runs the whole episode
  // without a stall, and nothing is recorded.
  o.stall_reach = 0.0;
  const TakeoverOutcome none = RecordTakeoverEpisode(*env, *renderer, *rollout, params.data(), init, 11, o, &demo);
  EXPECT_TRUE(none.no_stall);
  EXPECT_EQ(none.policy_steps, env->task().max_steps);
}

TEST_F(TakeoverRecorderTest, BadTakeoversAreRefusedWithTheirValues) {
  Demo demo;
  o.takeover_step = env->task().max_steps;
  try {
    RecordTakeoverEpisode(*env, *renderer, *rollout, params.data(), init, 11, o, &demo);
    FAIL() << "a takeover at the last step was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(env->task().max_steps)), std::string::npos) << e.what();
  }
  o.takeover_step = 0;
  o.stall_window = -1;
  EXPECT_THROW(RecordTakeoverEpisode(*env, *renderer, *rollout, params.data(), init, 11, o, &demo),
               std::invalid_argument);
  o.stall_window = 0;
  o.takeover_step = 10;
  o.expert.retries = 0;
  EXPECT_THROW(RecordTakeoverEpisode(*env, *renderer, *rollout, params.data(), init, 11, o, &demo),
               std::invalid_argument);
}

}  // namespace
}  // namespace evolve
