// PolicyRollout: the loop that steps a scene with the policy (receding-horizon planning and
// the checks on its options).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "actor/policy_rollout.h"
#include "actor/scored_rollout.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/suites.h"
#include "learner/instruction_tokenizer.h"
#include "learner/observation.h"

namespace evolve {
namespace {

// One object scene at 64x64 and a small random policy.
class PolicyRolloutTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    env_ = SimEnv::Create(FindTask("object", 0), &error, 64);
    ASSERT_TRUE(env_) << error;
    renderer_ = SceneRenderer::Create(env_->model(), 64, &error);
    ASSERT_TRUE(renderer_) << error;
    policy_.Init(&p_, 1);
    rollout_ = std::make_unique<PolicyRollout>(policy_, *env_, *renderer_);
  }
  std::unique_ptr<SimEnv> env_;
  std::unique_ptr<SceneRenderer> renderer_;
  // The policy's logits on recorded chunk `c` of `r` (its network input, forwarded again).
  nn::Mat ChunkLogits(const RolloutResult& r, int c) const {
    VlaPolicy::Workspace ws;
    VlaPolicy::Batch one;
    VlaPolicy::ResizeBatch(1, policy_.config().image, &one);
    one.images.row(0) = r.chunks.images.row(c);
    one.proprio.row(0) = r.chunks.proprio.row(c);
    one.tokens[0] = r.chunks.tokens[c];
    policy_.Forward(p_.data(), one, &ws);
    return ws.logits;
  }
  VlaPolicy policy_{VlaPolicy::Config{64, 16}};
  nn::Vec p_;
  std::unique_ptr<PolicyRollout> rollout_;
};

TEST_F(PolicyRolloutTest, PlansAgainAfterTheExecutedSteps) {
  for (int execute : {8, 3, 1}) {
    env_->Reset(InitSeed(SeedUse::kEval, 0));
    RolloutOptions o;
    o.max_steps = 24;
    o.execute_steps = execute;
    const RolloutResult r = rollout_->Run(p_.data(), o, nullptr);
    EXPECT_EQ(r.steps, 24);
    EXPECT_EQ(r.chunk_tokens.size(), static_cast<size_t>(kTokens * ((24 + execute - 1) / execute))) << execute;
  }
  RolloutOptions bad;
  bad.max_steps = 8;
  bad.execute_steps = 0;
  EXPECT_THROW(rollout_->Run(p_.data(), bad, nullptr), std::invalid_argument);
  bad.execute_steps = 3;
  bad.record_chunks = true;  // one plan recorded per 8 steps: the steps must divide 8
  EXPECT_THROW(rollout_->Run(p_.data(), bad, nullptr), std::invalid_argument);
  bad.execute_steps = 2;
  bad.record_offset = 3;  // not a step where a plan is made
  EXPECT_THROW(rollout_->Run(p_.data(), bad, nullptr), std::invalid_argument);
  bad.record_offset = 8;
  EXPECT_THROW(rollout_->Run(p_.data(), bad, nullptr), std::invalid_argument);
}

// Recorded chunks under another execution (TttConfig::execution): a plan at every step,
// ensembled, and only the plans made at steps t with t % 8 == record_offset recorded, their
// tokens exactly those the same rollout plans unrecorded (eval mode keeps every plan's), the
// scene ending bit for bit where the unrecorded rollout ends: recording changes nothing of
// what is executed. Before the offset's first plan the step-0 plan stands in.
TEST_F(PolicyRolloutTest, RecordedChunksUnderEnsemblingKeepOnePlanPer8Steps) {
  auto options = [](int steps) {
    RolloutOptions o;
    o.max_steps = steps;
    o.execute_steps = 1;
    o.ensemble_decay = 0.5;
    o.greedy = false;
    o.temperature = 1.0f;
    o.seed = 11;
    return o;
  };
  const int steps = 29;
  env_->Reset(InitSeed(SeedUse::kEval, 2));
  const RolloutResult all = rollout_->Run(p_.data(), options(steps), nullptr);
  ASSERT_EQ(all.chunk_tokens.size(), static_cast<size_t>(steps * kTokens)) << "a plan at every step";
  const std::vector<double> qpos(env_->data()->qpos, env_->data()->qpos + env_->model()->nq);
  for (int offset : {0, 3, 7}) {
    RolloutOptions o = options(steps);
    o.record_chunks = true;
    o.record_offset = offset;
    env_->Reset(InitSeed(SeedUse::kEval, 2));
    const RolloutResult r = rollout_->Run(p_.data(), o, nullptr);
    EXPECT_EQ(std::vector<double>(env_->data()->qpos, env_->data()->qpos + env_->model()->nq), qpos) << offset;
    std::vector<int> expected;
    int rows = 0;
    for (int t = offset; t < steps; t += kChunk, ++rows)
      expected.insert(expected.end(), all.chunk_tokens.begin() + t * kTokens, all.chunk_tokens.begin() + (t + 1) * kTokens);
    EXPECT_EQ(r.chunks.size(), rows) << offset;
    EXPECT_EQ(r.chunk_tokens, expected) << offset;
    ASSERT_EQ(r.chunk_logp.size(), expected.size());
    for (double l : r.chunk_logp) EXPECT_TRUE(std::isfinite(l) && l <= 0) << l;
  }
  // Ended (at its horizon) before the offset's first plan: the step-0 plan is kept.
  RolloutOptions early = options(3);
  early.record_chunks = true;
  early.record_offset = 5;
  env_->Reset(InitSeed(SeedUse::kEval, 2));
  const RolloutResult e = rollout_->Run(p_.data(), early, nullptr);
  ASSERT_EQ(e.chunks.size(), 1);
  EXPECT_EQ(e.chunk_tokens, std::vector<int>(all.chunk_tokens.begin(), all.chunk_tokens.begin() + kTokens));
}

// A scored rollout under ensembling: the critic is asked every 8 steps and at the horizon, as
// with whole chunks, though the policy plans at every step; the recorded offset is drawn from
// the rollout's seed and differs between seeds.
TEST_F(PolicyRolloutTest, AScoredRolloutUnderEnsemblingIsCheckedEvery8Steps) {
  std::set<int> offsets;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    env_->Reset(InitSeed(SeedUse::kTtt, 0));
    ScoredRolloutOptions o;
    o.horizon = 45;
    o.reward = "interval";
    o.temperature = 1.0f;
    o.seed = seed;
    o.execution = {1, 0.0};
    std::vector<int> checked;
    o.on_frame = [&](int step, const uint8_t*, int, double) { checked.push_back(step); };
    CriticFn critic = [](const std::vector<std::pair<const uint8_t*, const uint8_t*>>& pairs, int) {
      return std::vector<double>(pairs.size(), 1.0);  // slow progress: never done
    };
    const ScoredRollout r = RunScoredRollout(policy_, p_.data(), *env_, *renderer_, o, critic);
    ASSERT_EQ(r.result.steps, 45);
    EXPECT_EQ(checked, (std::vector<int>{0, 8, 16, 24, 32, 40, 45})) << seed;
    const int offset = RolloutOptionsFor(o).record_offset;
    offsets.insert(offset);
    EXPECT_EQ(r.result.chunks.size(), (45 - offset + kChunk - 1) / kChunk) << "rows at offset, offset + 8, ... below 45";
    EXPECT_EQ(r.result.chunk_tokens.size(), static_cast<size_t>(r.result.chunks.size() * kTokens));
  }
  EXPECT_GT(offsets.size(), 1u) << "every seed recorded the same plans";
}

// Temporal ensembling, checked by hand: every chunk the rollout planned is in chunk_tokens,
// so the actions it should have stepped are computed here from them (the mean over the plans
// covering a step, weighted exp(-decay * age)) and stepped on a fresh reset; the two scenes
// end bit for bit alike. Whole chunks that never overlap execute unchanged.
TEST_F(PolicyRolloutTest, TemporalEnsemblingStepsTheWeightedMeanOfTheOverlappingPlans) {
  // A random policy's chunks are noise; a sampled one at that, so the plans differ a lot.
  const double decay = 0.5;
  const int steps = 13;
  RolloutOptions o;
  o.max_steps = steps;
  o.execute_steps = 1;
  o.greedy = false;
  o.temperature = 1.0f;
  o.seed = 7;
  o.ensemble_decay = decay;
  std::vector<double> qpos;
  for (const bool blend_gripper : {true, false}) {  // false: the newest plan's gripper command
    env_->Reset(InitSeed(SeedUse::kEval, 0));
    o.ensemble_gripper = blend_gripper;
    const RolloutResult r = rollout_->Run(p_.data(), o, nullptr);
    ASSERT_EQ(r.steps, steps);
    ASSERT_EQ(r.chunk_tokens.size(), static_cast<size_t>(kTokens * steps));
    qpos.assign(env_->data()->qpos, env_->data()->qpos + env_->model()->nq);

    std::vector<std::vector<double>> plans;
    for (int c = 0; c < steps; ++c) plans.push_back(VlaPolicy::TokensToActions(r.chunk_tokens.data() + c * kTokens));
    env_->Reset(InitSeed(SeedUse::kEval, 0));
    for (int t = 0; t < steps; ++t) {
      Action a{};
      double total = 0;
      for (int c = std::max(0, t - kChunk + 1); c <= t; ++c) {  // plan c was made at step c
        const double w = std::exp(-decay * (t - c));
        for (int j = 0; j < kActionDims; ++j) a[j] += w * plans[c][(t - c) * kActionDims + j];
        total += w;
      }
      for (int j = 0; j < kActionDims; ++j) a[j] /= total;
      if (!blend_gripper) a[6] = plans[t][6];  // plan t, made at this step: its first action
      env_->Step(a);
    }
    const std::vector<double> replayed(env_->data()->qpos, env_->data()->qpos + env_->model()->nq);
    EXPECT_EQ(qpos, replayed) << "gripper blended: " << blend_gripper;
  }
  o.ensemble_gripper = true;
  env_->Reset(InitSeed(SeedUse::kEval, 0));
  rollout_->Run(p_.data(), o, nullptr);
  EXPECT_NE(qpos, std::vector<double>(env_->data()->qpos, env_->data()->qpos + env_->model()->nq))
      << "the newest plan's gripper made no difference";
  qpos.assign(env_->data()->qpos, env_->data()->qpos + env_->model()->nq);
  // Not the plain chunks: the same seed without ensembling ends elsewhere.
  env_->Reset(InitSeed(SeedUse::kEval, 0));
  RolloutOptions plain = o;
  plain.ensemble_decay.reset();
  rollout_->Run(p_.data(), plain, nullptr);
  EXPECT_NE(qpos, std::vector<double>(env_->data()->qpos, env_->data()->qpos + env_->model()->nq));

  // Whole chunks: each step has one plan, so ensembling changes nothing.
  auto whole_chunks = [&](bool ensemble) {
    env_->Reset(InitSeed(SeedUse::kEval, 0));
    RolloutOptions whole;
    whole.max_steps = 20;
    if (ensemble) whole.ensemble_decay = 0.0;
    rollout_->Run(p_.data(), whole, nullptr);
    return std::vector<double>(env_->data()->qpos, env_->data()->qpos + env_->model()->nq);
  };
  EXPECT_EQ(whole_chunks(true), whole_chunks(false));

  RolloutOptions bad;
  bad.max_steps = 8;
  bad.ensemble_decay = 2.5;
  EXPECT_THROW(rollout_->Run(p_.data(), bad, nullptr), std::invalid_argument);
}

// A policy ensemble: the first chunk is the argmax of the mean log-softmax of both policies'
// logits on the reset frame (computed here from its own render and forwards); a policy with
// itself as its member takes the chunks it takes alone; recorded chunks are refused.
TEST_F(PolicyRolloutTest, AnEnsembleActsOnTheMeanOfItsMembersLogProbabilities) {
  RolloutOptions o;
  o.max_steps = 16;
  env_->Reset(InitSeed(SeedUse::kEval, 0));
  const RolloutResult alone = rollout_->Run(p_.data(), o, nullptr);

  PolicyRollout same(policy_, *env_, *renderer_);
  same.AddMember(policy_, p_.data());
  EXPECT_EQ(same.members(), 1);
  env_->Reset(InitSeed(SeedUse::kEval, 0));
  EXPECT_EQ(same.Run(p_.data(), o, nullptr).chunk_tokens, alone.chunk_tokens);

  // Another member, with the phase input (it reads 9 proprioception values, the main 8).
  VlaPolicy other_policy(VlaPolicy::Config{64, 16, 1, 2, 1});
  nn::Vec q;
  other_policy.Init(&q, 2);
  PolicyRollout both(policy_, *env_, *renderer_);
  both.AddMember(other_policy, q.data());
  env_->Reset(InitSeed(SeedUse::kEval, 0));
  const RolloutResult mixed = both.Run(p_.data(), o, nullptr);
  ASSERT_EQ(mixed.chunk_tokens.size(), static_cast<size_t>(2 * kTokens));

  env_->Reset(InitSeed(SeedUse::kEval, 0));
  std::vector<uint8_t> agent, eye;
  renderer_->Render(env_->data(), "agentview", &agent);
  renderer_->Render(env_->data(), "eye_in_hand", &eye);
  const Proprio pr = env_->GetProprio();
  PolicyObservation obs;
  obs.agentview = agent.data();
  obs.eye_in_hand = eye.data();
  obs.image_size = 64;
  obs.proprio = PolicyProprio(pr.ee_pos.data(), pr.ee_ori.data(), pr.gripper.data(), 0);
  obs.tokens = InstructionTokenizer::Benchmark().Encode(env_->task().instruction);
  VlaPolicy::Batch b1, b2;
  VlaPolicy::ResizeBatch(1, 64, &b1);
  VlaPolicy::ResizeBatch(1, 64, &b2);
  policy_.AddToBatch(obs, &b1, 0);
  other_policy.AddToBatch(obs, &b2, 0);
  VlaPolicy::Workspace w1, w2;
  policy_.Forward(p_.data(), b1, &w1);
  other_policy.Forward(q.data(), b2, &w2);
  const std::vector<int> expected = policy_.head().Argmax(policy_.head().MeanLogSoftmax({&w1.logits, &w2.logits}));
  EXPECT_EQ(std::vector<int>(mixed.chunk_tokens.begin(), mixed.chunk_tokens.begin() + kTokens), expected);
  EXPECT_NE(std::vector<int>(alone.chunk_tokens.begin(), alone.chunk_tokens.begin() + kTokens), expected)
      << "the member changed nothing";

  RolloutOptions recorded = o;
  recorded.record_chunks = true;  // GRPO scores one policy's tokens
  EXPECT_THROW(both.Run(p_.data(), recorded, nullptr), std::invalid_argument);
  EXPECT_THROW(both.AddMember(other_policy, nullptr), std::invalid_argument);
}

// An emergency stop: the halt hook is asked before every step, and the step it refuses is
// never taken (the simulator state is the one after the last step it allowed).
TEST_F(PolicyRolloutTest, AHaltAbandonsTheRolloutBeforeTheNextStep) {
  // Reference: 11 steps, nothing asked.
  env_->Reset(InitSeed(SeedUse::kEval, 0));
  RolloutOptions o;
  o.max_steps = 11;
  rollout_->Run(p_.data(), o, nullptr);
  const std::vector<double> qpos_after_11(env_->data()->qpos, env_->data()->qpos + env_->model()->nq);
  // Halted when asked the 12th time: 11 steps taken, the 12th never.
  env_->Reset(InitSeed(SeedUse::kEval, 0));
  o.max_steps = 40;
  int asked = 0;
  o.halt = [&] { return ++asked == 12; };
  const RolloutResult r = rollout_->Run(p_.data(), o, nullptr);
  EXPECT_TRUE(r.halted);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.steps, 11);
  EXPECT_EQ(asked, 12);
  const std::vector<double> qpos(env_->data()->qpos, env_->data()->qpos + env_->model()->nq);
  EXPECT_EQ(qpos, qpos_after_11) << "the refused step moved the scene";
  // Never halted: runs to its horizon.
  env_->Reset(InitSeed(SeedUse::kEval, 0));
  o.halt = [] { return false; };
  const RolloutResult full = rollout_->Run(p_.data(), o, nullptr);
  EXPECT_FALSE(full.halted);
  EXPECT_EQ(full.steps, 40);
}

// A greedy group member (TttConfig::greedy_members): its tokens are the argmax whatever the
// sampling seed, and the log-probabilities it records are those of these tokens at the
// run's temperature (what GRPO's ratio divides by); a sampled member's tokens do depend on
// the seed.
TEST_F(PolicyRolloutTest, AGreedyScoredRolloutTakesTheArgmaxAndRecordsItsTemperatureLogProbs) {
  auto run = [&](bool greedy, uint64_t seed) {
    env_->Reset(InitSeed(SeedUse::kTtt, 0));
    ScoredRolloutOptions o;
    o.horizon = 24;
    o.reward = "oracle";
    o.temperature = 0.5f;
    o.seed = seed;
    o.greedy = greedy;
    return RunScoredRollout(policy_, p_.data(), *env_, *renderer_, o, nullptr).result;
  };
  const RolloutResult g1 = run(true, 1), g2 = run(true, 2), s1 = run(false, 1), s2 = run(false, 2);
  EXPECT_EQ(g1.chunk_tokens, g2.chunk_tokens) << "a greedy member's tokens depend on its sampling seed";
  EXPECT_NE(s1.chunk_tokens, s2.chunk_tokens) << "two sampling seeds, the same tokens";
  ASSERT_EQ(g1.chunk_tokens.size(), static_cast<size_t>(3 * kTokens));
  ASSERT_EQ(g1.chunk_logp.size(), g1.chunk_tokens.size());
  // The first chunk again, by hand: the argmax of the policy's logits, scored at T = 0.5.
  const nn::Mat logits = ChunkLogits(g1, 0);
  const std::vector<int> argmax = policy_.head().Argmax(logits);
  EXPECT_EQ(std::vector<int>(g1.chunk_tokens.begin(), g1.chunk_tokens.begin() + kTokens), argmax);
  const nn::Mat lp = policy_.head().LogProb(logits, argmax, 0.5f);
  for (int j = 0; j < kTokens; ++j) EXPECT_FLOAT_EQ(g1.chunk_logp[j], lp(0, j)) << j;
}

// A windowed sample (TttConfig::sample_window): every token of every recorded chunk lies
// within the window of the argmax of that chunk's logits (recomputed from the recorded
// input), some differ from it (it samples), and the recorded log-probabilities are the whole
// distribution's at the temperature.
TEST_F(PolicyRolloutTest, AWindowSampledRolloutStaysWithinTheWindowOfEachChunksArgmax) {
  env_->Reset(InitSeed(SeedUse::kTtt, 0));
  ScoredRolloutOptions o;
  o.horizon = 24;
  o.reward = "oracle";
  o.temperature = 2.0f;
  o.seed = 3;
  o.sample_window = 2;
  const RolloutResult r = RunScoredRollout(policy_, p_.data(), *env_, *renderer_, o, nullptr).result;
  ASSERT_EQ(r.chunks.size(), 3);
  int differ = 0;
  for (int c = 0; c < r.chunks.size(); ++c) {
    const nn::Mat logits = ChunkLogits(r, c);
    const std::vector<int> argmax = policy_.head().Argmax(logits);
    const std::vector<int> mine(r.chunk_tokens.begin() + c * kTokens, r.chunk_tokens.begin() + (c + 1) * kTokens);
    const nn::Mat lp = policy_.head().LogProb(logits, mine, 2.0f);
    for (int j = 0; j < kTokens; ++j) {
      EXPECT_LE(std::abs(mine[j] - argmax[j]), 2) << "chunk " << c << " token " << j;
      differ += mine[j] != argmax[j];
      EXPECT_FLOAT_EQ(r.chunk_logp[c * kTokens + j], lp(0, j)) << c << " " << j;
    }
  }
  EXPECT_GT(differ, 0) << "a windowed sample at T 2 took the argmax everywhere";
}

// reward_peak with peak_truncate (TttConfig::peak_truncate): a rollout whose critic rises for
// three checks and then falls is rewarded with its peak and cut at the peak's check: the
// chunks before it, exactly the untruncated rollout's (same seed), and nothing after.
TEST_F(PolicyRolloutTest, PeakTruncateCutsTheRolloutAtItsBestCheck) {
  auto run = [&](bool truncate) {
    env_->Reset(InitSeed(SeedUse::kTtt, 1));
    ScoredRolloutOptions o;
    o.horizon = 200;
    o.reward = "interval";
    o.temperature = 1.0f;
    o.seed = 5;
    o.reward_peak = true;
    o.peak_truncate = truncate;
    int calls = 0;
    CriticFn critic = [&](const std::vector<std::pair<const uint8_t*, const uint8_t*>>& pairs, int) {
      return std::vector<double>(pairs.size(), ++calls <= 3 ? 40.0 : -100.0);
    };
    return RunScoredRollout(policy_, p_.data(), *env_, *renderer_, o, critic);
  };
  const ScoredRollout whole = run(false), cut = run(true);
  ASSERT_EQ(whole.result.steps, 200) << "the falling critic never ends the rollout";
  EXPECT_GE(whole.reward, 0.4 - 1e-9) << "the peak: at least the first check's 0.4";
  EXPECT_EQ(cut.reward, whole.reward);
  ASSERT_LT(cut.result.steps, whole.result.steps);
  EXPECT_EQ(cut.result.steps % kChunk, 0) << "checks are at chunk boundaries";
  EXPECT_TRUE(cut.result.stopped);
  const size_t chunks = cut.result.steps / kChunk;
  ASSERT_EQ(cut.result.chunks.size(), static_cast<int>(chunks));
  ASSERT_EQ(cut.result.chunk_tokens.size(), chunks * kTokens);
  ASSERT_EQ(cut.result.chunk_logp.size(), chunks * kTokens);
  EXPECT_TRUE(std::equal(cut.result.chunk_tokens.begin(), cut.result.chunk_tokens.end(), whole.result.chunk_tokens.begin()));
  EXPECT_TRUE(std::equal(cut.result.chunk_logp.begin(), cut.result.chunk_logp.end(), whole.result.chunk_logp.begin()));
  EXPECT_EQ(cut.result.chunks.images, whole.result.chunks.images.topRows(chunks));
  // A rollout that ends on its best check (or passes tau) is not cut.
  RolloutResult r = whole.result;
  TruncateRollout(r.steps, &r);
  EXPECT_EQ(r.chunk_tokens, whole.result.chunk_tokens);
  EXPECT_THROW(TruncateRollout(0, &r), std::invalid_argument);
  EXPECT_THROW(TruncateRollout(r.steps + 1, &r), std::invalid_argument);
}

// The critic gets its frames at TttConfig::critic_image (the 128 px camera frames as they are),
// and at the policy's 64 px without it: the same frames, averaged down.
TEST(ScoredRolloutCriticImage, TheCriticsFramesAreAtItsOwnSize) {
  std::string error;
  auto env = SimEnv::Create(FindTask("object", 0), &error, 128);
  ASSERT_TRUE(env) << error;
  auto renderer = SceneRenderer::Create(env->model(), 128, &error);
  ASSERT_TRUE(renderer) << error;
  VlaPolicy policy{VlaPolicy::Config{64, 16}};
  nn::Vec p;
  policy.Init(&p, 1);
  auto first_frame = [&](int critic_image, int* size, int* calls) {
    env->Reset(InitSeed(SeedUse::kTtt, 0));
    ScoredRolloutOptions o;
    o.horizon = 40;
    o.reward = "interval";
    o.seed = 3;
    o.critic_image = critic_image;
    std::vector<uint8_t> frame;
    *calls = 0;
    CriticFn critic = [&](const std::vector<std::pair<const uint8_t*, const uint8_t*>>& pairs, int image) {
      *size = image;
      ++*calls;
      if (frame.empty()) frame.assign(pairs[0].first, pairs[0].first + 2 * image * image * 3);
      return std::vector<double>(pairs.size(), 0.0);
    };
    RunScoredRollout(policy, p.data(), *env, *renderer, o, critic);
    return frame;
  };
  int small_size = 0, big_size = 0, small_calls = 0, big_calls = 0;
  const std::vector<uint8_t> small = first_frame(0, &small_size, &small_calls);
  const std::vector<uint8_t> big = first_frame(128, &big_size, &big_calls);
  EXPECT_EQ(small_size, 64);
  EXPECT_EQ(big_size, 128);
  ASSERT_GT(small_calls, 0);
  EXPECT_EQ(small_calls, big_calls);
  ASSERT_EQ(small.size(), 2u * 64 * 64 * 3);
  ASSERT_EQ(big.size(), 2u * 128 * 128 * 3);
  for (int camera = 0; camera < 2; ++camera) {
    std::vector<uint8_t> down(64 * 64 * 3);
    DownsampleImage(big.data() + camera * 128 * 128 * 3, 128, 64, down.data());
    EXPECT_TRUE(std::equal(down.begin(), down.end(), small.begin() + camera * 64 * 64 * 3)) << "camera " << camera;
  }
}

}  // namespace
}  // namespace evolve
