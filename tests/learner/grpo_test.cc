// GRPO: group advantages with dynamic sampling, and the clipped surrogate's value and
// gradient.
#include "learner/grpo.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

namespace evolve {
namespace {

TEST(Grpo, AdvantagesAreGroupNormalised) {
  const auto a = GroupAdvantages({0.0, 1.0, 0.5, 0.5});
  ASSERT_TRUE(a.has_value());
  double mean = 0, var = 0;
  for (double x : *a) mean += x / 4;
  for (double x : *a) var += (x - mean) * (x - mean) / 4;
  EXPECT_NEAR(mean, 0.0, 1e-12);
  EXPECT_NEAR(var, 1.0, 1e-5);
  EXPECT_NEAR((*a)[1], 0.5 / std::sqrt(0.125), 1e-4);
}

TEST(Grpo, AStdFloorShrinksAdvantagesOfNoiseLevelSpreads) {
  // Rewards 0.50 and 0.52: std 0.01. Plain GRPO makes that +-1; a floor of 0.1 makes it +-0.1.
  const auto plain = GroupAdvantages({0.50, 0.52});
  const auto floored = GroupAdvantages({0.50, 0.52}, {.std_floor = 0.1});
  ASSERT_TRUE(plain && floored);
  EXPECT_NEAR((*plain)[1], 1.0, 1e-4);
  EXPECT_NEAR((*floored)[1], 0.01 / 0.1, 1e-4);
  EXPECT_NEAR((*floored)[0], -0.1, 1e-4);
  // A real spread (std 0.5, above the floor) is normalised as before.
  const auto wide = GroupAdvantages({0.0, 1.0}, {.std_floor = 0.1});
  EXPECT_NEAR((*wide)[1], 1.0, 1e-5);
}

TEST(Grpo, PositiveOnlyAdvantagesReinforceTheBetterRolloutsAndPushNoneDown) {
  // One success in a group of four: plain GRPO gives it +sqrt(3) and the failures -1/sqrt(3)
  // each; positive-only keeps the +sqrt(3) and leaves the failures at 0.
  const auto plain = GroupAdvantages({0.0, 1.0, 0.0, 0.0});
  const auto pos = GroupAdvantages({0.0, 1.0, 0.0, 0.0}, {.positive_only = true});
  ASSERT_TRUE(plain && pos);
  EXPECT_NEAR((*plain)[0], -1.0 / std::sqrt(3.0), 1e-5);
  EXPECT_NEAR((*plain)[1], std::sqrt(3.0), 1e-5);
  EXPECT_EQ(*pos, (std::vector<double>{0.0, (*plain)[1], 0.0, 0.0}));
  // Graded rewards: those above the mean keep their plain advantage, the rest are 0.
  const auto graded = GroupAdvantages({0.2, 0.9, 0.5, 0.6}, {.positive_only = true});
  const auto graded_plain = GroupAdvantages({0.2, 0.9, 0.5, 0.6});
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ((*graded)[i], std::max((*graded_plain)[i], 0.0)) << i;
  EXPECT_EQ((*graded)[0], 0.0);
  EXPECT_GT((*graded)[1], 0.0);
  // Equal rewards are still dropped.
  EXPECT_FALSE(GroupAdvantages({0.4, 0.4}, {.positive_only = true}).has_value());
}

TEST(Grpo, GroupsOfEqualRewardsAreDropped) {
  EXPECT_FALSE(GroupAdvantages({0.3, 0.3, 0.3}).has_value());
  EXPECT_FALSE(GroupAdvantages({1.0}).has_value());
  EXPECT_THROW(GroupAdvantages({}), std::invalid_argument);
}

TEST(Grpo, SurrogateOnPolicyIsMinusTheMeanAdvantage) {
  std::vector<double> d;
  const double loss = ClippedSurrogate({-1.0, -2.0}, {-1.0, -2.0}, {1.0, -0.5}, &d);
  EXPECT_NEAR(loss, -(1.0 - 0.5) / 2, 1e-12);
  EXPECT_NEAR(d[0], -0.5, 1e-12);
  EXPECT_NEAR(d[1], 0.25, 1e-12);
}

TEST(Grpo, ClippingStopsTheGradientOutsideTheTrustRegion) {
  std::vector<double> d;
  // rho = e^0.5 > 1.28 with a positive advantage: clipped, no gradient.
  ClippedSurrogate({0.5}, {0.0}, {1.0}, &d);
  EXPECT_EQ(d[0], 0.0);
  // rho = e^-0.5 < 0.8 with a negative advantage: clipped, no gradient.
  ClippedSurrogate({-0.5}, {0.0}, {-1.0}, &d);
  EXPECT_EQ(d[0], 0.0);
  // rho large but the advantage negative: the unclipped (pessimistic) term keeps its gradient.
  ClippedSurrogate({0.5}, {0.0}, {-1.0}, &d);
  EXPECT_NEAR(d[0], std::exp(0.5), 1e-12);
  // Asymmetric clip: rho = 1.25 is inside [0.8, 1.28] and keeps its gradient.
  ClippedSurrogate({std::log(1.25)}, {0.0}, {1.0}, &d);
  EXPECT_NEAR(d[0], -1.25, 1e-12);
}

TEST(Grpo, SurrogateGradientMatchesCentralDifferences) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 0.1);
  std::vector<double> logp(20), old(20), adv(20), d, dd;
  for (int i = 0; i < 20; ++i) {
    old[i] = -2.0 + n(rng);
    logp[i] = old[i] + n(rng);
    adv[i] = 10 * n(rng);
  }
  ClippedSurrogate(logp, old, adv, &d);
  for (int i = 0; i < 20; ++i) {
    auto x = logp;
    const double eps = 1e-6;
    x[i] += eps;
    const double up = ClippedSurrogate(x, old, adv, &dd);
    x[i] -= 2 * eps;
    const double down = ClippedSurrogate(x, old, adv, &dd);
    EXPECT_NEAR(d[i], (up - down) / (2 * eps), 1e-6) << i;
  }
}

// The KL penalty to the reference, by hand: logp = log 0.5, logp_ref = log 0.25, so r = -ln 2,
// exp(r) = 0.5, the k3 value 0.5 + ln 2 - 1 and the derivative beta * (1 - 0.5).
TEST(Grpo, KlPenaltyMatchesHandComputedAndIsZeroOnTheReference) {
  std::vector<double> d(1, 0.0);
  EXPECT_NEAR(KlPenalty({std::log(0.5)}, {std::log(0.25)}, 0.1, &d), 0.1 * (0.5 + std::log(2.0) - 1), 1e-12);
  EXPECT_NEAR(d[0], 0.1 * 0.5, 1e-12);
  std::vector<double> z(3, 0.0);
  EXPECT_EQ(KlPenalty({-1.0, -2.0, -0.5}, {-1.0, -2.0, -0.5}, 0.3, &z), 0.0);
  EXPECT_EQ(z, std::vector<double>(3, 0.0));
  std::vector<double> wrong(2, 0.0);
  EXPECT_THROW(KlPenalty({-1.0}, {-1.0, -2.0}, 0.1, &wrong), std::invalid_argument);
}

TEST(Grpo, KlPenaltyGradientMatchesCentralDifferences) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 0.3);
  std::vector<double> logp(16), ref(16);
  for (int i = 0; i < 16; ++i) {
    ref[i] = -2.0 + n(rng);
    logp[i] = ref[i] + n(rng);
  }
  std::vector<double> d(16, 0.0), dd(16, 0.0);
  KlPenalty(logp, ref, 0.2, &d);
  for (int i = 0; i < 16; ++i) {
    auto x = logp;
    const double eps = 1e-6;
    x[i] += eps;
    const double up = KlPenalty(x, ref, 0.2, &dd);
    x[i] -= 2 * eps;
    const double down = KlPenalty(x, ref, 0.2, &dd);
    EXPECT_NEAR(d[i], (up - down) / (2 * eps), 1e-7) << i;
  }
}

}  // namespace
}  // namespace evolve

#include "learner/grpo_loss.h"
#include "learner/instruction_tokenizer.h"
#include "tests/learner/grad_check.h"

namespace evolve {
namespace {

// n rows of random images whose tokens the policy at `params` sampled at `temperature`,
// their recorded log-probabilities off by `shift`; advantages +1 and -0.7 for two rows, 0
// otherwise.
GrpoBatch MakeGrpoBatch(const VlaPolicy& policy, const nn::Vec& params, std::mt19937_64& rng, int n = 2,
                        float temperature = 1.6f, double shift = -0.05) {
  GrpoBatch b;
  VlaPolicy::ResizeBatch(n, policy.config().image, &b.observations);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (int i = 0; i < b.observations.images.size(); ++i) b.observations.images.data()[i] = u(rng);
  b.observations.proprio.setZero();
  for (auto& t : b.observations.tokens) t = InstructionTokenizer::Benchmark().Encode("turn on the stove");
  VlaPolicy::Workspace ws;
  policy.Forward(params.data(), b.observations, &ws);
  b.tokens = policy.head().Sample(ws.logits, temperature, rng);
  const nn::Mat lp = policy.head().LogProb(ws.logits, b.tokens, temperature);
  for (int i = 0; i < lp.size(); ++i) b.logp_old.push_back(lp.data()[i] + shift);  // slightly off-policy
  b.advantage = n == 2 ? std::vector<double>{1.0, -0.7} : std::vector<double>(n, 0.0);
  return b;
}

TEST(GrpoLoss, ParameterGradientMatchesCentralDifferences) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec params;
  policy.Init(&params, 3);
  params += nn::Vec::Random(params.size()) * 0.05f;
  std::mt19937_64 rng(4);
  const GrpoBatch b = MakeGrpoBatch(policy, params, rng);
  VlaPolicy::Workspace ws;
  nn::Vec grads = nn::Vec::Zero(params.size()), scratch(params.size());
  GrpoLossAndGradient(policy, params.data(), b, 1.6f, {}, &ws, grads.data());
  auto loss = [&] { scratch.setZero(); return GrpoLossAndGradient(policy, params.data(), b, 1.6f, {}, &ws, scratch.data()); };
  std::uniform_int_distribution<int> pick(0, params.size() - 1);
  std::vector<int> which;
  for (int k = 0; k < 60; ++k) which.push_back(pick(rng));
  EXPECT_LT(nn::testing::GradError(loss, params.data(), params.size(), grads.data(), 1e-3f, which), 5e-2);
}

TEST(GrpoLoss, AStepAlongMinusTheGradientRaisesPositiveAdvantageChunks) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec params;
  policy.Init(&params, 5);
  std::mt19937_64 rng(6);
  const GrpoBatch b = MakeGrpoBatch(policy, params, rng);
  VlaPolicy::Workspace ws;
  nn::Vec grads = nn::Vec::Zero(params.size());
  GrpoLossAndGradient(policy, params.data(), b, 1.6f, {}, &ws, grads.data());
  auto chunk_logp = [&](const nn::Vec& p, int row) {
    policy.Forward(p.data(), b.observations, &ws);
    return policy.head().LogProb(ws.logits, b.tokens, 1.6f).row(row).sum();
  };
  const nn::Vec stepped = params - 0.01f * grads / grads.norm();
  EXPECT_GT(chunk_logp(stepped, 0), chunk_logp(params, 0)) << "advantage +1: more likely";
  EXPECT_LT(chunk_logp(stepped, 1), chunk_logp(params, 1)) << "advantage -0.7: less likely";
}

}  // namespace
}  // namespace evolve

namespace evolve {
namespace {

// With kl_beta > 0 the parameter gradient includes the penalty's (central differences), and
// descending the penalty alone (advantages 0) brings a perturbed policy back towards its
// reference: the KL falls by more than half in 40 steps.
TEST(GrpoLoss, TheKlPenaltyHasTheRightGradientAndPullsThePolicyBackToItsReference) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec ref;
  policy.Init(&ref, 7);
  std::mt19937_64 rng(8);
  GrpoBatch b = MakeGrpoBatch(policy, ref, rng);
  VlaPolicy::Workspace ws;
  policy.Forward(ref.data(), b.observations, &ws);
  const nn::Mat lp = policy.head().LogProb(ws.logits, b.tokens, 1.6f);
  b.logp_ref.assign(lp.data(), lp.data() + lp.size());
  nn::Vec params = ref + nn::Vec::Random(ref.size()) * 0.05f;
  const GrpoOptions kl{.kl_beta = 0.5};
  nn::Vec grads = nn::Vec::Zero(params.size()), scratch(params.size());
  GrpoLossAndGradient(policy, params.data(), b, 1.6f, kl, &ws, grads.data());
  auto loss = [&] { scratch.setZero(); return GrpoLossAndGradient(policy, params.data(), b, 1.6f, kl, &ws, scratch.data()); };
  std::uniform_int_distribution<int> pick(0, params.size() - 1);
  std::vector<int> which;
  for (int k = 0; k < 60; ++k) which.push_back(pick(rng));
  EXPECT_LT(nn::testing::GradError(loss, params.data(), params.size(), grads.data(), 1e-3f, which), 5e-2);
  b.advantage = {0.0, 0.0};
  b.logp_old = b.logp_ref;
  const double first = loss();
  ASSERT_GT(first, 0);
  for (int step = 0; step < 40; ++step) {
    grads.setZero();
    GrpoLossAndGradient(policy, params.data(), b, 1.6f, kl, &ws, grads.data());
    params -= 0.05f * grads / std::max(grads.norm(), 1e-12f);
  }
  EXPECT_LT(loss(), 0.5 * first) << "from " << first;
  b.logp_ref.clear();
  EXPECT_THROW(loss(), std::invalid_argument) << "kl_beta without reference log-probabilities";
}

}  // namespace
}  // namespace evolve

#include "learner/grpo_update.h"

namespace evolve {
namespace {

// One rollout per row of a GrpoBatch, with that row's advantage.
std::vector<RolloutResult> RolloutsOf(const GrpoBatch& b, int image) {
  std::vector<RolloutResult> out(b.observations.size());
  for (int row = 0; row < b.observations.size(); ++row) {
    RolloutResult& r = out[row];
    VlaPolicy::ResizeBatch(1, image, &r.chunks);
    r.chunks.images.row(0) = b.observations.images.row(row);
    r.chunks.proprio.row(0) = b.observations.proprio.row(row);
    r.chunks.tokens[0] = b.observations.tokens[row];
    r.chunk_tokens.assign(b.tokens.begin() + row * kTokens, b.tokens.begin() + (row + 1) * kTokens);
    r.chunk_logp.assign(b.logp_old.begin() + row * kTokens, b.logp_old.begin() + (row + 1) * kTokens);
  }
  return out;
}

// TttConfig::freeze_encoder: with frozen_params = encoder_params() an update leaves every
// encoder parameter where it was, to the bit, still moves the head, and the head's step
// follows the same loss (the chunk of advantage +1 becomes more likely, the other less).
TEST(GrpoUpdate, AFrozenEncoderStaysToTheBitWhileTheHeadTrains) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec start;
  policy.Init(&start, 9);
  ASSERT_GT(policy.encoder_params(), 0);
  ASSERT_LT(policy.encoder_params(), policy.num_params());
  std::mt19937_64 rng(10);
  const GrpoBatch b = MakeGrpoBatch(policy, start, rng);
  const std::vector<RolloutResult> rollouts = RolloutsOf(b, policy.config().image);
  const std::vector<GroupMember> members = {{&rollouts[0], 1.0}, {&rollouts[1], -0.7}};
  VlaPolicy::Workspace ws;
  const int enc = policy.encoder_params();
  nn::Vec frozen = start, free = start;
  nn::Adam adam_frozen(start.size(), {.lr = 1e-3f}), adam_free(start.size(), {.lr = 1e-3f});
  GrpoUpdate(policy, &frozen, &adam_frozen, members, 1.6f, 3, &ws, {.frozen_params = enc});
  GrpoUpdate(policy, &free, &adam_free, members, 1.6f, 3, &ws, {});
  EXPECT_EQ(std::memcmp(frozen.data(), start.data(), sizeof(float) * enc), 0) << "an encoder weight moved";
  EXPECT_NE(std::memcmp(free.data(), start.data(), sizeof(float) * enc), 0) << "unfrozen, the encoder trains";
  long head_moved = 0;
  for (int i = enc; i < start.size(); ++i) head_moved += frozen[i] != start[i];
  EXPECT_GT(head_moved, (start.size() - enc) / 2) << "the head barely trained";
  auto chunk_logp = [&](const nn::Vec& p, int row) {
    policy.Forward(p.data(), b.observations, &ws);
    return policy.head().LogProb(ws.logits, b.tokens, 1.6f).row(row).sum();
  };
  EXPECT_GT(chunk_logp(frozen, 0), chunk_logp(start, 0));
  EXPECT_LT(chunk_logp(frozen, 1), chunk_logp(start, 1));
  nn::Vec p = start;
  EXPECT_THROW(GrpoUpdate(policy, &p, &adam_free, members, 1.6f, 1, &ws, {.frozen_params = -1}), std::invalid_argument);
  EXPECT_THROW(GrpoUpdate(policy, &p, &adam_free, members, 1.6f, 1, &ws, {.frozen_params = policy.num_params() + 1}),
               std::invalid_argument);
  EXPECT_EQ(p, start) << "a refused update changed nothing";
}

}  // namespace
}  // namespace evolve

namespace evolve {
namespace {

// GrpoOptions::threads: the gradient of 2 or 3 threads is the one-thread gradient up to
// float association, the same to the bit on every call for a given count, and a count out
// of range is refused.
TEST(GrpoUpdate, ThreadedGradientsMatchOneThreadAndRepeatExactly) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec params;
  policy.Init(&params, 11);
  std::mt19937_64 rng(12);
  std::vector<RolloutResult> rollouts;
  for (int b = 0; b < 2; ++b)
    for (auto& r : RolloutsOf(MakeGrpoBatch(policy, params, rng), policy.config().image)) rollouts.push_back(r);
  std::vector<GroupMember> members;
  for (size_t i = 0; i < rollouts.size(); ++i) members.push_back({&rollouts[i], i % 2 ? -0.8 : 1.1});
  VlaPolicy::Workspace ws;
  auto gradient = [&](int threads, double* loss) {
    nn::Vec g = nn::Vec::Zero(params.size());
    *loss = GroupGradient(policy, params.data(), members, 1.6f, &ws, g.data(), {.threads = threads});
    return g;
  };
  double l1, l2, l3, l2b;
  const nn::Vec g1 = gradient(1, &l1), g2 = gradient(2, &l2), g3 = gradient(3, &l3), g2b = gradient(2, &l2b);
  ASSERT_GT(g1.norm(), 0);
  EXPECT_LT((g2 - g1).norm(), 1e-5 * g1.norm());
  EXPECT_LT((g3 - g1).norm(), 1e-5 * g1.norm());
  EXPECT_NEAR(l2, l1, 1e-5 * std::abs(l1) + 1e-7);
  EXPECT_NEAR(l3, l1, 1e-5 * std::abs(l1) + 1e-7);
  EXPECT_EQ(std::memcmp(g2.data(), g2b.data(), sizeof(float) * g2.size()), 0) << "2 threads, two calls";
  nn::Vec g = nn::Vec::Zero(params.size());
  EXPECT_THROW(GroupGradient(policy, params.data(), members, 1.6f, &ws, g.data(), {.threads = 0}), std::invalid_argument);
  // More threads than slices: as many threads as slices.
  const nn::Vec g8 = gradient(8, &l2);
  EXPECT_LT((g8 - g1).norm(), 1e-5 * g1.norm());
}

}  // namespace
}  // namespace evolve

namespace evolve {
namespace {

// Rollouts of one chunk each whose recorded log-probabilities are the policy's own at
// `params` (temperature 1), plus `shift` (an off-policy offset).
std::vector<RolloutResult> OnPolicyRollouts(const VlaPolicy& policy, const nn::Vec& params, int n, double shift,
                                            std::mt19937_64& rng) {
  return RolloutsOf(MakeGrpoBatch(policy, params, rng, n, 1.0f, shift), policy.config().image);
}

// SampledKl: zero on the sampling policy itself; exp(d) - d - 1 when every recorded
// log-probability is off by d (the k3 estimator, by hand); every row is counted (more rows
// than one batch of the forward).
TEST(GrpoTrustRegion, SampledKlIsZeroOnPolicyAndTheK3OfAnOffset) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec params;
  policy.Init(&params, 21);
  std::mt19937_64 rng(22);
  VlaPolicy::Workspace ws;
  for (double d : {0.0, 0.1, -0.3}) {
    const auto rollouts = OnPolicyRollouts(policy, params, 3, d, rng);
    std::vector<GroupMember> guard;
    for (const auto& r : rollouts) guard.push_back({&r, 0.0});
    EXPECT_NEAR(SampledKl(policy, params.data(), guard, 1.0f, &ws), std::exp(d) - d - 1, 1e-5) << d;
  }
  std::vector<RolloutResult> many;
  for (int k = 0; k < 30; ++k)
    for (auto& r : OnPolicyRollouts(policy, params, 4, 0.2, rng)) many.push_back(r);
  std::vector<GroupMember> guard;
  for (const auto& r : many) guard.push_back({&r, 0.0});
  EXPECT_NEAR(SampledKl(policy, params.data(), guard, 1.0f, &ws), std::exp(0.2) - 1.2, 1e-5) << "120 rows";
  EXPECT_EQ(SampledKl(policy, params.data(), {}, 1.0f, &ws), 0.0);
}

// GrpoUpdate with max_kl: a step inside the region is the unbounded step to the bit; a step
// past it (a large learning rate) is halved back until the KL is within the bound, or
// undone, and counted; the KL is measured on the guard when one is given; a negative bound
// is refused.
TEST(GrpoTrustRegion, AStepPastTheBoundIsHalvedBackAndOneInsideIsUntouched) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec start;
  policy.Init(&start, 23);
  std::mt19937_64 rng(24);
  auto rollouts = OnPolicyRollouts(policy, start, 4, 0.0, rng);
  const std::vector<GroupMember> members = {{&rollouts[0], 1.0}, {&rollouts[1], -1.0}, {&rollouts[2], 0.5},
                                            {&rollouts[3], -0.5}};
  VlaPolicy::Workspace ws;
  auto update = [&](float lr, double max_kl, const std::vector<GroupMember>* guard, TrustRegionStats* st) {
    nn::Vec p = start;
    nn::Adam adam(start.size(), {.lr = lr});
    GrpoUpdate(policy, &p, &adam, members, 1.0f, 1, &ws, {.max_kl = max_kl}, nullptr, guard, st);
    return p;
  };
  TrustRegionStats loose, tight;
  const nn::Vec free = update(1e-2f, 0.0, nullptr, nullptr);
  const double free_kl = SampledKl(policy, free.data(), members, 1.0f, &ws);
  ASSERT_GT(free_kl, 1e-3) << "the unbounded step hardly moved the policy";
  EXPECT_EQ(update(1e-2f, 10 * free_kl, nullptr, &loose), free) << "a step inside the region was changed";
  EXPECT_EQ(loose.steps, 1);
  EXPECT_EQ(loose.backtracked + loose.undone, 0);
  EXPECT_NEAR(loose.kl_max, free_kl, 1e-9);
  const double bound = free_kl / 20;
  const nn::Vec held = update(1e-2f, bound, nullptr, &tight);
  EXPECT_EQ(tight.backtracked + tight.undone, 1);
  EXPECT_LE(SampledKl(policy, held.data(), members, 1.0f, &ws), bound);
  EXPECT_NEAR(tight.kl_max, SampledKl(policy, held.data(), members, 1.0f, &ws), 1e-9);
  if (tight.backtracked) {
    EXPECT_NE(held, start) << "halved back, yet not moved at all";
  }
  // Measured on a guard of other states: the bound applies there.
  auto others = OnPolicyRollouts(policy, start, 4, 0.0, rng);
  std::vector<GroupMember> guard;
  for (const auto& r : others) guard.push_back({&r, 0.0});
  TrustRegionStats on_guard;
  const nn::Vec g = update(1e-2f, SampledKl(policy, free.data(), guard, 1.0f, &ws) / 20, &guard, &on_guard);
  EXPECT_EQ(on_guard.backtracked + on_guard.undone, 1);
  EXPECT_LE(on_guard.kl_max, SampledKl(policy, free.data(), guard, 1.0f, &ws) / 20 + 1e-12);
  // The bound is on the update's own move, from the policy before it: rollouts sampled by
  // an older policy (far from this one) do not make a small step look large.
  auto stale = OnPolicyRollouts(policy, start, 4, 0.3, rng);
  const std::vector<GroupMember> old_members = {{&stale[0], 1.0}, {&stale[1], -1.0}, {&stale[2], 0.5}, {&stale[3], -0.5}};
  ASSERT_GT(SampledKl(policy, start.data(), old_members, 1.0f, &ws), 0.04);
  nn::Vec small = start;
  nn::Adam slow(start.size(), {.lr = 1e-6f});
  TrustRegionStats small_st;
  GrpoUpdate(policy, &small, &slow, old_members, 1.0f, 1, &ws, {.max_kl = 1e-3}, nullptr, nullptr, &small_st);
  EXPECT_EQ(small_st.backtracked + small_st.undone, 0) << "a small step was judged by the sampling policy's distance";
  EXPECT_LT(small_st.kl_max, 1e-3);
  EXPECT_NE(small, start);
  nn::Vec p = start;
  nn::Adam adam(start.size(), {.lr = 1e-2f});
  EXPECT_THROW(GrpoUpdate(policy, &p, &adam, members, 1.0f, 1, &ws, {.max_kl = -1.0}), std::invalid_argument);
  EXPECT_EQ(p, start);
  EXPECT_THROW(MeanK3({0.0, 1.0}, {0.0}), std::invalid_argument);
  EXPECT_NEAR(MeanK3({0.5}, {0.0}), std::exp(0.5) - 1.5, 1e-12);
}

}  // namespace
}  // namespace evolve

namespace evolve {
namespace {

// ProjectConflicting (PCGrad), by hand: g1 = (1, 0) and g2 = (-1, 1) conflict (dot -1), so
// g1 loses its component along g2, (1, 0) + 0.5 (-1, 1) = (0.5, 0.5), and g2 its along g1,
// (0, 1); a third gradient agreeing with both, (0, 1) (dot 0 with g1: not a conflict), is
// left alone; the sum is returned; sizes that differ and an empty list are refused.
TEST(GrpoSurgery, ConflictingGradientsLoseTheirComponentAlongEachOtherByHand) {
  auto vec = [](std::initializer_list<float> v) {
    nn::Vec x(static_cast<Eigen::Index>(v.size()));
    Eigen::Index i = 0;
    for (float f : v) x[i++] = f;
    return x;
  };
  std::vector<nn::Vec> g = {vec({1, 0}), vec({-1, 1})};
  SurgeryStats st;
  const nn::Vec sum = ProjectConflicting(&g, 7, &st);
  EXPECT_FLOAT_EQ(g[0][0], 0.5f);
  EXPECT_FLOAT_EQ(g[0][1], 0.5f);
  EXPECT_FLOAT_EQ(g[1][0], 0.0f);
  EXPECT_FLOAT_EQ(g[1][1], 1.0f);
  EXPECT_FLOAT_EQ(sum[0], 0.5f);
  EXPECT_FLOAT_EQ(sum[1], 1.5f);
  EXPECT_EQ(st.pairs, 2);
  EXPECT_EQ(st.conflicts, 2);
  EXPECT_NEAR(st.cos_sum, -2 / std::sqrt(2.0), 1e-12);  // cos((1,0), (-1,1)) = -1/sqrt(2), twice
  EXPECT_NEAR(st.abs_cos_sum, 2 / std::sqrt(2.0), 1e-12);
  std::vector<nn::Vec> agree = {vec({1, 0}), vec({0, 1}), vec({1, 1})};
  SurgeryStats none;
  const nn::Vec s2 = ProjectConflicting(&agree, 7, &none);
  EXPECT_EQ(none.pairs, 6);
  EXPECT_EQ(none.conflicts, 0);
  EXPECT_FLOAT_EQ(s2[0], 2.0f);
  EXPECT_FLOAT_EQ(s2[1], 2.0f);
  // Three gradients where the order matters: the result is a function of the seed alone.
  std::vector<nn::Vec> a = {vec({1, 0, 0}), vec({-1, 1, 0}), vec({-1, -1, 1})}, b = a;
  const nn::Vec sa = ProjectConflicting(&a, 3), sb = ProjectConflicting(&b, 3);
  EXPECT_EQ(sa, sb);
  std::vector<nn::Vec> bad = {vec({1, 0}), vec({1, 0, 0})}, empty;
  EXPECT_THROW(ProjectConflicting(&bad, 0), std::invalid_argument);
  EXPECT_THROW(ProjectConflicting(&empty, 0), std::invalid_argument);
}

// GrpoOptions::gradient_surgery in GrpoUpdate: a step whose members are all one part is the
// plain step to the bit; two parts (groups of opposite advantages on the same chunks, whose
// gradients conflict) give another step, Adam's on the projected gradients; the counts say
// one conflict each way.
TEST(GrpoSurgery, TwoConflictingGroupsTakeTheProjectedStepAndOneGroupThePlainOne) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec start;
  policy.Init(&start, 13);
  std::mt19937_64 rng(14);
  const std::vector<RolloutResult> rollouts = RolloutsOf(MakeGrpoBatch(policy, start, rng), policy.config().image);
  VlaPolicy::Workspace ws;
  // Group A reinforces rollout 0 and pushes down 1; group B nearly the reverse, weaker.
  const std::vector<GroupMember> one_part = {{&rollouts[0], 1.0, 0}, {&rollouts[1], -1.0, 0},
                                             {&rollouts[0], -0.6, 0}, {&rollouts[1], 0.5, 0}};
  std::vector<GroupMember> two_parts = one_part;
  two_parts[2].part = two_parts[3].part = 1;
  nn::Vec plain = start, same = start, surg = start;
  nn::Adam a1(start.size(), {.lr = 1e-3f}), a2(start.size(), {.lr = 1e-3f}), a3(start.size(), {.lr = 1e-3f});
  GrpoUpdate(policy, &plain, &a1, one_part, 1.6f, 1, &ws, {});
  SurgeryStats st_one, st_two;
  GrpoUpdate(policy, &same, &a2, one_part, 1.6f, 1, &ws, {.gradient_surgery = true}, nullptr, nullptr, nullptr, nullptr,
             &st_one);
  EXPECT_EQ(std::memcmp(plain.data(), same.data(), sizeof(float) * plain.size()), 0) << "one part: not the plain step";
  EXPECT_EQ(st_one.pairs, 0);
  GrpoUpdate(policy, &surg, &a3, two_parts, 1.6f, 1, &ws, {.gradient_surgery = true}, nullptr, nullptr, nullptr, nullptr,
             &st_two);
  EXPECT_EQ(st_two.pairs, 2);
  EXPECT_EQ(st_two.conflicts, 2) << "opposite advantages on the same chunks did not conflict";
  EXPECT_NE(plain, surg);
  // The step is Adam's on ProjectConflicting of the two groups' gradients, each weighted by
  // its share of the step's tokens (here a half each), seeded by the optimizer's step count.
  std::vector<nn::Vec> g;
  for (int part = 0; part < 2; ++part) {
    std::vector<GroupMember> m;
    for (const GroupMember& x : two_parts)
      if (x.part == part) m.push_back(x);
    g.push_back(nn::Vec::Zero(start.size()));
    GroupGradient(policy, start.data(), m, 1.6f, &ws, g.back().data());
    g.back() *= 0.5f;
  }
  nn::Vec by_hand = start, step = ProjectConflicting(&g, 0);
  nn::Adam a4(start.size(), {.lr = 1e-3f});
  a4.Step(&by_hand, &step);
  EXPECT_EQ(std::memcmp(by_hand.data(), surg.data(), sizeof(float) * surg.size()), 0)
      << "the surgery step is not Adam's on the projected gradients";
}

}  // namespace
}  // namespace evolve
