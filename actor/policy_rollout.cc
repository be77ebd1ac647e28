#include "actor/policy_rollout.h"

#include <optional>

#include "actor/sim/safety.h"
#include "learner/instruction_tokenizer.h"
#include "learner/sft_dataset.h"

namespace evolve {

PolicyRollout::PolicyRollout(const VlaPolicy& policy, SimEnv& env, SceneRenderer& renderer)
    : policy_(policy), env_(env), renderer_(renderer) {
  tokens_ = InstructionTokenizer::Benchmark().Encode(env.task().instruction);
  VlaPolicy::ResizeBatch(1, policy.config().image, &batch_);
}

RolloutResult PolicyRollout::Run(const float* params, const RolloutOptions& o,
                                 const std::function<bool(const SimEnv&)>& stop) {
  RolloutResult r;
  std::mt19937_64 rng(o.seed);
  const int S = renderer_.size();
  const int image = policy_.config().image;
  if (o.execute_steps < 1 || o.execute_steps > kChunk) {
    throw std::invalid_argument("execute_steps must be in [1, " + std::to_string(kChunk) + "], got " +
                                std::to_string(o.execute_steps));
  }
  if (o.record_chunks && o.execute_steps != kChunk) {
    throw std::invalid_argument("recorded chunks must be executed whole, got execute_steps " + std::to_string(o.execute_steps));
  }
  if (o.record_chunks) VlaPolicy::ResizeBatch(0, image, &r.chunks);
  GraspCycleCounter cycles;  // the policy's phase input (VlaPolicyConfig::phase)
  while (r.steps < o.max_steps) {
    {
      auto t = MeasureIf(o.times, "render");
      renderer_.Render(env_.data(), "agentview", &agentview_);
      renderer_.Render(env_.data(), "eye_in_hand", &eye_);
    }
    if (o.on_chunk && o.on_chunk(r.steps, agentview_.data(), eye_.data(), S)) {
      r.stopped = true;
      return r;
    }
    auto policy_time = std::make_optional<TimeShares::Scope>(o.times, "policy");
    const Proprio pr = env_.GetProprio();
    PolicyObservation obs;
    obs.agentview = agentview_.data();
    obs.eye_in_hand = eye_.data();
    obs.image_size = S;
    obs.proprio = PolicyProprio(pr.ee_pos.data(), pr.ee_ori.data(), pr.gripper.data(), cycles.cycles());
    obs.tokens = tokens_;
    policy_.AddToBatch(obs, &batch_, 0);
    policy_.Forward(params, batch_, &ws_);
    const std::vector<int> tokens =
        o.greedy ? policy_.head().Argmax(ws_.logits) : policy_.head().Sample(ws_.logits, o.temperature, rng);
    r.chunk_tokens.insert(r.chunk_tokens.end(), tokens.begin(), tokens.end());
    if (o.record_chunks) {
      const int row = r.chunks.size();
      r.chunks.images.conservativeResize(row + 1, Eigen::NoChange);
      r.chunks.images.row(row) = batch_.images.row(0);
      r.chunks.proprio.conservativeResize(row + 1, Eigen::NoChange);
      r.chunks.proprio.row(row) = batch_.proprio.row(0);
      r.chunks.tokens.push_back(tokens_);
      const nn::Mat lp = policy_.head().LogProb(ws_.logits, tokens, o.temperature);
      for (int j = 0; j < kTokens; ++j) r.chunk_logp.push_back(lp(0, j));
    }
    const std::vector<double> actions = VlaPolicy::TokensToActions(tokens.data());
    policy_time.reset();
    for (int k = 0; k < o.execute_steps && r.steps < o.max_steps; ++k) {
      if (o.record_frames) {
        auto t = MeasureIf(o.times, "render");
        if (k > 0) renderer_.Render(env_.data(), "agentview", &agentview_);
        r.frames.push_back(agentview_);
      }
      if (o.halt && o.halt()) {
        r.halted = true;
        return r;
      }
      Action a;
      for (int j = 0; j < kActionDims; ++j) a[j] = actions[k * kActionDims + j];
      if (o.limits && ClampAction(*o.limits, env_.GetProprio().ee_pos, &a)) ++r.clamped_actions;
      StepStatus st;
      {
        auto t = MeasureIf(o.times, "physics");
        st = env_.Step(a);
      }
      cycles.Add(a[6]);
      ++r.steps;
      if (st == StepStatus::kUnstable) {
        r.unstable = true;
        return r;
      }
      if (o.limits) {
        r.unsafe_reason = SafetyViolation(*o.limits, env_);
        if (!r.unsafe_reason.empty()) {
          r.unsafe = true;
          return r;
        }
      }
      if (stop && stop(env_)) {
        r.stopped = true;
        return r;
      }
    }
  }
  // The horizon is reached: the hook sees the last frame too (the estimate at H_max).
  if (o.on_chunk) {
    {
      auto t = MeasureIf(o.times, "render");
      renderer_.Render(env_.data(), "agentview", &agentview_);
      renderer_.Render(env_.data(), "eye_in_hand", &eye_);
    }
    r.stopped = o.on_chunk(r.steps, agentview_.data(), eye_.data(), S);
  }
  return r;
}

}  // namespace evolve
