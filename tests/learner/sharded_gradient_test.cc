#include "learner/nn/sharded_gradient.h"

#include <gtest/gtest.h>

#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

namespace evolve::nn {
namespace {

// Every sample i of the batch contributes the gradient (i, 2i, 3i) and the loss i + 1.
float SampleShard(int lo, int n, float* grad) {
  float loss = 0;
  for (int i = lo; i < lo + n; ++i) {
    for (int k = 0; k < 3; ++k) grad[k] += static_cast<float>((k + 1) * i);
    loss += static_cast<float>(i + 1);
  }
  return n ? loss / n : 0.0f;
}

TEST(ShardedGradient, ShardsCoverTheBatchOnceInContiguousRanges) {
  ShardedGradient g(3, 1);
  std::mutex m;
  std::set<int> seen;
  std::set<std::thread::id> threads;
  g.Compute(10, [&](int t, int lo, int n, float*) {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_EQ(lo, 10 * t / 3);
    EXPECT_EQ(n, 10 * (t + 1) / 3 - 10 * t / 3);
    for (int i = lo; i < lo + n; ++i) EXPECT_TRUE(seen.insert(i).second) << "sample " << i << " twice";
    threads.insert(std::this_thread::get_id());
    return 0.0f;
  });
  EXPECT_EQ(seen.size(), 10u);
  EXPECT_EQ(threads.size(), 3u);  // one thread per shard, the caller's among them
  EXPECT_TRUE(threads.count(std::this_thread::get_id()));
}

TEST(ShardedGradient, SumsTheShardsAndWeightsTheirLossesByTheirShare) {
  for (int threads : {1, 2, 3, 7}) {
    ShardedGradient g(threads, 3);
    const float loss = g.Compute(7, [](int, int lo, int n, float* grad) { return SampleShard(lo, n, grad); });
    // Samples 0..6: sum of i is 21; the mean loss over the batch is (1 + ... + 7) / 7 = 4.
    EXPECT_EQ((*g.total())(0), 21.0f) << threads << " threads";
    EXPECT_EQ((*g.total())(1), 42.0f);
    EXPECT_EQ((*g.total())(2), 63.0f);
    EXPECT_NEAR(loss, 4.0f, 1e-6f) << threads << " threads";
  }
}

TEST(ShardedGradient, EachComputeStartsFromZeroedBuffers) {
  ShardedGradient g(2, 3);
  for (int round = 0; round < 3; ++round) {
    g.Compute(4, [](int, int lo, int n, float* grad) { return SampleShard(lo, n, grad); });
    EXPECT_EQ((*g.total())(0), 6.0f) << "round " << round;  // 0 + 1 + 2 + 3, not accumulated
  }
}

TEST(ShardedGradient, AShardsErrorIsRethrownAfterEveryThreadJoined) {
  ShardedGradient g(2, 1);
  EXPECT_THROW(g.Compute(4,
                         [](int t, int, int, float*) -> float {
                           if (t == 1) throw std::runtime_error("shard 1 failed");
                           return 0.0f;
                         }),
               std::runtime_error);
  EXPECT_THROW(g.Compute(0, [](int, int, int, float*) { return 0.0f; }), std::invalid_argument);
  EXPECT_THROW(ShardedGradient(1, -1), std::invalid_argument);
}

}  // namespace
}  // namespace evolve::nn
