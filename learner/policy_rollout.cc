#include "learner/policy_rollout.h"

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
  while (r.steps < o.max_steps) {
    renderer_.Render(env_.data(), "agentview", &agentview_);
    renderer_.Render(env_.data(), "eye_in_hand", &eye_);
    const Proprio pr = env_.GetProprio();
    PolicyObservation obs;
    obs.agentview = agentview_.data();
    obs.eye_in_hand = eye_.data();
    obs.image_size = S;
    obs.proprio = PolicyProprio(pr.ee_pos.data(), pr.ee_ori.data(), pr.gripper.data());
    obs.tokens = tokens_;
    policy_.AddToBatch(obs, &batch_, 0);
    policy_.Forward(params, batch_, &ws_);
    const std::vector<int> tokens =
        o.greedy ? policy_.head().Argmax(ws_.logits) : policy_.head().Sample(ws_.logits, o.temperature, rng);
    r.chunk_tokens.insert(r.chunk_tokens.end(), tokens.begin(), tokens.end());
    const std::vector<double> actions = VlaPolicy::TokensToActions(tokens.data());
    for (int k = 0; k < kChunk && r.steps < o.max_steps; ++k) {
      if (o.record_frames) {
        if (k > 0) renderer_.Render(env_.data(), "agentview", &agentview_);
        r.frames.push_back(agentview_);
      }
      Action a;
      for (int j = 0; j < kActionDims; ++j) a[j] = actions[k * kActionDims + j];
      const StepStatus st = env_.Step(a);
      ++r.steps;
      if (st == StepStatus::kUnstable) {
        r.unstable = true;
        return r;
      }
      if (stop && stop(env_)) {
        r.stopped = true;
        return r;
      }
    }
  }
  return r;
}

}  // namespace evolve
