// The VLA policy: action binning, end-to-end gradients, determinism, checkpoints, and an
// SFT run that fits a small synthetic dataset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>

#include "tests/learner/grad_check.h"

#include "actor/sim/demo_dataset.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/suites.h"
#include "tests/actor/sim/demo_fixture.h"
#include "learner/instruction_tokenizer.h"
#include "learner/nn/checkpoint.h"
#include "learner/observation.h"
#include "learner/sft_schedule.h"
#include "learner/sft_trainer.h"
#include "learner/vla_policy.h"

namespace evolve {
namespace {

using nn::Mat;

VlaPolicy::Batch RandomBatch(const VlaPolicy& policy, int n, std::mt19937_64& rng) {
  VlaPolicy::Batch b;
  VlaPolicy::ResizeBatch(n, policy.config().image, &b);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (int i = 0; i < b.images.size(); ++i) b.images.data()[i] = u(rng);
  // The body's 8 values drawn as before the phase input existed (same draws, same checks),
  // the grasp-cycle value fixed.
  for (int r = 0; r < n; ++r) {
    for (int j = 0; j < kBodyProprioDims; ++j) b.proprio(r, j) = u(rng);
    b.proprio(r, kBodyProprioDims) = 0.25f;
  }
  for (int i = 0; i < n; ++i) b.tokens[i] = InstructionTokenizer::Benchmark().Encode("turn on the stove");
  return b;
}

// The cross-entropy against random bins as a function of *params (for central differences),
// and its gradient by Backward at *params.
struct CrossEntropyCheck {
  std::function<double()> loss;
  nn::Vec grads;
};
CrossEntropyCheck CrossEntropyAndGradient(const VlaPolicy& policy, nn::Vec* params, const VlaPolicy::Batch& b,
                                          std::mt19937_64& rng, VlaPolicy::Workspace* ws) {
  std::uniform_int_distribution<int> bin(0, kBins - 1);
  auto target = std::make_shared<std::vector<int>>(b.size() * kTokens);
  for (int& t : *target) t = bin(rng);
  CrossEntropyCheck c;
  c.loss = [&policy, params, &b, ws, target] {
    Mat d;
    policy.Forward(params->data(), b, ws);
    return static_cast<double>(policy.head().CrossEntropy(ws->logits, *target, &d));
  };
  Mat dlogits;
  policy.Forward(params->data(), b, ws);
  policy.head().CrossEntropy(ws->logits, *target, &dlogits);
  c.grads = nn::Vec::Zero(params->size());
  policy.Backward(params->data(), b, ws, dlogits, c.grads.data());
  return c;
}

TEST(ActionBins, RoundTripWithinHalfABin) {
  for (double a = -1.0; a <= 1.0; a += 0.01) EXPECT_NEAR(BinToAction(ActionToBin(a)), a, 1.0 / 255 + 1e-9);
  EXPECT_EQ(ActionToBin(-5), 0);
  EXPECT_EQ(ActionToBin(5), 255);
  EXPECT_DOUBLE_EQ(BinToAction(0), -1.0);
  EXPECT_DOUBLE_EQ(BinToAction(255), 1.0);
}

// Halving (every recorded frame, 128 to 64) takes its own unrolled path; it must give what
// the general box average gives, written out here: each output the rounded mean of its 2x2.
TEST(DownsampleImage, HalvingIsTheRoundedMeanOfEach2x2Block) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int S : {2, 8, 128}) {
    std::vector<uint8_t> in(S * S * 3), out(S * S * 3 / 4);
    for (auto& v : in) v = static_cast<uint8_t>(byte(rng));
    in[0] = in[3] = in[S * 3] = in[S * 3 + 3] = 255;  // a block of 255: the sum's top
    DownsampleImage(in.data(), S, S / 2, out.data());
    for (int y = 0; y < S / 2; ++y)
      for (int x = 0; x < S / 2; ++x)
        for (int c = 0; c < 3; ++c) {
          auto at = [&](int yy, int xx) { return static_cast<int>(in[(yy * S + xx) * 3 + c]); };
          const int sum = at(2 * y, 2 * x) + at(2 * y, 2 * x + 1) + at(2 * y + 1, 2 * x) + at(2 * y + 1, 2 * x + 1);
          ASSERT_EQ(out[(y * (S / 2) + x) * 3 + c], (sum + 2) / 4) << "S " << S << " at " << y << "," << x << "," << c;
        }
    EXPECT_EQ(out[0], 255);
  }
  // Other factors keep the general path: 4x4 blocks of 8 average to 8.
  std::vector<uint8_t> flat(16 * 16 * 3, 8), small(4 * 4 * 3);
  DownsampleImage(flat.data(), 16, 4, small.data());
  for (uint8_t v : small) EXPECT_EQ(v, 8);
  EXPECT_THROW(DownsampleImage(flat.data(), 16, 5, small.data()), std::invalid_argument);
}

TEST(Tokenizer, KnownWordsAndUnknown) {
  const auto& tok = InstructionTokenizer::Benchmark();
  const auto ids = tok.Encode("Put the BOWL on the plate, quickly");
  ASSERT_EQ(ids.size(), 7u);
  EXPECT_EQ(ids[1], ids[4]);  // "the" twice
  EXPECT_GT(ids[2], 0);
  EXPECT_EQ(ids[6], 0) << "'quickly' is not in the benchmark vocabulary";
}

TEST(Tokenizer, BigramsNumberTheCorpusWordPairsInOrder) {
  const auto& tok = InstructionTokenizer::Benchmark();
  const auto words = tok.Encode("put both moka pots on the stove");
  const auto pairs = tok.Bigrams(words);
  ASSERT_EQ(pairs.size(), words.size() - 1);
  for (int b : pairs) {
    EXPECT_GT(b, 0) << "a pair of a benchmark instruction is unknown";
    EXPECT_LT(b, tok.bigram_vocab_size());
  }
  // The same words in another order: other pairs. A pair no instruction holds is id 0.
  const auto reversed = tok.Bigrams(tok.Encode("stove the on pots moka both put"));
  EXPECT_NE(reversed, pairs);
  EXPECT_EQ(tok.Bigrams(tok.Encode("stove stove")), std::vector<int>{0});
  EXPECT_TRUE(tok.Bigrams(tok.Encode("stove")).empty());
  EXPECT_THROW(tok.Bigrams({tok.vocab_size()}), std::out_of_range);
  // Tasks 2 and 8 of long share five words; they share fewer pairs.
  const auto a = tok.Bigrams(tok.Encode("turn on the stove and put the moka pot on it"));
  int shared = 0;
  for (int x : a) shared += std::count(pairs.begin(), pairs.end(), x) > 0;
  EXPECT_LT(shared, 3);
}

// The bigram input (issue 19): word order reaches the policy only when asked; the
// embedding is the words' mean plus the pairs' mean (by hand, below); named in the
// architecture; its table's gradients match central differences.
TEST(VlaPolicy, TheBigramInputReadsWordOrderOnlyWhenAsked) {
  const auto& tok = InstructionTokenizer::Benchmark();
  VlaPolicy::Config c{16, 16, 1, 1, 0};
  const VlaPolicy off(c);
  c.bigrams = 1;
  const VlaPolicy on(c);
  EXPECT_EQ(on.num_params(), off.num_params() + tok.bigram_vocab_size() * VisionLanguageEncoder::kEmbed);
  EXPECT_EQ(off.architecture().find("bigrams"), std::string::npos) << "earlier checkpoints' text, unchanged";
  EXPECT_EQ(VlaPolicy::ConfigFromArchitecture(on.architecture()).bigrams, 1);
  EXPECT_EQ(VlaPolicy::ConfigFromArchitecture(off.architecture()).bigrams, 0);
  std::string other = on.architecture();
  other.replace(other.find(" bigrams=") + 9, 1, "9");
  EXPECT_THROW(VlaPolicy::ConfigFromArchitecture(other), std::invalid_argument);
  c.bigrams = 2;
  EXPECT_THROW(VlaPolicy{c}, std::invalid_argument);
  // Without bigrams the parameters a seed draws are those of before, then the table.
  nn::Vec p_off, p_on;
  off.Init(&p_off, 4);
  on.Init(&p_on, 4);
  const int enc_off = off.encoder_params(), table = tok.bigram_vocab_size() * VisionLanguageEncoder::kEmbed;
  EXPECT_EQ(on.encoder_params(), enc_off + table);
  EXPECT_EQ(p_on.head(enc_off), p_off.head(enc_off));
  std::mt19937_64 rng(3);
  auto b = RandomBatch(on, 2, rng);
  b.tokens[0] = tok.Encode("put the bowl on the plate");
  b.tokens[1] = tok.Encode("plate the on bowl the put");  // the same bag of words
  for (const VlaPolicy* p : {&off, &on}) {
    const nn::Vec& params = p == &off ? p_off : p_on;
    VlaPolicy::Workspace w;
    p->Forward(params.data(), b, &w);
    const float diff = (w.emb.row(0) - w.emb.row(1)).cwiseAbs().maxCoeff();
    if (p == &off) {
      EXPECT_LT(diff, 1e-6f) << "a bag of words reads no order (to float rounding of the sum's order)";
    } else {
      EXPECT_GT(diff, 1e-4f) << "bigrams read the order";
    }
  }
  // By hand: mean of the words' rows plus mean of the pairs' rows.
  VlaPolicy::Workspace w;
  on.Forward(p_on.data(), b, &w);
  const int E = VisionLanguageEncoder::kEmbed;
  const float* words_table = p_on.data() + enc_off - (tok.vocab_size() * E + E * 2 * 32 + 2 * 32);
  const float* pairs_table = p_on.data() + enc_off;
  const auto pairs = tok.Bigrams(b.tokens[0]);
  for (int e = 0; e < E; ++e) {
    double x = 0, y = 0;
    for (int t : b.tokens[0]) x += words_table[t * E + e];
    for (int t : pairs) y += pairs_table[t * E + e];
    EXPECT_NEAR(w.emb(0, e), x / b.tokens[0].size() + y / pairs.size(), 1e-5) << e;
  }
  // Gradients of the bigram table (rows of the pairs used) against central differences.
  nn::Vec params = p_on;
  const auto [loss, grads] = CrossEntropyAndGradient(on, &params, b, rng, &w);
  std::vector<int> which;
  for (int t : pairs)
    for (int e = 0; e < E; e += 4) which.push_back(enc_off + t * E + e);
  EXPECT_LT(nn::testing::GradError(loss, params.data(), params.size(), grads.data(), 5e-3f, which), 3e-2);
  double used = 0;
  for (int i : which) used += std::abs(grads[i]);
  EXPECT_GT(used, 0.0);
}

TEST(VlaPolicy, OutputShapeAndParameterCount) {
  VlaPolicy policy;
  nn::Vec params;
  policy.Init(&params, 1);
  EXPECT_EQ(params.size(), policy.num_params());
  std::mt19937_64 rng(1);
  auto b = RandomBatch(policy, 3, rng);
  VlaPolicy::Workspace ws;
  policy.Forward(params.data(), b, &ws);
  EXPECT_EQ(ws.logits.rows(), 3);
  EXPECT_EQ(ws.logits.cols(), kTokens * kBins);
}

// (views, depth)
class VlaPolicyShapes : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(VlaPolicyShapes, EndToEndGradientMatchesCentralDifferences) {
  const auto [views, depth] = GetParam();
  VlaPolicy policy(VlaPolicy::Config{16, 16, views, depth});
  nn::Vec params;
  policy.Init(&params, 2);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> jitter(-0.05f, 0.05f);
  for (int i = 0; i < params.size(); ++i) params[i] += jitter(rng);  // break symmetries of the zero biases
  auto b = RandomBatch(policy, 2, rng);
  VlaPolicy::Workspace ws;
  const auto [loss, grads] = CrossEntropyAndGradient(policy, &params, b, rng, &ws);
  // Check a spread of parameters, from the first conv to the head.
  std::uniform_int_distribution<int> pick(0, params.size() - 1);
  std::vector<int> which;
  for (int k = 0; k < 60; ++k) which.push_back(k < 20 ? k * 7 : pick(rng));  // first conv, then anywhere
  // A step of 5e-3 keeps ReLU kinks out of most differences while float noise stays small.
  EXPECT_LT(nn::testing::GradError(loss, params.data(), params.size(), grads.data(), 5e-3f, which), 3e-2);
  if (depth == 2) {
    // The second hidden layer (linear 16 x 16, LayerNorm) is registered last.
    const int deep = 16 * 16 + 16 + 2 * 16;
    std::vector<int> last;
    for (int k = 0; k < deep; k += 5) last.push_back(params.size() - deep + k);
    EXPECT_LT(nn::testing::GradError(loss, params.data(), params.size(), grads.data(), 5e-3f, last), 3e-2);
  }
  if (views == 2) {
    // The second tower's first conv comes after the whole first tower.
    const int second = 16 * 3 * 25 + 16 + 32 * 16 * 9 + 32 + 32 * 32 * 9 + 32;
    std::vector<int> wrist;
    for (int k = 0; k < 30; ++k) wrist.push_back(second + k * 7);
    EXPECT_LT(nn::testing::GradError(loss, params.data(), params.size(), grads.data(), 5e-3f, wrist), 3e-2);
  }
  EXPECT_GT(grads.norm(), 0.0f);
}

INSTANTIATE_TEST_SUITE_P(TowersAndDepth, VlaPolicyShapes,
                         ::testing::Values(std::pair{1, 1}, std::pair{2, 1}, std::pair{1, 2}),
                         [](const auto& info) {
                           return "views" + std::to_string(info.param.first) + "_depth" + std::to_string(info.param.second);
                         });

TEST(VlaPolicy, TwoViewsKeepTheCamerasApart) {
  // With a tower per camera, changing the wrist camera moves only the wrist keypoints.
  VlaPolicy policy(VlaPolicy::Config{16, 16, 2});
  nn::Vec params;
  policy.Init(&params, 3);
  std::mt19937_64 rng(5);
  auto b = RandomBatch(policy, 1, rng);
  VlaPolicy::Workspace ws;
  policy.Forward(params.data(), b, &ws);
  const Mat before = ws.enc.kp;
  ASSERT_EQ(before.cols(), 128);
  b.images.rightCols(3 * 16 * 16).setRandom();
  policy.Forward(params.data(), b, &ws);
  EXPECT_EQ(ws.enc.kp.leftCols(64), before.leftCols(64));
  EXPECT_GT((ws.enc.kp.rightCols(64) - before.rightCols(64)).norm(), 1e-3f);
}

// A forward whose rows are as alone gives each row the logits of a batch-1 forward to the bit,
// for the default policy and for the shapes of every option (two views, depth 2, the phase
// input, bigrams), at the batch sizes a group brings.
TEST(VlaPolicy, RowsAsAloneCarryTheBitsOfABatchOneForward) {
  for (const VlaPolicy::Config& c :
       {VlaPolicy::Config{}, VlaPolicy::Config{64, 256}, VlaPolicy::Config{16, 16, 2, 2, 1, 1}}) {
    VlaPolicy policy(c);
    nn::Vec params;
    policy.Init(&params, 5);
    std::mt19937_64 rng(6);
    std::uniform_real_distribution<float> jitter(-0.05f, 0.05f);
    for (int i = 0; i < params.size(); ++i) params[i] += jitter(rng);  // non-zero biases everywhere
    for (int n : {2, 8}) {
      VlaPolicy::Batch b = RandomBatch(policy, n, rng);
      b.tokens[n - 1] = InstructionTokenizer::Benchmark().Encode("put the bowl on the plate");  // rows differ in words
      VlaPolicy::Workspace ws, one;
      policy.Forward(params.data(), b, &ws, VlaPolicy::Rows::kAsAlone);
      for (int r = 0; r < n; ++r) {
        VlaPolicy::Batch row;
        VlaPolicy::ResizeBatch(1, c.image, &row);
        row.images = b.images.row(r);
        row.proprio = b.proprio.row(r);
        row.tokens = {b.tokens[r]};
        policy.Forward(params.data(), row, &one);
        ASSERT_EQ(std::memcmp(ws.logits.row(r).data(), one.logits.data(), sizeof(float) * one.logits.size()), 0)
            << "hidden " << c.hidden << " views " << c.views << " batch " << n << " row " << r;
      }
    }
  }
}

TEST(VlaPolicy, DeterministicForAGivenSeed) {
  VlaPolicy policy;
  nn::Vec a, b;
  policy.Init(&a, 7);
  policy.Init(&b, 7);
  EXPECT_EQ(a, b);
  policy.Init(&b, 8);
  EXPECT_NE(a, b);
  std::mt19937_64 rng(4);
  auto batch = RandomBatch(policy, 1, rng);
  VlaPolicy::Workspace ws;
  policy.Forward(a.data(), batch, &ws);
  std::mt19937_64 r1(11), r2(11);
  EXPECT_EQ(policy.head().Sample(ws.logits, 1.6f, r1), policy.head().Sample(ws.logits, 1.6f, r2));
}

TEST(VlaPolicy, ChunkLogProbIsTheSumOverItsTokens) {
  VlaPolicy policy;
  nn::Vec p;
  policy.Init(&p, 5);
  std::mt19937_64 rng(6);
  auto batch = RandomBatch(policy, 1, rng);
  VlaPolicy::Workspace ws;
  policy.Forward(p.data(), batch, &ws);
  const auto tokens = policy.head().Sample(ws.logits, 1.6f, rng);
  const Mat lp = policy.head().LogProb(ws.logits, tokens, 1.6f);
  EXPECT_EQ(lp.cols(), kTokens);
  EXPECT_LT(lp.sum(), 0.0f);
  EXPECT_GT(lp.sum(), kTokens * -std::log(1e6f));
}

TEST(VlaPolicy, ArchitectureTextRoundTripsAndRejectsOthers) {
  VlaPolicy policy(VlaPolicy::Config{64, 96});
  const auto c = VlaPolicy::ConfigFromArchitecture(policy.architecture());
  EXPECT_EQ(c.image, 64);
  EXPECT_EQ(c.hidden, 96);
  EXPECT_THROW(VlaPolicy::ConfigFromArchitecture("evolve.critic/v1 image=64"), std::invalid_argument);
  EXPECT_NE(VlaPolicy(VlaPolicy::Config{64, 128}).architecture(), policy.architecture());
  // One view writes the v1 text (no views field), so earlier checkpoints still load.
  EXPECT_EQ(policy.architecture().find("views"), std::string::npos);
  const VlaPolicy two(VlaPolicy::Config{64, 96, 2, 1});
  EXPECT_EQ(VlaPolicy::ConfigFromArchitecture(two.architecture()).views, 2);
  EXPECT_NE(two.architecture(), policy.architecture());
  EXPECT_THROW(VlaPolicy(VlaPolicy::Config{64, 96, 3}), std::invalid_argument);
  // Depth 1 writes no depth field and keeps the v1 parameter count; deeper heads name it.
  // A text without the field reads as depth 1, whatever Config's default is.
  const VlaPolicy v1(VlaPolicy::Config{64, 96, 1, 1});
  EXPECT_EQ(v1.architecture().find("depth"), std::string::npos);
  EXPECT_EQ(VlaPolicy::ConfigFromArchitecture(v1.architecture()).depth, 1);
  const VlaPolicy deep(VlaPolicy::Config{64, 96, 1, 3});
  EXPECT_EQ(VlaPolicy::ConfigFromArchitecture(deep.architecture()).depth, 3);
  EXPECT_EQ(deep.num_params(), v1.num_params() + 2 * (96 * 96 + 96 + 2 * 96));
  EXPECT_THROW(VlaPolicy(VlaPolicy::Config{64, 96, 1, 0}), std::invalid_argument);
}

TEST(Sft, FitsASmallSyntheticDataset) {
  // Two "tasks" whose images differ in colour; the expert's action depends on the task.
  const std::string path = (std::filesystem::temp_directory_path() / ("sft_syn_" + std::to_string(getpid()) + ".hdf5")).string();
  std::string error;
  {
    auto w = DemoWriter::Create(path, "{}", "{}", &error);
    ASSERT_NE(w, nullptr) << error;
    for (int task = 0; task < 2; ++task) {
      Demo d;
      d.task_index = task;
      d.task_name = "t" + std::to_string(task);
      d.instruction = task ? "turn on the stove" : "open the bottom drawer of the cabinet";
      d.image_size = 16;
      const int n = 12;
      for (int t = 0; t < n; ++t) {
        for (int i = 0; i < 7; ++i) d.actions.push_back(task ? 0.8 : -0.6 + 0.1 * i);
        for (int i = 0; i < 16 * 16 * 3; ++i) {
          d.agentview.push_back(task ? 200 : 30);
          d.eye_in_hand.push_back(static_cast<uint8_t>(i % 251));
        }
        for (int i = 0; i < 3; ++i) {
          d.ee_pos.push_back(0.01 * t);
          d.ee_ori.push_back(0);
        }
        d.gripper.insert(d.gripper.end(), {0.04, 0.04});
        d.rewards.push_back(0);
        d.dones.push_back(0);
      }
      w->Write(d);
    }
    ASSERT_TRUE(w->Close(&error)) << error;
  }
  SftDataset data;
  data.Load({path}, 0, 16);
  std::filesystem::remove(path);
  EXPECT_EQ(data.num_demos(), 2);
  EXPECT_EQ(data.frames().size(), 24u);
  VlaPolicy policy(VlaPolicy::Config{16, 32});
  nn::Vec params;
  policy.Init(&params, 1);
  SftOptions o;
  o.steps = 150;
  o.batch = 8;
  o.lr = 3e-3f;
  o.max_shift = 1;
  o.smooth_bins = 0;  // one-hot targets and the last iterate: the loss can fall near 0
  o.ema = 0;
  float first = -1;
  const float last = SftTrainer(policy, data, o).Train(&params, [&](int step, float loss) {
    if (step == 0) first = loss;
  });
  EXPECT_GT(first, 5.0f) << "starts near ln(256)";
  EXPECT_LT(last, 0.5f);

  // With smoothed targets and a moving average of the weights it still fits: the averaged
  // policy picks the demonstrated bins (to within the smoothing) on the training frames.
  o.smooth_bins = 1.5f;
  o.ema = 0.95f;
  policy.Init(&params, 1);
  SftTrainer(policy, data, o).Train(&params, nullptr);
  int near = 0, total = 0;
  for (const auto& f : data.frames()) {
    PolicyObservation obs;
    obs.agentview = f.agentview.data();
    obs.eye_in_hand = f.eye_in_hand.data();
    obs.image_size = 16;
    obs.proprio = f.proprio;
    obs.tokens = data.instruction_tokens()[f.tokens_index];
    VlaPolicy::Batch b;
    VlaPolicy::ResizeBatch(1, 16, &b);
    policy.AddToBatch(obs, &b, 0);
    VlaPolicy::Workspace ws;
    policy.Forward(params.data(), b, &ws);
    const auto pick = policy.head().Argmax(ws.logits);
    for (int j = 0; j < kTokens; ++j, ++total) near += std::abs(pick[j] - f.target[j]) <= 3;
  }
  EXPECT_GT(near, 0.9 * total);
  o.ema = 1.0f;
  EXPECT_THROW(SftTrainer(policy, data, o).Train(&params, nullptr), std::invalid_argument);
}

// SFT targets are the expert's commands where a demonstration records them (auto, expert),
// or the executed actions; asking for expert labels of a demonstration without them fails.
TEST(SftDataset, LabelsAreTheExpertsCommandsOrTheExecutedActions) {
  std::vector<Demo> demos;
  for (bool with_commands : {true, false}) {
    Demo d = testing::BlankDemo("goal_x", "turn on the stove", 16);
    d.task_index = with_commands ? 0 : 1;
    d.actions.assign(7, 0.5);
    if (with_commands) d.expert_actions.assign(7, -0.5);
    demos.push_back(d);
  }
  const std::string path = testing::WriteTempDemos("labels", demos);
  SftDataset autod, executed, expert;
  autod.Load({path}, 0, 16);
  executed.Load({path}, 0, 16, "", ActionLabels::kExecuted);
  EXPECT_THROW(expert.Load({path}, 0, 16, "", ActionLabels::kExpert), std::runtime_error);
  std::filesystem::remove(path);
  ASSERT_EQ(autod.frames().size(), 2u);
  EXPECT_EQ(autod.num_expert_labelled(), 1);
  EXPECT_EQ(executed.num_expert_labelled(), 0);
  EXPECT_EQ(autod.frames()[0].target[0], ActionToBin(-0.5));
  EXPECT_EQ(autod.frames()[1].target[0], ActionToBin(0.5)) << "no commands recorded: the executed action";
  EXPECT_EQ(executed.frames()[0].target[0], ActionToBin(0.5));
  EXPECT_EQ(ParseActionLabels("expert"), ActionLabels::kExpert);
  EXPECT_THROW(ParseActionLabels("clean"), std::invalid_argument);
}

}  // namespace
}  // namespace evolve

namespace evolve {
namespace {

// The defaults of evolve sft come from the data (issue 19): the anchors are the settings the
// README's SFT tables were made with.
TEST(SftSchedule, TheMeasuredSettingsAtTheAnchorsAndLogLinearBetween) {
  // 1 demonstration per task: object 46 frames per task, long 98.
  for (double f : {46.0, 98.0, 150.0}) {
    EXPECT_EQ(ChooseSftSchedule(f).steps, 2000) << f;
    EXPECT_EQ(ChooseSftSchedule(f).hidden, 128) << f;
  }
  // 50 per task: object 2300, spatial 2446, goal 2458, long 4893, all at hidden 256; less
  // than 1,500 frames per task (10 demonstrations) at 128.
  for (double f : {1500.0, 2300.0, 2446.0, 2458.0, 4893.0}) {
    EXPECT_EQ(ChooseSftSchedule(f).steps, 6000) << f;
    EXPECT_EQ(ChooseSftSchedule(f).hidden, 256) << f;
  }
  for (double f : {490.0, 1499.0}) EXPECT_EQ(ChooseSftSchedule(f).hidden, 128) << f;
  // Between: log-linear, rounded to 100, rising with the data.
  EXPECT_EQ(ChooseSftSchedule(std::sqrt(150.0 * 1500.0)).steps, 4000);
  int last = 0;
  for (double f = 100; f < 2000; f *= 1.1) {
    EXPECT_GE(ChooseSftSchedule(f).steps, last) << f;
    last = ChooseSftSchedule(f).steps;
    EXPECT_EQ(last % 100, 0) << f;
  }
  EXPECT_NE(ChooseSftSchedule(98).Describe(98).find("98 frames per task: 2000 steps, hidden 128"), std::string::npos);
  EXPECT_THROW(ChooseSftSchedule(0), std::invalid_argument);
  EXPECT_THROW(ChooseSftSchedule(-3), std::invalid_argument);
}

}  // namespace
}  // namespace evolve

namespace evolve {
namespace {

// The phase input (issue 19): grasp cycles counted from the executed gripper commands, with
// hysteresis; the 9th proprioception value; a head that reads it only when asked.
TEST(GraspCycleCounter, CountsClosedThenOpenWithHysteresis) {
  GraspCycleCounter c;
  for (double g : {-1.0, -1.0, 0.3, -0.9}) c.Add(g);  // never closed past +0.5
  EXPECT_EQ(c.cycles(), 0);
  for (double g : {1.0, 1.0, 0.0, 0.9, -0.2}) c.Add(g);  // closed, wavering, not yet open
  EXPECT_EQ(c.cycles(), 0);
  c.Add(-1.0);
  EXPECT_EQ(c.cycles(), 1);
  c.Add(-1.0);
  EXPECT_EQ(c.cycles(), 1) << "staying open is one cycle";
  for (double g : {1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0}) c.Add(g);
  EXPECT_EQ(c.cycles(), 5);
  const double zero[3] = {0, 0, 0};
  EXPECT_FLOAT_EQ(PolicyProprio(zero, zero, zero, 2)[8], 0.5f);
  EXPECT_FLOAT_EQ(PolicyProprio(zero, zero, zero, 9)[8], 1.0f) << "clipped at 4 cycles";
  EXPECT_FLOAT_EQ(PolicyProprio(zero, zero, zero)[8], 0.0f);
}

TEST(VlaPolicy, ThePhaseInputIsReadOnlyWhenAskedAndNamedInTheArchitecture) {
  VlaPolicy::Config c{32, 16, 1, 1, 0};
  const VlaPolicy off(c);
  c.phase = 1;
  const VlaPolicy on(c);
  EXPECT_EQ(on.num_params(), off.num_params() + 16) << "one more input to fc1";
  EXPECT_EQ(off.architecture().find("phase"), std::string::npos) << "earlier checkpoints' text, unchanged";
  EXPECT_EQ(VlaPolicy::ConfigFromArchitecture(on.architecture()).phase, 1);
  EXPECT_EQ(VlaPolicy::ConfigFromArchitecture(off.architecture()).phase, 0);
  c.phase = 2;
  EXPECT_THROW(VlaPolicy{c}, std::invalid_argument);
  std::mt19937_64 rng(3);
  for (const VlaPolicy* p : {&off, &on}) {
    nn::Vec params;
    p->Init(&params, 4);
    auto b = RandomBatch(*p, 2, rng);
    VlaPolicy::Workspace w0, w1;
    p->Forward(params.data(), b, &w0);
    b.proprio.col(8).array() += 0.75f;
    p->Forward(params.data(), b, &w1);
    if (p == &off) {
      EXPECT_EQ((w0.logits - w1.logits).cwiseAbs().maxCoeff(), 0.0f) << "phase 0 ignores the 9th value";
    } else {
      EXPECT_GT((w0.logits - w1.logits).cwiseAbs().maxCoeff(), 1e-6f) << "phase 1 reads it";
    }
  }
}

TEST(SftDataset, EachFrameCarriesTheGraspCyclesOfTheActionsBeforeIt) {
  Demo d = testing::BlankDemo("long_x", "put both moka pots on the stove", 16, 6);
  const double grip[6] = {-1, 1, 1, -1, 1, -1};  // closes at 1, opens at 3, closes at 4, opens at 5
  for (int t = 0; t < 6; ++t) d.actions[t * 7 + 6] = grip[t];
  const std::string path = testing::WriteTempDemos("cycles", {d});
  SftDataset data;
  data.Load({path}, 0, 16);
  std::filesystem::remove(path);
  ASSERT_EQ(data.frames().size(), 6u);
  const float want[6] = {0, 0, 0, 0, 0.25f, 0.25f};  // frame t sees actions 0..t-1
  for (int t = 0; t < 6; ++t) EXPECT_FLOAT_EQ(data.frames()[t].proprio[8], want[t]) << t;
}

}  // namespace
}  // namespace evolve
