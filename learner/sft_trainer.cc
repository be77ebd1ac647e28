#include "learner/sft_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "learner/nn/parallel_chunks.h"
#include "learner/nn/sharded_gradient.h"

namespace evolve {

SftTrainer::SftTrainer(const VlaPolicy& policy, const SftDataset& data, SftOptions options)
    : policy_(policy), data_(data), options_(options) {
  if (data.image() != policy.config().image) {
    throw std::invalid_argument("dataset image size " + std::to_string(data.image()) + " != policy input " +
                                std::to_string(policy.config().image));
  }
  if (!(options_.ema >= 0 && options_.ema < 1)) {
    throw std::invalid_argument("ema must be in [0, 1), got " + std::to_string(options_.ema));
  }
}

float SftTrainer::Train(nn::Vec* params, const std::function<void(int, float)>& progress) {
  const int threads = std::max(1, options_.threads);
  const int B = options_.batch;
  nn::Adam adam(policy_.num_params(), {.lr = options_.lr, .clip_norm = 1.0f});
  std::mt19937_64 rng(options_.seed);
  std::uniform_int_distribution<size_t> pick(0, data_.frames().size() - 1);
  std::uniform_int_distribution<int> shift(-options_.max_shift, options_.max_shift);
  std::vector<VlaPolicy::Workspace> ws(threads);
  std::vector<VlaPolicy::Batch> batches(threads);
  nn::ShardedGradient gradient(threads, policy_.num_params());
  nn::Vec average;  // the moving average, when one is kept
  if (options_.ema > 0) average = *params;
  double recent = 0;
  int recent_n = 0;
  const auto start = std::chrono::steady_clock::now();
  const int img = policy_.config().image;
  for (int step = 0; step < options_.steps; ++step) {
    // Cosine decay to 10% of the initial rate.
    adam.options().lr = options_.lr * (0.1f + 0.9f * 0.5f * (1 + std::cos(M_PI * step / options_.steps)));
    struct Pick { size_t frame; int sx, sy; };
    std::vector<Pick> picks(B);
    for (auto& p : picks) p = {pick(rng), shift(rng), shift(rng)};
    const float loss = gradient.Compute(B, [&](int t, int lo, int n, float* grad) {
      VlaPolicy::ResizeBatch(n, img, &batches[t]);
      std::vector<int> target(n * kTokens);
      for (int i = 0; i < n; ++i) {
        const auto& f = data_.frames()[picks[lo + i].frame];
        PolicyObservation obs;
        obs.agentview = f.agentview.data();
        obs.eye_in_hand = f.eye_in_hand.data();
        obs.image_size = img;
        obs.proprio = f.proprio;
        obs.tokens = data_.instruction_tokens()[f.tokens_index];
        policy_.AddToBatch(obs, &batches[t], i, picks[lo + i].sx, picks[lo + i].sy);
        std::copy(f.target.begin(), f.target.end(), target.begin() + i * kTokens);
      }
      policy_.Forward(params->data(), batches[t], &ws[t]);
      nn::Mat dlogits;
      const float shard_loss = policy_.head().CrossEntropy(ws[t].logits, target, &dlogits, options_.smooth_bins);
      dlogits *= static_cast<float>(n) / B;  // the mean over the whole batch
      policy_.Backward(params->data(), batches[t], &ws[t], dlogits, grad);
      return shard_loss;
    });
    adam.Step(params, gradient.total(), threads);
    if (options_.ema > 0) {
      const float d = std::min(options_.ema, (1.0f + step) / (10.0f + step));
      nn::ParallelChunks(average.size(), threads, [&](int64_t lo, int64_t n) {
        nn::AlignedVecMap a(average.data() + lo, n), p(params->data() + lo, n);
        a = d * a + (1 - d) * p;
      });
    }
    if (step >= options_.steps - 50) {
      recent += loss;
      ++recent_n;
    }
    if (progress) progress(step, loss);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  samples_per_second_ = static_cast<double>(options_.steps) * B / secs;
  if (options_.ema > 0) *params = average;
  return recent_n ? static_cast<float>(recent / recent_n) : 0.0f;
}

}  // namespace evolve
