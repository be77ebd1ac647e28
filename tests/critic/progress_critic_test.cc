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

TEST(CriticTrainer, LearnsProgressFromImagesThatChangeWithTime) {
  // Synthetic demonstrations: a bright bar grows across the agentview image as the task
  // proceeds; the critic must learn the label from the two frames.
  const std::string path = (std::filesystem::temp_directory_path() / ("critic_syn_" + std::to_string(getpid()) + ".hdf5")).string();
  std::string error;
  {
    auto w = DemoWriter::Create(path, "{}", "{}", &error);
    ASSERT_NE(w, nullptr) << error;
    for (int k = 0; k < 4; ++k) {
      Demo d;
      d.task_name = "goal_7_x";
      d.instruction = "turn on the stove";
      d.image_size = 16;
      const int n = 10 + 2 * k;
      for (int t = 0; t < n; ++t) {
        const int width = 1 + 14 * t / (n - 1);
        for (int y = 0; y < 16; ++y)
          for (int x = 0; x < 16; ++x)
            for (int c = 0; c < 3; ++c) {
              d.agentview.push_back(x < width ? 230 : 20);
              d.eye_in_hand.push_back(60);
            }
        d.actions.insert(d.actions.end(), 7, 0.0);
        d.ee_pos.insert(d.ee_pos.end(), 3, 0.0);
        d.ee_ori.insert(d.ee_ori.end(), 3, 0.0);
        d.gripper.insert(d.gripper.end(), 2, 0.0);
        d.rewards.push_back(0);
        d.dones.push_back(0);
      }
      w->Write(d);
    }
    ASSERT_TRUE(w->Close(&error));
  }
  SftDataset data;
  data.Load({path}, 0, 16);
  std::filesystem::remove(path);
  ASSERT_EQ(data.demos().size(), 4u);
  ProgressCritic critic(ProgressCritic::Config{16, 32});
  nn::Vec p;
  critic.Init(&p, 4);
  CriticTrainOptions o;
  o.steps = 400;
  o.batch = 16;
  o.lr = 3e-3f;
  o.max_shift = 0;
  float first = -1;
  const float last = CriticTrainer(critic, data, o).Train(&p, [&](int step, float loss) {
    if (step < 10) first = std::max(first, loss);
  });
  EXPECT_LT(last, 0.25f * first) << "first " << first << " last " << last;
  EXPECT_LT(last, 0.03f);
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
