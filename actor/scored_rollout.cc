#include "actor/scored_rollout.h"

#include <map>
#include <memory>
#include <stdexcept>

#include "actor/sim/goal_oracle.h"
#include "critic/progress_estimator.h"
#include "learner/observation.h"

namespace evolve {

ScoredRollout RunScoredRollout(const VlaPolicy& policy, const float* params, SimEnv& env, SceneRenderer& renderer,
                               const ScoredRolloutOptions& o, const CriticFn& critic,
                               const std::function<void()>& service) {
  if (o.horizon < 1) throw std::invalid_argument("horizon must be >= 1, got " + std::to_string(o.horizon));
  const bool oracle = o.reward == "oracle";
  std::unique_ptr<ProgressEstimator> estimator;
  if (!oracle) {
    ProgressOptions popts = ProgressOptions::FromName(o.reward);  // throws for an unknown name
    popts.tau = o.tau;
    popts.done_checks = o.done_checks;
    popts.frame_stride = kChunk;  // frames exist at chunk boundaries only
    estimator = std::make_unique<ProgressEstimator>(popts);
    if (!critic) throw std::invalid_argument("reward mode " + o.reward + " needs a critic");
  }
  const int s = policy.config().image;
  const size_t half = static_cast<size_t>(s) * s * 3;
  std::map<int, std::vector<uint8_t>> frames;  // step -> agentview then eye_in_hand, s x s each
  bool success = false;
  RolloutOptions ro;
  ro.max_steps = o.horizon;
  ro.greedy = o.greedy;
  ro.temperature = o.temperature;
  ro.seed = o.seed;
  ro.record_chunks = true;
  ro.times = o.times;
  ro.limits = o.limits;
  ro.halt = o.halt;
  if (oracle) {
    ro.on_chunk = [&](int t, const uint8_t* a, const uint8_t*, int S) {
      if (service) {
        auto m = MeasureIf(o.times, "lcm");
        service();
      }
      if (o.on_frame) o.on_frame(t, a, S, -1.0);
      return success = TaskSucceeded(env);
    };
  } else {
    ro.on_chunk = [&](int t, const uint8_t* a, const uint8_t* e, int S) {
      if (service) {
        auto m = MeasureIf(o.times, "lcm");
        service();
      }
      if (o.on_frame) o.on_frame(t, a, S, estimator->latest());
      auto& f = frames[t];
      f.resize(2 * half);
      {
        auto m = MeasureIf(o.times, "render");
        DownsampleImage(a, S, s, f.data());
        DownsampleImage(e, S, s, f.data() + half);
      }
      const auto q = estimator->Queries(t);
      if (q.empty()) return estimator->done();
      std::vector<std::pair<const uint8_t*, const uint8_t*>> pairs;
      for (const auto& [ta, tb] : q) pairs.emplace_back(frames.at(ta).data(), frames.at(tb).data());
      std::vector<double> values;
      {
        auto m = MeasureIf(o.times, "critic");
        values = critic(pairs, s);
      }
      return estimator->Update(t, values);
    };
  }
  PolicyRollout rollout(policy, env, renderer);
  ScoredRollout out;
  out.result = rollout.Run(params, ro, nullptr);
  if (out.result.halted) return out;
  if (oracle) {
    out.reward = success ? 1.0 : 0.0;
  } else {
    const bool binary = o.reward == "binary";
    out.reward = o.commit_final && !binary && !estimator->done() ? estimator->latest() : estimator->reward();
    out.critic_calls = estimator->critic_calls();
  }
  if (out.result.unsafe) out.reward = 0.0;
  return out;
}

}  // namespace evolve
