// PolicyRollout: the loop that steps a scene with the policy (receding-horizon planning and
// the checks on its options).
#include <gtest/gtest.h>

#include "actor/policy_rollout.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/suites.h"

namespace evolve {
namespace {

TEST(PolicyRollout, PlansAgainAfterTheExecutedSteps) {
  std::string error;
  auto env = SimEnv::Create(FindTask("object", 0), &error, 64);
  ASSERT_TRUE(env) << error;
  auto renderer = SceneRenderer::Create(env->model(), 64, &error);
  ASSERT_TRUE(renderer) << error;
  VlaPolicy policy(VlaPolicy::Config{64, 16});
  nn::Vec p;
  policy.Init(&p, 1);
  PolicyRollout rollout(policy, *env, *renderer);
  for (int execute : {8, 3, 1}) {
    env->Reset(InitSeed(SeedUse::kEval, 0));
    RolloutOptions o;
    o.max_steps = 24;
    o.execute_steps = execute;
    const RolloutResult r = rollout.Run(p.data(), o, nullptr);
    EXPECT_EQ(r.steps, 24);
    EXPECT_EQ(r.chunk_tokens.size(), static_cast<size_t>(kTokens * ((24 + execute - 1) / execute))) << execute;
  }
  RolloutOptions bad;
  bad.max_steps = 8;
  bad.execute_steps = 0;
  EXPECT_THROW(rollout.Run(p.data(), bad, nullptr), std::invalid_argument);
  bad.execute_steps = 4;
  bad.record_chunks = true;  // GRPO needs every token of a chunk executed
  EXPECT_THROW(rollout.Run(p.data(), bad, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace evolve
