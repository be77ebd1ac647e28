// LockstepRollouts (issue 15 §3): several rollouts stepped together, one batched policy
// forward and one critic call per chunk boundary, each rollout bit for bit the one it gives
// alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <numeric>

#include "actor/lockstep_rollouts.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/suites.h"

namespace evolve {
namespace {

// A stand-in critic that is a pure function of each pair's bytes (as PairScorer's answer
// is of its pair, whatever comes beside it), between 30 and 90, so that rollouts pass tau
// after a few checks, at steps of their own. It counts its calls and the pairs of each.
struct BytesCritic {
  std::vector<int> pairs_per_call;
  std::vector<double> operator()(const std::vector<std::pair<const uint8_t*, const uint8_t*>>& pairs, int image) {
    pairs_per_call.push_back(static_cast<int>(pairs.size()));
    std::vector<double> out;
    const size_t n = static_cast<size_t>(6) * image * image;
    for (const auto& [a, b] : pairs) {
      uint64_t h = 1469598103934665603ull;
      for (size_t i = 0; i < n; i += 7) h = (h ^ (a[i] + 3u * b[i])) * 1099511628211ull;
      out.push_back(30.0 + static_cast<double>(h % 61));
    }
    return out;
  }
};

class LockstepRolloutsTest : public ::testing::Test {
 protected:
  static constexpr int kMembers = 3;
  void SetUp() override {
    policy_.Init(&p_, 3);
    for (int i = 0; i < kMembers; ++i) {
      std::string error;
      envs_.push_back(SimEnv::Create(FindTask("object", 1), &error, 64));
      ASSERT_TRUE(envs_.back()) << error;
      renderers_.push_back(SceneRenderer::Create(envs_.back()->model(), 64, &error));
      ASSERT_TRUE(renderers_.back()) << error;
    }
  }
  // Three members unlike each other: other init states and seeds, horizons, one greedy.
  ScoredRolloutOptions Options(int i, const std::string& reward) const {
    ScoredRolloutOptions o;
    o.execution = execution_;
    o.horizon = std::vector<int>{64, 40, 88}[i];
    o.temperature = 0.7f;
    o.seed = 100 + i;
    o.reward = reward;
    o.greedy = i == 1;
    return o;
  }
  uint64_t Init(int i) const { return InitSeed(SeedUse::kTtt, 7 * i + 1); }

  // Each member alone (RunScoredRollout), then all three in lockstep: the same rollouts.
  void ExpectTheSameAsAlone(const std::string& reward) {
    BytesCritic alone_critic, lockstep_critic;
    CriticFn critic;
    if (reward != "oracle") critic = std::ref(alone_critic);
    std::vector<ScoredRollout> alone;
    std::vector<std::vector<double>> alone_qpos;
    for (int i = 0; i < kMembers; ++i) {
      envs_[0]->Reset(Init(i));
      alone.push_back(RunScoredRollout(policy_, p_.data(), *envs_[0], *renderers_[0], Options(i, reward), critic));
      alone_qpos.emplace_back(envs_[0]->data()->qpos, envs_[0]->data()->qpos + envs_[0]->model()->nq);
    }
    std::vector<LockstepMember> members;
    for (int i = 0; i < kMembers; ++i) {
      envs_[i]->Reset(Init(i));
      members.push_back({envs_[i].get(), renderers_[i].get(), Options(i, reward)});
    }
    int services = 0;
    if (reward != "oracle") critic = std::ref(lockstep_critic);
    const std::vector<ScoredRollout> together =
        RunLockstepRollouts(policy_, p_.data(), members, critic, [&] { ++services; });
    ASSERT_EQ(together.size(), static_cast<size_t>(kMembers));
    std::vector<int> steps;
    for (int i = 0; i < kMembers; ++i) {
      const ScoredRollout &a = alone[i], &b = together[i];
      steps.push_back(a.result.steps);
      EXPECT_EQ(a.result.steps, b.result.steps) << reward << " member " << i;
      EXPECT_EQ(a.result.stopped, b.result.stopped) << i;
      EXPECT_EQ(a.result.chunk_tokens, b.result.chunk_tokens) << i;
      EXPECT_EQ(a.result.chunk_logp, b.result.chunk_logp) << i << ": log-probabilities differ in their bits";
      EXPECT_TRUE(a.result.chunks.images == b.result.chunks.images) << i;
      EXPECT_TRUE(a.result.chunks.proprio == b.result.chunks.proprio) << i;
      EXPECT_EQ(a.reward, b.reward) << i;
      EXPECT_EQ(a.critic_calls, b.critic_calls) << i;
      const std::vector<double> qpos(envs_[i]->data()->qpos, envs_[i]->data()->qpos + envs_[i]->model()->nq);
      EXPECT_EQ(qpos, alone_qpos[i]) << i << ": the scene ended elsewhere";
    }
    // One service call per boundary of the longest member.
    EXPECT_EQ(services, *std::max_element(steps.begin(), steps.end()) / execution_.execute_steps + 1);
    if (reward == "oracle") return;
    // The checks of the members went to the critic together: fewer calls than alone, the
    // same pairs in all, and some calls carried more than one member's pairs.
    auto sum = [](const std::vector<int>& v) { return std::accumulate(v.begin(), v.end(), 0); };
    EXPECT_EQ(sum(lockstep_critic.pairs_per_call), sum(alone_critic.pairs_per_call));
    EXPECT_LT(lockstep_critic.pairs_per_call.size(), alone_critic.pairs_per_call.size());
    EXPECT_GT(*std::max_element(lockstep_critic.pairs_per_call.begin(), lockstep_critic.pairs_per_call.end()), 1);
    // And they did not all end together (otherwise the test shows little).
    std::sort(steps.begin(), steps.end());
    EXPECT_NE(steps.front(), steps.back()) << "every member ended at the same step";
  }

  VlaPolicy policy_{VlaPolicy::Config{64, 16}};
  nn::Vec p_;
  RolloutExecution execution_;  // whole chunks unless a test says otherwise
  std::vector<std::unique_ptr<SimEnv>> envs_;
  std::vector<std::unique_ptr<SceneRenderer>> renderers_;
};

TEST_F(LockstepRolloutsTest, EveryRolloutIsTheOneItGivesAloneWithACriticReward) { ExpectTheSameAsAlone("interval"); }

TEST_F(LockstepRolloutsTest, EveryRolloutIsTheOneItGivesAloneWithTheOracleReward) { ExpectTheSameAsAlone("oracle"); }

// TttConfig::execution: planning at every step with ensembling, or every 4 steps, the critic
// still asked every 8: in lockstep as alone.
TEST_F(LockstepRolloutsTest, EveryEnsembledRolloutIsTheOneItGivesAlone) {
  execution_ = {1, 0.5};
  ExpectTheSameAsAlone("interval");
}
TEST_F(LockstepRolloutsTest, EveryHalfChunkRolloutIsTheOneItGivesAlone) {
  execution_ = {4, std::nullopt};
  ExpectTheSameAsAlone("interval");
}

// An emergency stop reaches every member: each is abandoned before its next step, and a
// member halted mid-batch leaves the others' results as they were.
TEST_F(LockstepRolloutsTest, AHaltAbandonsEveryMemberBeforeItsNextStep) {
  std::vector<LockstepMember> members;
  int asked = 0;
  for (int i = 0; i < kMembers; ++i) {
    envs_[i]->Reset(Init(i));
    ScoredRolloutOptions o = Options(i, "oracle");
    o.halt = [&] { return ++asked > 20; };
    members.push_back({envs_[i].get(), renderers_[i].get(), o});
  }
  const std::vector<ScoredRollout> r = RunLockstepRollouts(policy_, p_.data(), members, {});
  for (int i = 0; i < kMembers; ++i) EXPECT_TRUE(r[i].result.halted) << i;
  EXPECT_EQ(r[0].result.steps + r[1].result.steps + r[2].result.steps, 20) << "a step was taken after the halt";
}

TEST_F(LockstepRolloutsTest, ACriticRewardWithoutACriticIsRefused) {
  std::vector<LockstepMember> members{{envs_[0].get(), renderers_[0].get(), Options(0, "interval")}};
  EXPECT_THROW(RunLockstepRollouts(policy_, p_.data(), members, {}), std::invalid_argument);
  members[0].options.horizon = 0;
  EXPECT_THROW(RunLockstepRollouts(policy_, p_.data(), members, {}), std::invalid_argument);
}

}  // namespace
}  // namespace evolve
