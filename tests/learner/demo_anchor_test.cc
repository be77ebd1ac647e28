// The demonstration anchor (learner/demo_anchor.h) and its frames file (learner/demo_frames.h):
// the file round-trips and refuses damage; the anchor's loss is the SFT cross-entropy times
// its weight, its gradient matches central differences, its batch depends on the step alone,
// a few steps on it alone learn the demonstrated tokens, and inside GrpoUpdate it adds to the
// group's step.
#include "learner/demo_anchor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "learner/grpo_update.h"
#include "learner/instruction_tokenizer.h"
#include "learner/nn/adam.h"
#include "tests/learner/grad_check.h"

namespace evolve {
namespace {

// n frames of random images and proprioception, two instructions, random target bins.
DemoFrames RandomFrames(int image, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255), bin(0, kBins - 1), which(0, 1);
  std::uniform_real_distribution<float> u(-1, 1);
  DemoFrames d;
  d.image = image;
  d.instruction_tokens = {InstructionTokenizer::Benchmark().Encode("turn on the stove"),
                          InstructionTokenizer::Benchmark().Encode("put the moka pot on the stove")};
  for (int i = 0; i < n; ++i) {
    SftDataset::Frame f;
    f.agentview.resize(static_cast<size_t>(image) * image * 3);
    f.eye_in_hand.resize(f.agentview.size());
    for (auto& b : f.agentview) b = static_cast<uint8_t>(byte(rng));
    for (auto& b : f.eye_in_hand) b = static_cast<uint8_t>(byte(rng));
    for (auto& p : f.proprio) p = u(rng);
    for (auto& t : f.target) t = bin(rng);
    f.tokens_index = which(rng);
    d.frames.push_back(std::move(f));
  }
  return d;
}

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "/" + name; }

TEST(DemoFrames, SaveLoadRoundTripsEveryByte) {
  const DemoFrames d = RandomFrames(16, 5, 1);
  const std::string path = TempPath("frames_roundtrip.bin");
  std::string error;
  ASSERT_TRUE(d.Save(path, &error)) << error;
  DemoFrames back;
  ASSERT_TRUE(DemoFrames::Load(path, &back, &error)) << error;
  EXPECT_EQ(back.image, 16);
  EXPECT_EQ(back.instruction_tokens, d.instruction_tokens);
  ASSERT_EQ(back.frames.size(), d.frames.size());
  for (size_t i = 0; i < d.frames.size(); ++i) {
    EXPECT_EQ(back.frames[i].agentview, d.frames[i].agentview);
    EXPECT_EQ(back.frames[i].eye_in_hand, d.frames[i].eye_in_hand);
    EXPECT_EQ(back.frames[i].proprio, d.frames[i].proprio);
    EXPECT_EQ(back.frames[i].target, d.frames[i].target);
    EXPECT_EQ(back.frames[i].tokens_index, d.frames[i].tokens_index);
  }
}

TEST(DemoFrames, DamagedTruncatedOrForeignFilesAreRefusedWithThePath) {
  const DemoFrames d = RandomFrames(16, 3, 2);
  const std::string path = TempPath("frames_damaged.bin");
  std::string error;
  ASSERT_TRUE(d.Save(path, &error)) << error;
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto load = [&](const std::string& content) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
    DemoFrames out;
    error.clear();
    return DemoFrames::Load(path, &out, &error);
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  EXPECT_FALSE(load(flipped));
  EXPECT_NE(error.find("checksum"), std::string::npos) << error;
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_FALSE(load(bytes.substr(0, bytes.size() - 100)));
  EXPECT_FALSE(load("HDF5 and not a frames file at all........"));
  EXPECT_NE(error.find("EVDA"), std::string::npos) << error;
  DemoFrames out;
  EXPECT_FALSE(DemoFrames::Load(TempPath("no_such_frames.bin"), &out, &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
}

TEST(DemoAnchor, RefusesBadArgumentsWithTheValues) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  EXPECT_THROW(DemoAnchor(policy, RandomFrames(16, 2, 3), 0.0, 8, 0), std::invalid_argument);
  EXPECT_THROW(DemoAnchor(policy, RandomFrames(16, 2, 3), 1.0, 0, 0), std::invalid_argument);
  EXPECT_THROW(DemoAnchor(policy, RandomFrames(16, 0, 3), 1.0, 8, 0), std::invalid_argument);
  try {
    DemoAnchor(policy, RandomFrames(32, 2, 3), 1.0, 8, 0);
    FAIL() << "a 32 px dataset for a 16 px policy was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("32"), std::string::npos) << e.what();
  }
  DemoFrames bad = RandomFrames(16, 2, 3);
  bad.frames[1].target[3] = kBins;
  EXPECT_THROW(DemoAnchor(policy, bad, 1.0, 8, 0), std::invalid_argument);
}

// Weight w: the loss and the gradient are w times those of weight 1, to float rounding; the
// same step draws the same batch (a resumed run draws what the first did), another step
// another one.
TEST(DemoAnchor, LossScalesWithTheWeightAndTheBatchIsTheStepsAlone) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec params;
  policy.Init(&params, 4);
  DemoAnchor one(policy, RandomFrames(16, 40, 5), 1.0, 8, 7), three(policy, RandomFrames(16, 40, 5), 3.0, 8, 7);
  nn::Vec g1 = nn::Vec::Zero(params.size()), g3 = nn::Vec::Zero(params.size()), again = nn::Vec::Zero(params.size()),
          other = nn::Vec::Zero(params.size());
  const double l1 = one.AddGradient(params.data(), 12, g1.data());
  const double l3 = three.AddGradient(params.data(), 12, g3.data());
  EXPECT_GT(l1, 0);
  EXPECT_NEAR(l3, 3 * l1, 1e-5 * l3);
  EXPECT_LT((g3 - 3 * g1).norm(), 1e-4 * g3.norm());
  one.AddGradient(params.data(), 12, again.data());
  EXPECT_EQ(again, g1) << "step 12 drew another batch the second time";
  one.AddGradient(params.data(), 13, other.data());
  EXPECT_GT((other - g1).norm(), 1e-3 * g1.norm()) << "steps 12 and 13 drew the same batch";
  EXPECT_EQ(one.calls(), 3);
  // AddGradient adds: a second call on the same buffer doubles it.
  one.AddGradient(params.data(), 12, again.data());
  EXPECT_LT((again - 2 * g1).norm(), 1e-5 * g1.norm());
}

TEST(DemoAnchor, GradientMatchesCentralDifferences) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec params;
  policy.Init(&params, 8);
  params += nn::Vec::Random(params.size()) * 0.05f;
  DemoAnchor anchor(policy, RandomFrames(16, 6, 9), 0.5, 4, 1);
  nn::Vec grads = nn::Vec::Zero(params.size()), scratch(params.size());
  anchor.AddGradient(params.data(), 0, grads.data());
  auto loss = [&] {
    scratch.setZero();
    return anchor.AddGradient(params.data(), 0, scratch.data());
  };
  // The 60 largest components: the loss is a float near 5.5, so a difference quotient of a
  // tiny component is mostly rounding.
  std::vector<int> order(params.size());
  for (int i = 0; i < params.size(); ++i) order[i] = i;
  std::partial_sort(order.begin(), order.begin() + 60, order.end(),
                    [&](int a, int b) { return std::abs(grads[a]) > std::abs(grads[b]); });
  const std::vector<int> which(order.begin(), order.begin() + 60);
  EXPECT_LT(nn::testing::GradError(loss, params.data(), params.size(), grads.data(), 1e-3f, which), 5e-2);
}

// A small run that converges: Adam on the anchor alone takes the cross-entropy of 16 frames
// well down from a fresh policy's.
TEST(DemoAnchor, StepsOnTheAnchorAloneLearnTheDemonstratedTokens) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec params;
  policy.Init(&params, 10);
  DemoAnchor anchor(policy, RandomFrames(16, 16, 11), 1.0, 16, 3);
  nn::Adam adam(params.size(), {.lr = 3e-3f});
  nn::Vec grads(params.size());
  double first = 0, last = 0;
  for (int step = 0; step < 150; ++step) {
    grads.setZero();
    const double l = anchor.AddGradient(params.data(), step, grads.data());
    if (step == 0) first = l;
    last = l;
    adam.Step(&params, &grads);
  }
  EXPECT_LT(last, 0.7 * first) << "first " << first << ", last " << last;
}

// Inside GrpoUpdate: a group whose advantages are all 0 moves the policy only through the
// anchor, so the update lowers the anchor's loss; without the anchor nothing moves.
TEST(DemoAnchor, InsideGrpoUpdateTheAnchorAloneMovesAZeroAdvantageGroup) {
  VlaPolicy policy(VlaPolicy::Config{16, 16});
  nn::Vec start;
  policy.Init(&start, 12);
  RolloutResult r;
  VlaPolicy::ResizeBatch(1, policy.config().image, &r.chunks);
  r.chunks.images.setConstant(0.1f);
  r.chunks.proprio.setZero();
  r.chunks.tokens[0] = InstructionTokenizer::Benchmark().Encode("turn on the stove");
  r.chunk_tokens.assign(kTokens, 5);
  r.chunk_logp.assign(kTokens, -5.0);
  const std::vector<GroupMember> members = {{&r, 0.0}, {&r, 0.0}};
  DemoAnchor anchor(policy, RandomFrames(16, 8, 13), 1.0, 8, 4);
  VlaPolicy::Workspace ws;
  nn::Vec plain = start, anchored = start;
  nn::Adam adam_plain(start.size(), {.lr = 1e-3f}), adam_anchored(start.size(), {.lr = 1e-3f});
  GrpoUpdate(policy, &plain, &adam_plain, members, 1.0f, 2, &ws, {});
  GrpoUpdate(policy, &anchored, &adam_anchored, members, 1.0f, 2, &ws, {}, nullptr, nullptr, nullptr, &anchor);
  EXPECT_EQ(plain, start) << "a zero-advantage group moved the policy without the anchor";
  EXPECT_EQ(anchor.calls(), 2) << "one anchor batch per epoch";
  nn::Vec scratch = nn::Vec::Zero(start.size());
  const double before = anchor.AddGradient(start.data(), 0, scratch.data());
  const double after = anchor.AddGradient(anchored.data(), 0, scratch.data());
  EXPECT_LT(after, before);
}

}  // namespace
}  // namespace evolve
