// ParallelChunks and the element-wise passes that go through it (Adam's update, the sum of
// shard gradients): every element once, pieces aligned, and the same bits as the whole-vector
// expressions they replaced, for any thread count.
#include "learner/nn/parallel_chunks.h"

#include <gtest/gtest.h>

#include <cstring>
#include <mutex>
#include <random>
#include <stdexcept>
#include <vector>

#include "learner/nn/adam.h"
#include "learner/nn/sharded_gradient.h"

namespace evolve::nn {
namespace {

bool SameBits(const Vec& a, const Vec& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

Vec Random(int n, uint32_t seed, float scale) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> d(0.0f, scale);
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = d(rng);
  return v;
}

TEST(ParallelChunks, CoversEveryElementOnceInAlignedPieces) {
  for (int64_t size : {0, 1, 15, 16, 17, 16384, 16385, 100003}) {
    for (int threads : {1, 2, 3, 8, 64}) {
      std::vector<int> seen(size, 0);
      std::mutex mu;
      ParallelChunks(size, threads, [&](int64_t lo, int64_t n) {
        EXPECT_EQ(lo % kChunkAlign, 0) << "size " << size << ", threads " << threads;
        EXPECT_GT(n, 0);
        EXPECT_LE(n, kChunkFloats);
        std::lock_guard<std::mutex> lock(mu);
        for (int64_t i = lo; i < lo + n; ++i) ++seen[i];
      });
      for (int64_t i = 0; i < size; ++i) ASSERT_EQ(seen[i], 1) << "element " << i << ", size " << size << ", threads " << threads;
    }
  }
}

TEST(ParallelChunks, RethrowsWhatAPieceThrowsAfterEveryThreadHasJoined) {
  EXPECT_THROW(ParallelChunks(100000, 3,
                              [](int64_t lo, int64_t) {
                                if (lo > 50000) throw std::runtime_error("piece failed");
                              }),
               std::runtime_error);
  Vec v(10);
  EXPECT_NO_THROW(CheckVecAligned(v.data(), "v"));
  EXPECT_THROW(CheckVecAligned(v.data() + 1, "v"), std::logic_error);
}

// The update Adam::Step made before it was chunked, whole vectors one after another.
float WholeVectorAdamStep(const Adam::Options& o, Vec* m, Vec* v, int64_t t, Vec* params, Vec* grads) {
  const float norm = grads->norm();
  if (o.clip_norm > 0 && norm > o.clip_norm) *grads *= o.clip_norm / norm;
  *m = o.beta1 * *m + (1 - o.beta1) * *grads;
  *v = o.beta2 * *v + (1 - o.beta2) * grads->cwiseProduct(*grads);
  const float c1 = 1 - std::pow(o.beta1, static_cast<float>(t));
  const float c2 = 1 - std::pow(o.beta2, static_cast<float>(t));
  float lr = o.lr;
  if (t < o.warmup_steps) lr *= static_cast<float>(t) / static_cast<float>(o.warmup_steps);
  params->array() -= lr * (m->array() / c1) / ((v->array() / c2).sqrt() + o.eps);
  return norm;
}

TEST(Adam, ChunkedOnAnyThreadCountGivesTheBitsOfTheWholeVectorUpdate) {
  const int n = 100003;  // several pieces, and a tail that is not a multiple of a packet
  const Adam::Options options{.lr = 3e-4f, .clip_norm = 1.0f, .warmup_steps = 3};
  for (int threads : {1, 2, 3}) {
    Adam adam(n, options);
    Vec m = Vec::Zero(n), v = Vec::Zero(n), ref = Random(n, 1, 0.1f), p = ref;
    for (int step = 1; step <= 5; ++step) {
      // Steps 1-3 are clipped (norm about 300), 4-5 not (norm about 0.3).
      Vec g = Random(n, 10 + step, step <= 3 ? 1.0f : 1e-3f), h = g;
      const float norm = adam.Step(&p, &g, threads);
      const float ref_norm = WholeVectorAdamStep(options, &m, &v, step, &ref, &h);
      EXPECT_EQ(norm, ref_norm);
      ASSERT_TRUE(SameBits(g, h)) << "clipped gradients differ, threads " << threads << ", step " << step;
      ASSERT_TRUE(SameBits(p, ref)) << "parameters differ, threads " << threads << ", step " << step;
    }
    Vec state(2 * n + 1);
    state << m, v, 5.0f;
    EXPECT_TRUE(SameBits(adam.State(), state)) << "moments differ, threads " << threads;
  }
}

TEST(ShardedGradient, TheChunkedSumHasTheBitsOfTheWholeVectorSum) {
  const int n = 70001;
  for (int threads : {1, 2, 3}) {
    ShardedGradient g(threads, n);
    std::vector<Vec> parts(threads);
    g.Compute(threads * 4, [&](int t, int, int, float* grad) {
      parts[t] = Random(n, 100 + t, 1.0f);
      std::memcpy(grad, parts[t].data(), sizeof(float) * n);
      return 0.0f;
    });
    Vec sum = Vec::Zero(n);
    for (const Vec& part : parts) sum += part;
    EXPECT_TRUE(SameBits(*g.total(), sum)) << "threads " << threads;
  }
}

}  // namespace
}  // namespace evolve::nn
