#include "learner/demo_anchor.h"

#include <random>
#include <stdexcept>

namespace evolve {

DemoAnchor::DemoAnchor(const VlaPolicy& policy, DemoFrames data, double weight, int batch, uint64_t seed)
    : policy_(policy), data_(std::move(data)), weight_(weight), batch_(batch), seed_(seed) {
  if (!(weight_ > 0)) throw std::invalid_argument("demo anchor weight must be > 0, got " + std::to_string(weight_));
  if (batch_ < 1) throw std::invalid_argument("demo anchor batch must be >= 1, got " + std::to_string(batch_));
  if (data_.frames.empty()) throw std::invalid_argument("demo anchor: the demonstrations hold no frames");
  if (data_.image != policy.config().image)
    throw std::invalid_argument("demo anchor: demonstration image size " + std::to_string(data_.image) +
                                " != policy input " + std::to_string(policy.config().image));
  for (size_t i = 0; i < data_.frames.size(); ++i)
    for (int t : data_.frames[i].target)
      if (t < 0 || t >= kBins)
        throw std::invalid_argument("demo anchor: frame " + std::to_string(i) + " has target bin " + std::to_string(t) +
                                    " outside [0, " + std::to_string(kBins) + ")");
}

double DemoAnchor::AddGradient(const float* params, int64_t step, float* grads) {
  // Step k's frames: a generator seeded by (seed, k), independent of every earlier draw.
  std::seed_seq seq{static_cast<uint32_t>(seed_), static_cast<uint32_t>(seed_ >> 32), static_cast<uint32_t>(step),
                    static_cast<uint32_t>(static_cast<uint64_t>(step) >> 32), 0xdeu};
  std::mt19937_64 rng(seq);
  std::uniform_int_distribution<size_t> pick(0, data_.frames.size() - 1);
  const int img = policy_.config().image;
  VlaPolicy::ResizeBatch(batch_, img, &obs_);
  std::vector<int> target(static_cast<size_t>(batch_) * kTokens);
  for (int i = 0; i < batch_; ++i) {
    const auto& f = data_.frames[pick(rng)];
    PolicyObservation obs;
    obs.agentview = f.agentview.data();
    obs.eye_in_hand = f.eye_in_hand.data();
    obs.image_size = img;
    obs.proprio = f.proprio;
    obs.tokens = data_.instruction_tokens[f.tokens_index];
    policy_.AddToBatch(obs, &obs_, i, 0, 0);
    std::copy(f.target.begin(), f.target.end(), target.begin() + i * kTokens);
  }
  policy_.Forward(params, obs_, &ws_);
  nn::Mat dlogits;
  const float loss = policy_.head().CrossEntropy(ws_.logits, target, &dlogits, 2.0f);
  dlogits *= static_cast<float>(weight_);
  policy_.Backward(params, obs_, &ws_, dlogits, grads);
  ++calls_;
  loss_sum_.store(loss_sum_.load() + weight_ * loss);  // one writer: the update's thread
  return weight_ * loss;
}

}  // namespace evolve
