#include "critic/critic_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "learner/instruction_tokenizer.h"
#include "learner/nn/adam.h"
#include "learner/nn/sharded_gradient.h"

namespace evolve {

double ProgressLabel(double pi, double pj) {
  if (pj == pi) return 0.0;
  if (pi >= 1.0) return -100.0;
  return std::clamp(100.0 * (pj - pi) / (1.0 - pi), -100.0, 100.0);
}

CriticTrainer::CriticTrainer(const ProgressCritic& critic, const SftDataset& data, CriticTrainOptions options,
                             const std::vector<LabelledRollout>* failures)
    : critic_(critic), data_(data), options_(options), failures_(failures) {
  if (data.image() != critic.config().image) {
    throw std::invalid_argument("dataset image size " + std::to_string(data.image()) + " != critic input " +
                                std::to_string(critic.config().image));
  }
  for (double f : {options.failure_fraction, options.mismatch_fraction}) {
    if (!(f >= 0 && f < 1)) throw std::invalid_argument("critic trainer: fractions must be in [0, 1), got " + std::to_string(f));
  }
  if (options.failure_fraction + options.mismatch_fraction >= 1) {
    throw std::invalid_argument("critic trainer: failure and mismatch fractions sum to " +
                                std::to_string(options.failure_fraction + options.mismatch_fraction) + ", must be < 1");
  }
  if (options.mismatch_fraction > 0 && data.instruction_tokens().size() < 2) {
    throw std::invalid_argument("critic trainer: mismatched pairs need at least two instructions, the data has " +
                                std::to_string(data.instruction_tokens().size()));
  }
  if (failures_ && failures_->empty()) failures_ = nullptr;
  if (failures_) {
    const auto& tok = InstructionTokenizer::Benchmark();
    for (const auto& r : *failures_) {
      if (r.image != critic.config().image || r.frames() < 2 || r.agentview.size() != r.progress.size() ||
          r.eye_in_hand.size() != r.progress.size()) {
        throw std::invalid_argument("critic trainer: failure rollout of task " + std::to_string(r.task) + " has image " +
                                    std::to_string(r.image) + " (critic input " + std::to_string(critic.config().image) +
                                    "), " + std::to_string(r.frames()) + " labels, " + std::to_string(r.agentview.size()) +
                                    " frames");
      }
      failure_tokens_.push_back(tok.Encode(r.instruction));
    }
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
  nn::ShardedGradient gradient(threads, critic_.num_params());
  double recent = 0;
  int recent_n = 0;
  const auto start = std::chrono::steady_clock::now();
  // One training pair: both frames' cameras, the instruction and the label.
  struct Pair {
    const uint8_t *a_av, *a_eh, *b_av, *b_eh;
    const std::vector<int>* tokens;
    int sx, sy;
    float label;
  };
  const bool extra_sources = failures_ || options_.mismatch_fraction > 0;
  const auto& instructions = data_.instruction_tokens();
  std::uniform_int_distribution<size_t> pick_failure(0, failures_ ? failures_->size() - 1 : 0);
  std::uniform_int_distribution<size_t> pick_other(1, std::max<size_t>(1, instructions.size() - 1));
  // i <= j, i >= j or i == j, as the reversed and equal fractions say.
  auto order = [&](int n, int* i, int* j) {
    std::uniform_int_distribution<int> t(0, n - 1);
    *i = t(rng);
    *j = t(rng);
    const double r = u(rng);
    if (r < options_.equal_fraction) *j = *i;
    else if (r < options_.equal_fraction + options_.reversed_fraction) { if (*j > *i) std::swap(*i, *j); }
    else if (*j < *i) std::swap(*i, *j);
  };
  for (int step = 0; step < options_.steps; ++step) {
    adam.options().lr = options_.lr * (0.1f + 0.9f * 0.5f * (1 + std::cos(M_PI * step / options_.steps)));
    std::vector<Pair> pairs(B);
    for (auto& pr : pairs) {
      const double source = extra_sources ? u(rng) : 1.0;
      int i, j;
      if (failures_ && source < options_.failure_fraction) {
        const size_t f = pick_failure(rng);
        const LabelledRollout& r = (*failures_)[f];
        order(r.frames(), &i, &j);
        pr = {r.agentview[i].data(), r.eye_in_hand[i].data(), r.agentview[j].data(), r.eye_in_hand[j].data(),
              &failure_tokens_[f], shift(rng), shift(rng),
              static_cast<float>(ProgressLabel(r.progress[i], r.progress[j]))};
        continue;
      }
      const auto& d = data_.demos()[pick_demo(rng)];
      order(d.length, &i, &j);
      const auto& fa = data_.frames()[d.first + i];
      const auto& fb = data_.frames()[d.first + j];
      const double denom = std::max(1, d.length - 1);
      float label = static_cast<float>(ProgressLabel(i / denom, j / denom));
      const std::vector<int>* tokens = &instructions[fa.tokens_index];
      if (options_.mismatch_fraction > 0 && source >= 1.0 - options_.mismatch_fraction) {
        // Another instruction than the frames': nothing the frames do is progress on it.
        tokens = &instructions[(fa.tokens_index + pick_other(rng)) % instructions.size()];
        label = 0;
      }
      pr = {fa.agentview.data(), fa.eye_in_hand.data(), fb.agentview.data(), fb.eye_in_hand.data(), tokens,
            shift(rng), shift(rng), label};
    }
    const float loss = gradient.Compute(B, [&](int th, int lo, int n, float* grad) {
      ProgressCritic::ResizeBatch(n, img, &batches[th]);
      nn::Mat target(n, 1);
      for (int k = 0; k < n; ++k) {
        const Pair& pr = pairs[lo + k];
        critic_.SetFrame(pr.a_av, pr.a_eh, img, &batches[th], k, 0, pr.sx, pr.sy);
        critic_.SetFrame(pr.b_av, pr.b_eh, img, &batches[th], k, 1, pr.sx, pr.sy);
        batches[th].tokens[k] = *pr.tokens;
        target(k, 0) = pr.label;
      }
      critic_.Forward(params->data(), batches[th], &ws[th]);
      const nn::Mat err = (ws[th].value - target) / 100.0f;
      const float shard_loss = err.squaredNorm() / std::max(1, n);
      const nn::Mat dvalue = err * (2.0f / (100.0f * B));
      critic_.Backward(params->data(), batches[th], &ws[th], dvalue, grad);
      return shard_loss;
    });
    adam.Step(params, gradient.total(), threads);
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
