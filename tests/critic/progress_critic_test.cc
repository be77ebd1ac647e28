// The progress critic: its label recovers progress through the estimator, end-to-end
// gradients, a checkpoint round trip, and a small run that learns progress from images.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "tests/learner/grad_check.h"

#include "actor/sim/demo_dataset.h"
#include "critic/critic_trainer.h"
#include "critic/progress_estimator.h"
#include "learner/instruction_tokenizer.h"
#include "learner/nn/checkpoint.h"
#include "tests/actor/sim/demo_fixture.h"

namespace evolve {
namespace {

using nn::Mat;

TEST(ProgressLabel, ForwardReversedEqualAndClipped) {
  EXPECT_DOUBLE_EQ(ProgressLabel(0.0, 0.5), 50.0);
  EXPECT_DOUBLE_EQ(ProgressLabel(0.5, 0.75), 50.0);
  EXPECT_DOUBLE_EQ(ProgressLabel(0.5, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(ProgressLabel(0.5, 0.25), -50.0);
  EXPECT_DOUBLE_EQ(ProgressLabel(0.9, 0.0), -100.0);  // clipped
  EXPECT_DOUBLE_EQ(ProgressLabel(1.0, 0.5), -100.0);
}

TEST(ProgressLabel, AccumulatedThroughTheEstimatorRecoversTimeProgress) {
  const int T = 300;
  ProgressEstimator e(ProgressOptions::FromName("interval"));
  RunProgressEstimator(&e, 256, [&](int i, int j) { return ProgressLabel(i / double(T), j / double(T)); });
  EXPECT_NEAR(e.progress(), 256.0 / T, 1e-9);
}

ProgressCritic::Batch RandomBatch(const ProgressCritic& c, int n, std::mt19937_64& rng) {
  ProgressCritic::Batch b;
  ProgressCritic::ResizeBatch(n, c.config().image, &b);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (int i = 0; i < b.a.size(); ++i) {
    b.a.data()[i] = u(rng);
    b.b.data()[i] = u(rng);
  }
  for (auto& t : b.tokens) t = InstructionTokenizer::Benchmark().Encode("put the bowl on the plate");
  return b;
}

TEST(ProgressCritic, OutputIsBoundedAndGradientsMatchCentralDifferences) {
  ProgressCritic critic(ProgressCritic::Config{16, 16});
  nn::Vec p;
  critic.Init(&p, 1);
  p += nn::Vec::Random(p.size()) * 0.05f;
  std::mt19937_64 rng(2);
  auto b = RandomBatch(critic, 3, rng);
  ProgressCritic::Workspace ws;
  Mat target(3, 1);
  target << 30, -20, 70;
  auto loss = [&] {
    critic.Forward(p.data(), b, &ws);
    return ((ws.value - target) / 100.0f).squaredNorm();
  };
  loss();
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(ws.value(i, 0)), 100.0f);
  const Mat dvalue = (ws.value - target) * (2.0f / 10000.0f);
  nn::Vec g = nn::Vec::Zero(p.size());
  critic.Backward(p.data(), b, &ws, dvalue, g.data());
  std::uniform_int_distribution<int> pick(0, p.size() - 1);
  std::vector<int> which;
  for (int k = 0; k < 60; ++k) which.push_back(k < 20 ? k * 11 : pick(rng));  // first conv, then anywhere
  EXPECT_LT(nn::testing::GradError(loss, p.data(), p.size(), g.data(), 1e-2f, which), 3e-2);
}

TEST(ProgressCritic, CheckpointRoundTripAndArchitecture) {
  ProgressCritic critic;
  nn::Vec p;
  critic.Init(&p, 3);
  const std::string path = (std::filesystem::temp_directory_path() / ("critic_" + std::to_string(getpid()))).string();
  std::string error;
  ASSERT_TRUE(nn::SaveCheckpoint(path, {critic.architecture(), p, {}, "{}"}, &error)) << error;
  nn::Checkpoint back;
  ASSERT_TRUE(nn::LoadCheckpoint(path, critic.architecture(), &back, &error)) << error;
  std::filesystem::remove(path);
  EXPECT_EQ(back.params, p);
  const auto c = ProgressCritic::ConfigFromArchitecture(critic.architecture());
  EXPECT_EQ(c.image, 64);
  EXPECT_THROW(ProgressCritic::ConfigFromArchitecture("evolve.vla_policy/v1 image=64"), std::invalid_argument);
}

// The options of the small runs that converge on 16 x 16 frames.
CriticTrainOptions SmallRun(int steps) {
  CriticTrainOptions o;
  o.steps = steps;
  o.batch = 16;
  o.lr = 3e-3f;
  o.max_shift = 0;
  return o;
}

// 16 x 16 frames: the agentview shows a bar `width` pixels wide, the wrist camera one grey.
void BarFrame(int width, uint8_t wrist, std::vector<uint8_t>* av, std::vector<uint8_t>* eh) {
  av->assign(16 * 16 * 3, 20);
  eh->assign(16 * 16 * 3, wrist);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) (*av)[(y * 16 + x) * 3 + c] = 230;
}

// Demonstrations whose bar grows with time; the k-th has instructions[k % size] and a
// wrist camera of a steady grey 60 + 60 (k % size).
SftDataset BarDemos(const std::vector<std::string>& instructions) {
  const std::string path = (std::filesystem::temp_directory_path() / ("critic_bar_" + std::to_string(getpid()) + ".hdf5")).string();
  std::string error;
  auto w = DemoWriter::Create(path, "{}", "{}", &error);
  EXPECT_NE(w, nullptr) << error;
  for (int k = 0; k < 4 * static_cast<int>(instructions.size()); ++k) {
    const int which = k % static_cast<int>(instructions.size());
    Demo d;
    d.task_name = "goal_" + std::to_string(which) + "_x";
    d.task_index = which;
    d.instruction = instructions[which];
    d.image_size = 16;
    const int n = 10 + 2 * k;
    for (int t = 0; t < n; ++t) {
      std::vector<uint8_t> av, eh;
      BarFrame(1 + 14 * t / (n - 1), static_cast<uint8_t>(60 + 60 * which), &av, &eh);
      d.agentview.insert(d.agentview.end(), av.begin(), av.end());
      d.eye_in_hand.insert(d.eye_in_hand.end(), eh.begin(), eh.end());
      d.actions.insert(d.actions.end(), 7, 0.0);
      d.ee_pos.insert(d.ee_pos.end(), 3, 0.0);
      d.ee_ori.insert(d.ee_ori.end(), 3, 0.0);
      d.gripper.insert(d.gripper.end(), 2, 0.0);
      d.rewards.push_back(0);
      d.dones.push_back(0);
    }
    w->Write(d);
  }
  EXPECT_TRUE(w->Close(&error));
  SftDataset data;
  data.Load({path}, 0, 16);
  std::filesystem::remove(path);
  return data;
}

// The critic's value for the pair (a, b) under `instruction`.
float PairValue(const ProgressCritic& critic, const nn::Vec& p, const std::vector<uint8_t>& a_av,
                const std::vector<uint8_t>& a_eh, const std::vector<uint8_t>& b_av, const std::vector<uint8_t>& b_eh,
                const std::string& instruction) {
  ProgressCritic::Batch batch;
  ProgressCritic::ResizeBatch(1, 16, &batch);
  critic.SetFrame(a_av.data(), a_eh.data(), 16, &batch, 0, 0);
  critic.SetFrame(b_av.data(), b_eh.data(), 16, &batch, 0, 1);
  batch.tokens[0] = InstructionTokenizer::Benchmark().Encode(instruction);
  ProgressCritic::Workspace ws;
  critic.Forward(p.data(), batch, &ws);
  return ws.value(0, 0);
}

TEST(CriticTrainer, LearnsProgressFromImagesThatChangeWithTime) {
  // Synthetic demonstrations: a bright bar grows across the agentview image as the task
  // proceeds; the critic must learn the label from the two frames.
  const SftDataset data = BarDemos({"turn on the stove"});
  ASSERT_EQ(data.demos().size(), 4u);
  ProgressCritic critic(ProgressCritic::Config{16, 32});
  nn::Vec p;
  critic.Init(&p, 4);
  CriticTrainOptions o = SmallRun(400);
  float first = -1;
  const float last = CriticTrainer(critic, data, o).Train(&p, [&](int step, float loss) {
    if (step < 10) first = std::max(first, loss);
  });
  EXPECT_LT(last, 0.25f * first) << "first " << first << " last " << last;
  EXPECT_LT(last, 0.03f);
}

TEST(CriticTrainer, FailureRolloutsTeachThatLookingFinishedIsNotProgress) {
  // Failures whose bar grows like a demonstration's but whose wrist camera is bright (the
  // object fell out of the hand), labelled with no progress at all: without them the
  // critic reads the bar and calls the pair done; with them it learns the wrist camera.
  const SftDataset data = BarDemos({"turn on the stove"});
  std::vector<LabelledRollout> failures;
  for (int k = 0; k < 4; ++k) {
    LabelledRollout r;
    r.instruction = "turn on the stove";
    r.kind = "drop";
    r.image = 16;
    const int n = 12 + k;
    for (int t = 0; t < n; ++t) {
      std::vector<uint8_t> av, eh;
      BarFrame(1 + 14 * t / (n - 1), t == 0 ? 60 : 250, &av, &eh);
      r.agentview.push_back(av);
      r.eye_in_hand.push_back(eh);
      r.progress.push_back(0);
    }
    failures.push_back(r);
  }
  ProgressCritic critic(ProgressCritic::Config{16, 32});
  CriticTrainOptions o = SmallRun(500);
  o.failure_fraction = 0.5;
  std::vector<uint8_t> a_av, a_eh, good_av, good_eh, fake_av, fake_eh;
  BarFrame(1, 60, &a_av, &a_eh);
  BarFrame(15, 60, &good_av, &good_eh);
  BarFrame(15, 250, &fake_av, &fake_eh);
  nn::Vec with, without;
  critic.Init(&with, 5);
  critic.Init(&without, 5);
  CriticTrainer(critic, data, o, &failures).Train(&with, nullptr);
  CriticTrainer(critic, data, o).Train(&without, nullptr);
  const float fooled = PairValue(critic, without, a_av, a_eh, fake_av, fake_eh, "turn on the stove");
  const float fake = PairValue(critic, with, a_av, a_eh, fake_av, fake_eh, "turn on the stove");
  const float good = PairValue(critic, with, a_av, a_eh, good_av, good_eh, "turn on the stove");
  EXPECT_GT(fooled, 70) << "without failures the look of the bar decides";
  EXPECT_LT(std::abs(fake), 20) << "with failures a bright wrist camera means no progress";
  EXPECT_GT(good, 80) << "and a real finish still counts";
}

TEST(CriticTrainer, MismatchedInstructionsTeachNoProgress) {
  // Two tasks told apart by their wrist camera: a stove task's frames under the drawer
  // task's instruction are no progress on the drawer.
  const SftDataset data = BarDemos({"turn on the stove", "open the top drawer of the cabinet"});
  ProgressCritic critic(ProgressCritic::Config{16, 32});
  CriticTrainOptions o = SmallRun(500);
  o.mismatch_fraction = 0.3;
  nn::Vec p;
  critic.Init(&p, 1);
  CriticTrainer(critic, data, o).Train(&p, nullptr);
  std::vector<uint8_t> a_av, a_eh, b_av, b_eh;
  BarFrame(1, 60, &a_av, &a_eh);
  BarFrame(15, 60, &b_av, &b_eh);
  EXPECT_GT(PairValue(critic, p, a_av, a_eh, b_av, b_eh, "turn on the stove"), 70);
  EXPECT_LT(std::abs(PairValue(critic, p, a_av, a_eh, b_av, b_eh, "open the top drawer of the cabinet")), 25);
  // One instruction only: nothing to mismatch with, which is a caller error.
  EXPECT_THROW(CriticTrainer(critic, BarDemos({"turn on the stove"}), o), std::invalid_argument);
}

TEST(CriticTrainer, WithoutNewSourcesDrawsThePairsItDrewBefore) {
  const SftDataset data = BarDemos({"turn on the stove"});
  ProgressCritic critic(ProgressCritic::Config{16, 32});
  CriticTrainOptions o;
  o.steps = 20;
  o.batch = 8;
  const std::vector<LabelledRollout> none;
  nn::Vec a, b;
  critic.Init(&a, 2);
  critic.Init(&b, 2);
  CriticTrainer(critic, data, o).Train(&a, nullptr);
  CriticTrainer(critic, data, o, &none).Train(&b, nullptr);
  EXPECT_EQ(a, b) << "an empty failure set is no failure set";
}

TEST(CriticTrainer, BadFailureRolloutsAndFractionsThrowWithTheValues) {
  const SftDataset data = BarDemos({"turn on the stove"});
  ProgressCritic critic(ProgressCritic::Config{16, 32});
  std::vector<LabelledRollout> wrong_size(1);
  wrong_size[0].image = 32;
  wrong_size[0].progress = {0, 0};
  wrong_size[0].agentview.resize(2);
  wrong_size[0].eye_in_hand.resize(2);
  try {
    CriticTrainer(critic, data, {}, &wrong_size);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("image 32"), std::string::npos) << e.what();
  }
  CriticTrainOptions o;
  o.failure_fraction = 1.5;
  EXPECT_THROW(CriticTrainer(critic, data, o), std::invalid_argument);
  o.failure_fraction = 0.6;
  o.mismatch_fraction = 0.5;
  EXPECT_THROW(CriticTrainer(critic, data, o), std::invalid_argument);
}

TEST(SftDataset, ExcludeSuiteKeepsItsDemonstrationsOut) {
  const std::string path = (std::filesystem::temp_directory_path() / ("excl_" + std::to_string(getpid()) + ".hdf5")).string();
  std::string error;
  auto w = DemoWriter::Create(path, "{}", "{}", &error);
  for (const char* name : {"goal_1_x", "long_2_y"}) {
    w->Write(testing::BlankDemo(name, "turn on the stove", 16));
  }
  ASSERT_TRUE(w->Close(&error));
  SftDataset a, b;
  a.Load({path}, 0, 16);
  b.Load({path}, 0, 16, "long");
  std::filesystem::remove(path);
  EXPECT_EQ(a.num_demos(), 2);
  EXPECT_EQ(b.num_demos(), 1);
}

}  // namespace
}  // namespace evolve
