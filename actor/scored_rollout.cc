#include "actor/scored_rollout.h"

#include <algorithm>
#include <memory>
#include <random>
#include <stdexcept>

#include "actor/sim/goal_oracle.h"
#include "learner/observation.h"

namespace evolve {

RolloutScorer::RolloutScorer(const ScoredRolloutOptions& o, int image, const SimEnv& env, bool has_critic)
    : o_(o), env_(env), image_(o.critic_image > 0 ? o.critic_image : image) {
  if (o.horizon < 1) throw std::invalid_argument("horizon must be >= 1, got " + std::to_string(o.horizon));
  if (o.reward == "oracle") return;
  ProgressOptions popts = ProgressOptions::FromName(o.reward);  // throws for an unknown name
  popts.tau = o.tau;
  popts.done_checks = o.done_checks;
  popts.frame_stride = kChunk;  // frames exist at chunk boundaries only
  estimator_ = std::make_unique<ProgressEstimator>(popts);
  if (!has_critic) throw std::invalid_argument("reward mode " + o.reward + " needs a critic");
}

const RolloutScorer::Pairs& RolloutScorer::Boundary(int t, const uint8_t* a, const uint8_t* e, int S) {
  pairs_.clear();
  if (o_.on_frame) o_.on_frame(t, a, S, estimator_ ? estimator_->latest() : -1.0);
  if (!estimator_) return pairs_;
  const size_t half = static_cast<size_t>(image_) * image_ * 3;
  auto& f = frames_[t];
  f.resize(2 * half);
  {
    auto m = MeasureIf(o_.times, "render");
    DownsampleImage(a, S, image_, f.data());
    DownsampleImage(e, S, image_, f.data() + half);
  }
  for (const auto& [ta, tb] : estimator_->Queries(t)) pairs_.emplace_back(frames_.at(ta).data(), frames_.at(tb).data());
  return pairs_;
}

bool RolloutScorer::Decide(int t, const std::vector<double>& values) {
  if (!estimator_) return success_ = TaskSucceeded(env_);
  if (pairs_.empty()) return estimator_->done();
  return estimator_->Update(t, values);
}

ScoredRollout RolloutScorer::Finish(RolloutResult result) const {
  ScoredRollout out;
  out.result = std::move(result);
  if (out.result.halted) return out;
  if (!estimator_) {
    out.reward = success_ ? 1.0 : 0.0;
  } else {
    const bool binary = o_.reward == "binary";
    out.reward = o_.commit_final && !binary && !estimator_->done() ? estimator_->latest() : estimator_->reward();
    if (o_.reward_peak && !binary && estimator_->peak() > out.reward) {
      out.reward = estimator_->peak();
      // In hindsight the rollout ended as done at its best check: what came after it (the
      // policy undoing the goal) is neither rewarded nor trained on. A peak above the reward
      // (>= 0) came from a check, so peak_step() is a step of this rollout.
      if (o_.peak_truncate && !out.result.unsafe && estimator_->peak_step() < out.result.steps)
        TruncateRollout(estimator_->peak_step(), &out.result);
    }
    out.critic_calls = estimator_->critic_calls();
  }
  if (out.result.unsafe) out.reward = 0.0;
  return out;
}

ScoredRollout RunScoredRollout(const VlaPolicy& policy, const float* params, SimEnv& env, SceneRenderer& renderer,
                               const ScoredRolloutOptions& o, const CriticFn& critic,
                               const std::function<void()>& service) {
  RolloutScorer scorer(o, policy.config().image, env, static_cast<bool>(critic));
  RolloutOptions ro = RolloutOptionsFor(o);
  ro.on_chunk = [&](int t, const uint8_t* a, const uint8_t* e, int S) {
    if (service) {
      auto m = MeasureIf(o.times, "lcm");
      service();
    }
    const RolloutScorer::Pairs& pairs = scorer.Boundary(t, a, e, S);
    std::vector<double> values;
    if (!pairs.empty()) {
      auto m = MeasureIf(o.times, "critic");
      values = critic(pairs, scorer.image());
    }
    return scorer.Decide(t, values);
  };
  PolicyRollout rollout(policy, env, renderer);
  return scorer.Finish(rollout.Run(params, ro, nullptr));
}

void TruncateRollout(int steps, RolloutResult* r) {
  if (steps < 1 || steps > r->steps)
    throw std::invalid_argument("TruncateRollout: steps must be in [1, " + std::to_string(r->steps) + "], got " +
                                std::to_string(steps));
  const size_t chunks = static_cast<size_t>((steps + kChunk - 1) / kChunk);
  if (r->chunk_tokens.size() > chunks * kTokens) r->chunk_tokens.resize(chunks * kTokens);
  if (r->chunk_logp.size() > chunks * kTokens) r->chunk_logp.resize(chunks * kTokens);
  if (static_cast<size_t>(r->chunks.size()) > chunks) {
    const int n = static_cast<int>(chunks);
    r->chunks.images.conservativeResize(n, Eigen::NoChange);
    r->chunks.proprio.conservativeResize(n, Eigen::NoChange);
    r->chunks.tokens.resize(chunks);
  }
  if (r->frames.size() > static_cast<size_t>(steps)) r->frames.resize(steps);
  r->steps = steps;
  r->unstable = false;  // whatever ended it came after the cut
  r->stopped = true;
}

RolloutOptions RolloutOptionsFor(const ScoredRolloutOptions& o) {
  RolloutOptions ro;
  ro.max_steps = o.horizon;
  ro.greedy = o.greedy;
  ro.temperature = o.temperature;
  ro.sample_window = o.sample_window;
  ro.seed = o.seed;
  ro.record_chunks = true;
  ro.execute_steps = o.execution.execute_steps;
  ro.ensemble_decay = o.execution.ensemble_decay;
  const int e = o.execution.execute_steps;
  if (e >= 1 && e < kChunk && kChunk % e == 0) {
    // Its own stream, not the sampling seed's: the tokens do not depend on the offset.
    std::mt19937_64 offset_rng(o.seed ^ 0x9e3779b97f4a7c15ULL);
    ro.record_offset = e * static_cast<int>(offset_rng() % (kChunk / e));
  }
  ro.times = o.times;
  ro.limits = o.limits;
  ro.halt = o.halt;
  return ro;
}

}  // namespace evolve
