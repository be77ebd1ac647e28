#include "critic/critic_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "learner/nn/adam.h"

namespace evolve {

double ProgressLabel(double pi, double pj) {
  if (pj == pi) return 0.0;
  if (pi >= 1.0) return -100.0;
  return std::clamp(100.0 * (pj - pi) / (1.0 - pi), -100.0, 100.0);
}

CriticTrainer::CriticTrainer(const ProgressCritic& critic, const SftDataset& data, CriticTrainOptions options)
    : critic_(critic), data_(data), options_(options) {
  if (data.image() != critic.config().image) {
    throw std::invalid_argument("dataset image size " + std::to_string(data.image()) + " != critic input " +
                                std::to_string(critic.config().image));
  }
}

float CriticTrainer::Train(nn::Vec* params, const std::function<void(int, float)>& progress) {
  const int threads = std::max(1, options_.threads), B = options_.batch, img = critic_.config().image;
  nn::Adam adam(critic_.num_params(), {.lr = options_.lr, .clip_norm = 1.0f});
  std::mt19937_64 rng(options_.seed);
  std::uniform_int_distribution<size_t> pick_demo(0, data_.demos().size() - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> shift(-options_.max_shift, options_.max_shift);
  std::vector<ProgressCritic::Workspace> ws(threads);
  std::vector<ProgressCritic::Batch> batches(threads);
  std::vector<nn::Vec> grads(threads, nn::Vec::Zero(critic_.num_params()));
  std::vector<float> losses(threads);
  nn::Vec total(critic_.num_params());
  double recent = 0;
  int recent_n = 0;
  const auto start = std::chrono::steady_clock::now();
  struct Pair { int fa, fb, sx, sy; float label; };
  for (int step = 0; step < options_.steps; ++step) {
    adam.options().lr = options_.lr * (0.1f + 0.9f * 0.5f * (1 + std::cos(M_PI * step / options_.steps)));
    std::vector<Pair> pairs(B);
    for (auto& pr : pairs) {
      const auto& d = data_.demos()[pick_demo(rng)];
      std::uniform_int_distribution<int> t(0, d.length - 1);
      int i = t(rng), j = t(rng);
      const double r = u(rng);
      if (r < options_.equal_fraction) j = i;
      else if (r < options_.equal_fraction + options_.reversed_fraction) { if (j > i) std::swap(i, j); }
      else if (j < i) std::swap(i, j);
      const double denom = std::max(1, d.length - 1);
      pr = {d.first + i, d.first + j, shift(rng), shift(rng), static_cast<float>(ProgressLabel(i / denom, j / denom))};
    }
    auto work = [&](int th) {
      const int lo = B * th / threads, hi = B * (th + 1) / threads, n = hi - lo;
      ProgressCritic::ResizeBatch(n, img, &batches[th]);
      nn::Mat target(n, 1);
      for (int k = 0; k < n; ++k) {
        const Pair& pr = pairs[lo + k];
        const auto& fa = data_.frames()[pr.fa];
        const auto& fb = data_.frames()[pr.fb];
        critic_.SetFrame(fa.agentview.data(), fa.eye_in_hand.data(), img, &batches[th], k, 0, pr.sx, pr.sy);
        critic_.SetFrame(fb.agentview.data(), fb.eye_in_hand.data(), img, &batches[th], k, 1, pr.sx, pr.sy);
        batches[th].tokens[k] = data_.instruction_tokens()[fa.tokens_index];
        target(k, 0) = pr.label;
      }
      critic_.Forward(params->data(), batches[th], &ws[th]);
      const nn::Mat err = (ws[th].value - target) / 100.0f;
      losses[th] = err.squaredNorm() / std::max(1, n);
      const nn::Mat dvalue = err * (2.0f / (100.0f * B));
      grads[th].setZero();
      critic_.Backward(params->data(), batches[th], &ws[th], dvalue, grads[th].data());
    };
    std::vector<std::thread> pool;
    for (int th = 1; th < threads; ++th) pool.emplace_back(work, th);
    work(0);
    for (auto& th : pool) th.join();
    total.setZero();
    float loss = 0;
    for (int th = 0; th < threads; ++th) {
      total += grads[th];
      loss += losses[th] * (B * (th + 1) / threads - B * th / threads) / static_cast<float>(B);
    }
    adam.Step(params, &total);
    if (step >= options_.steps - 50) {
      recent += loss;
      ++recent_n;
    }
    if (progress) progress(step, loss);
  }
  samples_per_second_ = static_cast<double>(options_.steps) * B /
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return recent_n ? static_cast<float>(recent / recent_n) : 0.0f;
}

}  // namespace evolve
