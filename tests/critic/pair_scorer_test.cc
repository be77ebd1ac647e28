// Encoding each frame once (issue 15 §4): the cache finds frames by their full content,
// evicts the least recently used, and the scorer gives ProgressCritic::Forward's values
// (bit for bit, pair by pair; to float rounding against a batched Forward) while encoding
// a frame scored in several pairs only once. A pair's value does not depend on its batch.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "critic/critic_checkpoints.h"
#include "critic/encoding_cache.h"
#include "critic/ensemble_scorer.h"
#include "critic/pair_scorer.h"
#include <map>
#include "learner/instruction_tokenizer.h"

namespace evolve {
namespace {

std::vector<uint8_t> RandomFrame(int s, std::mt19937_64& rng) {
  std::vector<uint8_t> f(6 * s * s);
  for (auto& b : f) b = static_cast<uint8_t>(rng());
  return f;
}

TEST(EncodingCache, FindsByFullContentAndInstruction) {
  std::mt19937_64 rng(1);
  auto f = RandomFrame(8, rng);
  EncodingCache c(4);
  EXPECT_EQ(c.Find(f.data(), f.size(), "open the drawer"), nullptr);
  c.Insert(f.data(), f.size(), "open the drawer", {1.f, 2.f});
  const auto* e = c.Find(f.data(), f.size(), "open the drawer");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(*e, (std::vector<float>{1.f, 2.f}));
  EXPECT_EQ(c.Find(f.data(), f.size(), "close the drawer"), nullptr);  // FiLM: another instruction, another encoding
  auto g = f;
  g[g.size() / 2] ^= 1;  // one bit of one pixel
  EXPECT_EQ(c.Find(g.data(), g.size(), "open the drawer"), nullptr);
  EXPECT_EQ(c.hits(), 1);
  EXPECT_EQ(c.misses(), 3);
  c.Insert(f.data(), f.size(), "open the drawer", {3.f});  // replaces
  EXPECT_EQ(c.size(), 1);
  EXPECT_EQ(*c.Find(f.data(), f.size(), "open the drawer"), std::vector<float>{3.f});
}

TEST(EncodingCache, EvictsTheLeastRecentlyUsedAndZeroKeepsNothing) {
  std::mt19937_64 rng(2);
  std::vector<std::vector<uint8_t>> f;
  for (int i = 0; i < 4; ++i) f.push_back(RandomFrame(4, rng));
  EncodingCache c(3);
  for (int i = 0; i < 3; ++i) c.Insert(f[i].data(), f[i].size(), "x", {float(i)});
  ASSERT_NE(c.Find(f[0].data(), f[0].size(), "x"), nullptr);  // 0 is now the most recent
  c.Insert(f[3].data(), f[3].size(), "x", {3.f});             // evicts 1
  EXPECT_EQ(c.size(), 3);
  EXPECT_EQ(c.evictions(), 1);
  EXPECT_EQ(c.Find(f[1].data(), f[1].size(), "x"), nullptr);
  for (int i : {0, 2, 3}) EXPECT_NE(c.Find(f[i].data(), f[i].size(), "x"), nullptr) << i;

  EncodingCache none(0);
  none.Insert(f[0].data(), f[0].size(), "x", {0.f});
  EXPECT_EQ(none.Find(f[0].data(), f[0].size(), "x"), nullptr);
  EXPECT_EQ(none.size(), 0);
  EXPECT_THROW(EncodingCache(-1), std::invalid_argument);
}

class PairScorerTest : public ::testing::Test {
 protected:
  PairScorerTest() : critic_(ProgressCritic::Config{16, 16}) {
    critic_.Init(&params_, 3);
    params_ += nn::Vec::Random(params_.size()) * 0.05f;
  }
  // ProgressCritic::Forward on pairs [first, first + count), one batch.
  std::vector<float> Forward(const std::vector<PairScorer::Pair>& pairs, size_t first, size_t count) {
    const int s = critic_.config().image, plane = 3 * s * s;
    ProgressCritic::Batch b;
    ProgressCritic::ResizeBatch(count, s, &b);
    for (size_t i = 0; i < count; ++i) {
      critic_.SetFrame(pairs[first + i].a, pairs[first + i].a + plane, s, &b, i, 0);
      critic_.SetFrame(pairs[first + i].b, pairs[first + i].b + plane, s, &b, i, 1);
      b.tokens[i] = InstructionTokenizer::Benchmark().Encode(*pairs[first + i].instruction);
    }
    ProgressCritic::Workspace ws;
    critic_.Forward(params_.data(), b, &ws);
    std::vector<float> v(count);
    for (size_t i = 0; i < v.size(); ++i) v[i] = ws.value(i, 0);
    return v;
  }
  // The reference: Forward on each pair alone.
  std::vector<float> Reference(const std::vector<PairScorer::Pair>& pairs) {
    std::vector<float> v;
    for (size_t i = 0; i < pairs.size(); ++i) v.push_back(Forward(pairs, i, 1)[0]);
    return v;
  }
  ProgressCritic critic_;
  nn::Vec params_;
};

TEST_F(PairScorerTest, AnIntervalRolloutEncodesEachFrameOnceWithForwardsExactValues) {
  // The checks of interval mode over 256 steps: every 16 steps (latest milestone, now),
  // milestones every 64; frames at every check step, two rollouts interleaved.
  std::mt19937_64 rng(4);
  const std::string instr[2] = {"put the bowl on the plate", "open the top drawer of the cabinet"};
  std::map<int, std::vector<uint8_t>> frames[2];
  for (int r = 0; r < 2; ++r)
    for (int t = 0; t <= 256; t += 16) frames[r][t] = RandomFrame(16, rng);
  PairScorer cached(critic_, params_, 64), plain(critic_, params_, 0);
  int pairs_total = 0;
  for (int t = 16; t <= 256; t += 16) {
    std::vector<PairScorer::Pair> batch;  // both rollouts' checks of this step, one batch
    const int milestone = 64 * ((t - 1) / 64);  // ProgressEstimator's latest milestone before t
    for (int r = 0; r < 2; ++r) batch.push_back({frames[r][milestone].data(), frames[r][t].data(), &instr[r]});
    std::vector<float> a, b;
    cached.Score(batch, &a);
    plain.Score(batch, &b);
    const auto ref = Reference(batch), batched = Forward(batch, 0, batch.size());
    ASSERT_EQ(a.size(), ref.size());
    for (size_t i = 0; i < ref.size(); ++i) {
      EXPECT_EQ(a[i], ref[i]) << "t " << t << " pair " << i;  // cached encodings: Forward itself
      EXPECT_EQ(b[i], ref[i]) << "t " << t << " pair " << i;
      EXPECT_NEAR(batched[i], ref[i], 1e-3) << "t " << t << " pair " << i;  // float rounding of batched layers only
    }
    pairs_total += batch.size();
  }
  EXPECT_EQ(pairs_total, 32);
  EXPECT_EQ(plain.frames_encoded(), 2 * pairs_total);
  // The first frame of each rollout, then one new frame per check.
  EXPECT_EQ(cached.frames_encoded(), pairs_total + 2);
  EXPECT_EQ(cached.cache().hits(), pairs_total - 2);
}

TEST_F(PairScorerTest, PairsOfOneBatchThatShareAFrameEncodeItOnce) {
  std::mt19937_64 rng(5);
  const std::string instr = "turn on the stove";
  auto m = RandomFrame(16, rng), x = RandomFrame(16, rng), y = RandomFrame(16, rng);
  PairScorer s(critic_, params_, 8);
  std::vector<PairScorer::Pair> batch = {{m.data(), x.data(), &instr}, {m.data(), y.data(), &instr}, {x.data(), x.data(), &instr}};
  std::vector<float> v;
  s.Score(batch, &v);
  EXPECT_EQ(s.frames_encoded(), 3);  // m, x, y
  const auto ref = Reference(batch);
  for (size_t i = 0; i < ref.size(); ++i) EXPECT_EQ(v[i], ref[i]) << i;
  s.Score({}, &v);
  EXPECT_TRUE(v.empty());
}

TEST_F(PairScorerTest, APairsValueDoesNotDependOnItsBatchOrOnTheCache) {
  // A synchronous TTT run is reproducible only if the critic's answer to a pair is the
  // same whichever worker scores it, with whichever other pairs, cold or warm.
  std::mt19937_64 rng(6);
  const std::string instr[2] = {"pick up the ketchup and place it in the basket", "put the bowl on the plate"};
  std::vector<std::vector<uint8_t>> f;
  for (int i = 0; i < 9; ++i) f.push_back(RandomFrame(16, rng));
  const PairScorer::Pair probe{f[0].data(), f[1].data(), &instr[0]};
  std::vector<float> v;
  PairScorer alone(critic_, params_, 8);
  alone.Score({probe}, &v);
  const float expected = v[0];
  for (int trial = 0; trial < 6; ++trial) {
    PairScorer s(critic_, params_, trial % 2 ? 0 : 64);
    std::vector<PairScorer::Pair> batch;
    for (int k = 0; k < 3 + 5 * trial; ++k)
      batch.push_back({f[rng() % 9].data(), f[rng() % 9].data(), &instr[rng() % 2]});
    if (trial >= 2) s.Score(batch, &v);  // a warm cache (it may hold the probe's frames)
    batch.insert(batch.begin() + trial % batch.size(), probe);
    s.Score(batch, &v);
    EXPECT_EQ(v[trial % (batch.size() - 1)], expected) << "trial " << trial;
  }
}

TEST_F(PairScorerTest, AnEnsembleOfOneIsThatCriticAndOfSeveralItsRuleOverEachMembersOwnAnswer) {
  std::mt19937_64 rng(6);
  const std::string instr = "put the bowl on the plate";
  std::vector<std::vector<uint8_t>> f;
  for (int i = 0; i < 5; ++i) f.push_back(RandomFrame(16, rng));
  std::vector<PairScorer::Pair> batch;
  for (int i = 1; i < 5; ++i) batch.push_back({f[0].data(), f[i].data(), &instr});
  // A second member: the same architecture, other weights.
  nn::Vec other = params_ + nn::Vec::Random(params_.size()) * 0.05f;
  PairScorer alone(critic_, params_, 16), alone2(critic_, other, 16);
  std::vector<float> a, a2;
  alone.Score(batch, &a);
  alone2.Score(batch, &a2);
  EnsembleScorer one({{&critic_, &params_}}, EnsembleRule::FromName("mean-std", 2.0), 16);
  std::vector<float> v;
  one.Score(batch, &v);
  ASSERT_EQ(v.size(), a.size());
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(v[i], a[i]) << i;  // bit for bit, whatever the rule
  for (const char* rule : {"min", "mean", "mean-std"}) {
    EnsembleScorer two({{&critic_, &params_}, {&critic_, &other}}, EnsembleRule::FromName(rule), 16);
    two.Score(batch, &v);
    bool differs = false;
    for (size_t i = 0; i < v.size(); ++i) {
      EXPECT_EQ(v[i], static_cast<float>(EnsembleRule::FromName(rule).Combine({a[i], a2[i]}))) << rule << " " << i;
      differs |= a[i] != a2[i];
    }
    EXPECT_TRUE(differs) << "the members should disagree somewhere for the rule to matter";
    EXPECT_EQ(two.size(), 2);
    EXPECT_EQ(two.frames_encoded(), 2 * 5);  // each member encodes each frame once
  }
  ProgressCritic wide(ProgressCritic::Config{32, 16});
  nn::Vec wide_params;
  wide.Init(&wide_params, 1);
  EXPECT_THROW(EnsembleScorer({{&critic_, &params_}, {&wide, &wide_params}}, EnsembleRule(), 16), std::invalid_argument);
  EXPECT_THROW(EnsembleScorer({}, EnsembleRule(), 16), std::invalid_argument);
}

TEST_F(PairScorerTest, ACriticListLoadsOneArchitectureOrSaysWhichPathIsWrong) {
  const std::string dir = ::testing::TempDir();
  const std::string a = dir + "/ens_a.ckpt", b = dir + "/ens_b.ckpt", wide = dir + "/ens_wide.ckpt";
  std::string error;
  ASSERT_TRUE(nn::SaveCheckpoint(a, {critic_.architecture(), params_, {}, "{}"}, &error)) << error;
  ASSERT_TRUE(nn::SaveCheckpoint(b, {critic_.architecture(), params_ * 0.5f, {}, "{}"}, &error)) << error;
  ProgressCritic w(ProgressCritic::Config{32, 16});
  nn::Vec wp;
  w.Init(&wp, 1);
  ASSERT_TRUE(nn::SaveCheckpoint(wide, {w.architecture(), wp, {}, "{}"}, &error)) << error;
  CriticCheckpoints c;
  ASSERT_EQ(LoadCriticCheckpoints(a + "," + b, &c), "");
  ASSERT_EQ(c.size(), 2);
  EXPECT_EQ(c.paths, (std::vector<std::string>{a, b}));
  const auto m = c.Members();
  EXPECT_EQ((*m[1].params)[0], params_[0] * 0.5f);
  EXPECT_NE(LoadCriticCheckpoints(a + "," + wide, &c).find(wide + " is a "), std::string::npos);
  EXPECT_NE(LoadCriticCheckpoints(a + "," + dir + "/missing.ckpt", &c).find("missing.ckpt"), std::string::npos);
  std::string nine = a;
  for (int k = 0; k < 8; ++k) nine += "," + a;
  EXPECT_NE(LoadCriticCheckpoints(nine, &c).find("at most 8 checkpoints"), std::string::npos);
}

}  // namespace
}  // namespace evolve
