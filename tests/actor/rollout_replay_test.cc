// The audit's replay: a logged test-time rollout, replayed from its init state and its
// action bins, reaches the actor's final simulator state bit for bit.
#include "actor/rollout_replay.h"

#include <gtest/gtest.h>

#include "actor/scored_rollout.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/suites.h"

namespace evolve {
namespace {

// Object task 2 at 64 pixels with a random small policy, reset to a test-time init state.
class RolloutReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    env = SimEnv::Create(FindTask("object", 2), &error, 64);
    ASSERT_TRUE(env) << error;
    renderer = SceneRenderer::Create(env->model(), 64, &error);
    ASSERT_TRUE(renderer) << error;
    policy.Init(&p, 3);
    env->Reset(init);
  }
  std::unique_ptr<SimEnv> env;
  std::unique_ptr<SceneRenderer> renderer;
  VlaPolicy policy{VlaPolicy::Config{64, 16}};
  nn::Vec p;
  const uint64_t init = InitSeed(SeedUse::kTtt, 17);
};

TEST_F(RolloutReplayTest, ReproducesTheFinalStateBitForBit) {
  std::string error;
  ScoredRolloutOptions o;
  o.horizon = 45;  // not a whole number of chunks: the last chunk is cut short
  o.temperature = 1.0f;
  o.seed = 99;
  o.reward = "oracle";
  const ScoredRollout live = RunScoredRollout(policy, p.data(), *env, *renderer, o, {});
  ASSERT_EQ(live.result.steps, 45);
  const uint64_t live_hash = StateHash(*env);
  const std::vector<double> live_qpos(env->data()->qpos, env->data()->qpos + env->model()->nq);

  auto fresh = SimEnv::Create(FindTask("object", 2), &error, 64);
  ASSERT_TRUE(fresh) << error;
  fresh->Reset(InitSeed(SeedUse::kTtt, 5));  // some other state first: the replay resets
  const ReplayOutcome replay = ReplayRollout(*fresh, init, live.result.chunk_tokens, live.result.steps);
  EXPECT_EQ(replay.steps, 45);
  EXPECT_EQ(replay.state_hash, live_hash);
  for (int i = 0; i < fresh->model()->nq; ++i) EXPECT_EQ(fresh->data()->qpos[i], live_qpos[i]) << "qpos " << i;
  EXPECT_EQ(replay.success_end, live.reward > 0.5) << "the oracle reward and the replay's oracle agree";

  // One bin changed in the second chunk: another final state.
  std::vector<int> changed = live.result.chunk_tokens;
  changed[kTokens + 3] = (changed[kTokens + 3] + 40) % kBins;
  EXPECT_NE(ReplayRollout(*fresh, init, changed, live.result.steps).state_hash, live_hash);
}

TEST_F(RolloutReplayTest, UnderSafetyLimitsClampsAsTheLiveRolloutDidAndAnUnsafeEndIsRewardedZero) {
  std::string error;
  // A 3 cm box around the start: the random policy's actions are clamped at its faces.
  SafetyLimits limits;
  const auto start = env->GetProprio().ee_pos;
  for (int i = 0; i < 3; ++i) {
    limits.workspace_lo[i] = start[i] - 0.03;
    limits.workspace_hi[i] = start[i] + 0.03;
  }
  limits.workspace_margin = 1.0;  // clamped, never unsafe
  ScoredRolloutOptions o;
  o.horizon = 64;
  o.temperature = 1.0f;
  o.seed = 5;
  o.reward = "oracle";
  o.limits = &limits;
  const ScoredRollout live = RunScoredRollout(policy, p.data(), *env, *renderer, o, {});
  EXPECT_GT(live.result.clamped_actions, 0);
  EXPECT_FALSE(live.result.unsafe);
  const uint64_t live_hash = StateHash(*env);
  auto fresh = SimEnv::Create(FindTask("object", 2), &error, 64);
  ASSERT_TRUE(fresh) << error;
  EXPECT_EQ(ReplayRollout(*fresh, init, live.result.chunk_tokens, live.result.steps, &limits).state_hash, live_hash);
  EXPECT_NE(ReplayRollout(*fresh, init, live.result.chunk_tokens, live.result.steps).state_hash, live_hash)
      << "without the limits the same bins go elsewhere";

  // A box the hand starts outside of: unsafe after the first step, reward 0.
  limits.workspace_margin = 0.0;
  limits.workspace_hi[2] = start[2] - 0.05;
  env->Reset(init);
  const ScoredRollout unsafe = RunScoredRollout(policy, p.data(), *env, *renderer, o, {});
  EXPECT_TRUE(unsafe.result.unsafe);
  EXPECT_EQ(unsafe.result.steps, 1);
  EXPECT_EQ(unsafe.reward, 0.0);
  EXPECT_NE(unsafe.result.unsafe_reason.find("axis z"), std::string::npos) << unsafe.result.unsafe_reason;
}

TEST(RolloutReplay, RefusesTooFewActionsAndBadBins) {
  std::string error;
  auto env = SimEnv::Create(FindTask("object", 0), &error, 64);
  ASSERT_TRUE(env) << error;
  const std::vector<int> one_chunk(kTokens, 128);
  EXPECT_NO_THROW(ReplayRollout(*env, InitSeed(SeedUse::kTtt, 0), one_chunk, 8));
  try {
    ReplayRollout(*env, InitSeed(SeedUse::kTtt, 0), one_chunk, 9);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("9 steps"), std::string::npos) << e.what();
  }
  std::vector<int> bad = one_chunk;
  bad[5] = 256;
  EXPECT_THROW(ReplayRollout(*env, InitSeed(SeedUse::kTtt, 0), bad, 8), std::invalid_argument);
}

}  // namespace
}  // namespace evolve
