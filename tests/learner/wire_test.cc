// What travels between actors and the learner: rollouts (images coded exactly, so the
// learner's first GRPO ratio is 1), weights (architecture and parameters), and the
// validation that keeps malformed messages from the optimizer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "learner/rollout_codec.h"
#include "learner/weights_payload.h"

namespace evolve {
namespace {

TEST(Wire, StackedImageValuesAreCodedExactly) {
  std::mt19937 rng(1);
  for (int S : {64, 128, 256}) {
    const int s = 64;
    std::vector<uint8_t> a(S * S * 3), e(S * S * 3);
    for (auto& x : a) x = static_cast<uint8_t>(rng());
    for (auto& x : e) x = static_cast<uint8_t>(rng());
    std::vector<float> stacked(6 * s * s);
    StackCameras(a.data(), e.data(), S, s, 0, 0, stacked.data());
    const int levels = StackLevels(S, s);
    for (float v : stacked) {
      const int16_t q = QuantizeStacked(v, levels);
      ASSERT_GE(q, 0);
      ASSERT_LE(q, levels);
      const float back = DequantizeStacked(q, levels);
      ASSERT_EQ(std::memcmp(&back, &v, sizeof(float)), 0) << "S " << S << " value " << v;
    }
  }
}

RolloutResult SampleRollout(int chunks, int image) {
  RolloutResult r;
  VlaPolicy::ResizeBatch(chunks, image, &r.chunks);
  std::mt19937 rng(2);
  for (int i = 0; i < r.chunks.images.size(); ++i)
    r.chunks.images.data()[i] = DequantizeStacked(static_cast<int16_t>(rng() % 1021), 1020);
  for (int i = 0; i < r.chunks.proprio.size(); ++i) r.chunks.proprio.data()[i] = 0.01f * i;
  for (int c = 0; c < chunks; ++c) r.chunks.tokens[c] = {3, 9, 4};
  for (int i = 0; i < chunks * kTokens; ++i) {
    r.chunk_tokens.push_back(static_cast<int>(rng() % kBins));
    r.chunk_logp.push_back(-0.01 * (i % 300) - 1e-3);
  }
  r.steps = chunks * kChunk;
  return r;
}

rollout_t Encoded(const RolloutResult& r, int image) {
  rollout_t m{};
  m.job_id = 5;
  m.sender = "actor-x";
  m.reward = 0.5;
  EncodeRolloutChunks(r, image, 2 * image, &m);
  return m;
}

TEST(Wire, RolloutsRoundTripBitForBit) {
  const int image = 8;
  const RolloutResult r = SampleRollout(3, image);
  const rollout_t m = Encoded(r, image);
  RolloutResult back;
  std::string error;
  ASSERT_TRUE(DecodeRolloutChunks(m, image, &back, &error)) << error;
  EXPECT_TRUE(back.chunks.images == r.chunks.images);
  EXPECT_TRUE(back.chunks.proprio == r.chunks.proprio);
  EXPECT_EQ(back.chunks.tokens, r.chunks.tokens);
  EXPECT_EQ(back.chunk_tokens, r.chunk_tokens);
  for (size_t i = 0; i < r.chunk_logp.size(); ++i) EXPECT_NEAR(back.chunk_logp[i], r.chunk_logp[i], 1e-6);
  EXPECT_EQ(back.steps, r.steps);
}

TEST(Wire, MalformedRolloutsAreRejectedWithAReason) {
  const int image = 8;
  const rollout_t good = Encoded(SampleRollout(2, image), image);
  RolloutResult out;
  std::string error;
  auto rejects = [&](rollout_t m, const std::string& what) {
    error.clear();
    EXPECT_FALSE(DecodeRolloutChunks(m, image, &out, &error)) << what;
    EXPECT_NE(error.find("job 5"), std::string::npos) << error;
  };
  rollout_t m = good;
  m.num_chunks = 3;
  rejects(m, "chunk count");
  m = good;
  m.images.pop_back();
  rejects(m, "image values");
  m = good;
  m.image = 16;
  rejects(m, "image size");
  m = good;
  m.proprio[3] = std::numeric_limits<float>::quiet_NaN();
  rejects(m, "NaN proprio");
  m = good;
  m.logp_old[0] = std::numeric_limits<float>::infinity();
  rejects(m, "inf logp");
  m = good;
  m.action_tokens[0] = 300;
  rejects(m, "token range");
  m = good;
  m.reward = std::nan("");
  rejects(m, "NaN reward");
  m = good;
  m.images[0] = -1;
  rejects(m, "image value");
  EXPECT_TRUE(DecodeRolloutChunks(good, image, &out, &error)) << error;
}

TEST(Wire, WeightsRoundTripAndDamageIsRefused) {
  nn::Vec p(5);
  p << 1, -2, 3.5f, 0, 7;
  const auto bytes = EncodeWeights("policy/v1 image=64", p);
  std::string arch, error;
  nn::Vec back;
  ASSERT_TRUE(DecodeWeights(bytes, &arch, &back, &error)) << error;
  EXPECT_EQ(arch, "policy/v1 image=64");
  EXPECT_TRUE(back == p);
  auto bad = bytes;
  bad[0] = 'X';
  EXPECT_FALSE(DecodeWeights(bad, &arch, &back, &error));
  bad = bytes;
  bad.pop_back();
  EXPECT_FALSE(DecodeWeights(bad, &arch, &back, &error));
  // A payload with no parameters (found by the fuzzer: memcpy from a null pointer).
  ASSERT_TRUE(DecodeWeights(EncodeWeights("", nn::Vec()), &arch, &back, &error)) << error;
  EXPECT_EQ(back.size(), 0);
  nn::Vec nan = p;
  nan[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(DecodeWeights(EncodeWeights("a", nan), &arch, &back, &error));
  EXPECT_NE(error.find("parameter 2"), std::string::npos);
}

}  // namespace
}  // namespace evolve
