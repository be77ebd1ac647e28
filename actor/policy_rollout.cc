#include "actor/policy_rollout.h"

#include <algorithm>
#include <cmath>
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

void PolicyRollout::AddMember(const VlaPolicy& policy, const float* params) {
  if (params == nullptr) throw std::invalid_argument("PolicyRollout::AddMember: null parameters");
  Member m{&policy, params, {}, {}};
  VlaPolicy::ResizeBatch(1, policy.config().image, &m.batch);
  members_.push_back(std::move(m));
}

RolloutResult PolicyRollout::Run(const float* params, const RolloutOptions& o,
                                 const std::function<bool(const SimEnv&)>& stop) {
  Begin(o, &stop);
  while (!over_) {
    if (at_horizon() && !o.on_chunk) {
      Finish(false);
      break;
    }
    Render();
    const bool end = o.on_chunk && AsksChunkHook() && o.on_chunk(result_.steps, agentview(), eye(), renderer_.size());
    // The horizon is reached: the hook saw the last frame too (the estimate at H_max).
    if (at_horizon() || end) {
      Finish(end);
      break;
    }
    auto policy_time = std::make_optional<TimeShares::Scope>(o.times, "policy");
    const PolicyObservation obs = Observation();
    policy_.AddToBatch(obs, &batch_, 0);
    policy_.Forward(params, batch_, &ws_);
    if (members_.empty()) {
      policy_time.reset();
      Act(batch_, ws_.logits, 0);
      continue;
    }
    std::vector<const nn::Mat*> logits = {&ws_.logits};
    for (Member& m : members_) {
      m.policy->AddToBatch(obs, &m.batch, 0);
      m.policy->Forward(m.params, m.batch, &m.ws);
      logits.push_back(&m.ws.logits);
    }
    const nn::Mat mean = policy_.head().MeanLogSoftmax(logits);
    policy_time.reset();
    Act(batch_, mean, 0);
  }
  return std::move(result_);
}

void PolicyRollout::Begin(const RolloutOptions& o, const std::function<bool(const SimEnv&)>* stop) {
  if (o.execute_steps < 1 || o.execute_steps > kChunk) {
    throw std::invalid_argument("execute_steps must be in [1, " + std::to_string(kChunk) + "], got " +
                                std::to_string(o.execute_steps));
  }
  if (o.record_chunks && kChunk % o.execute_steps != 0) {
    throw std::invalid_argument("recorded chunks need execute_steps 1, 2, 4 or 8 (one plan recorded per 8 steps), got " +
                                std::to_string(o.execute_steps));
  }
  if (o.record_chunks && (o.record_offset < 0 || o.record_offset >= kChunk || o.record_offset % o.execute_steps != 0)) {
    throw std::invalid_argument("record_offset must be a multiple of execute_steps " + std::to_string(o.execute_steps) +
                                " in [0, " + std::to_string(kChunk) + "), got " + std::to_string(o.record_offset));
  }
  if (o.sample_window < 0) throw std::invalid_argument("sample_window must be >= 0, got " + std::to_string(o.sample_window));
  if (o.ensemble_decay && !(*o.ensemble_decay >= -2 && *o.ensemble_decay <= 2)) {
    throw std::invalid_argument("ensemble_decay must be in [-2, 2], got " + std::to_string(*o.ensemble_decay));
  }
  if (o.record_chunks && !members_.empty()) {
    throw std::invalid_argument("recorded chunks cannot come from a policy ensemble (" + std::to_string(members_.size() + 1) +
                                " policies): GRPO scores one policy's tokens");
  }
  options_ = &o;
  stop_ = stop;
  plans_.clear();
  result_ = RolloutResult();
  rng_.seed(o.seed);
  cycles_ = GraspCycleCounter();
  over_ = false;
  if (o.record_chunks) VlaPolicy::ResizeBatch(0, policy_.config().image, &result_.chunks);
}

void PolicyRollout::Render() {
  auto t = MeasureIf(options_->times, "render");
  renderer_.Render(env_.data(), "agentview", &agentview_);
  renderer_.Render(env_.data(), "eye_in_hand", &eye_);
}

bool PolicyRollout::AsksChunkHook() const {
  return !options_->record_chunks || result_.steps % kChunk == 0 || at_horizon();
}

void PolicyRollout::Finish(bool stopped) {
  result_.stopped = stopped;
  over_ = true;
}

void PolicyRollout::AddTo(VlaPolicy::Batch* batch, int row) const { policy_.AddToBatch(Observation(), batch, row); }

PolicyObservation PolicyRollout::Observation() const {
  const Proprio pr = env_.GetProprio();
  PolicyObservation obs;
  obs.agentview = agentview_.data();
  obs.eye_in_hand = eye_.data();
  obs.image_size = renderer_.size();
  obs.proprio = PolicyProprio(pr.ee_pos.data(), pr.ee_ori.data(), pr.gripper.data(), cycles_.cycles());
  obs.tokens = tokens_;
  return obs;
}

void PolicyRollout::Act(const VlaPolicy::Batch& batch, const nn::Mat& logits, int row) {
  const RolloutOptions& o = *options_;
  RolloutResult& r = result_;
  auto policy_time = std::make_optional<TimeShares::Scope>(o.times, "policy");
  // One row, as a batch-1 forward leaves it: sampling and scoring see the same numbers.
  const nn::Mat mine = logits.row(row);
  const std::vector<int> tokens = o.greedy              ? policy_.head().Argmax(mine)
                                  : o.sample_window > 0 ? policy_.head().SampleWindow(mine, o.temperature, o.sample_window, rng_)
                                                        : policy_.head().Sample(mine, o.temperature, rng_);
  // With an offset the first plan stands in until the offset's plan replaces it, so a
  // rollout that ends (unstable) within its first steps still holds one plan.
  const bool stand_in = o.record_chunks && o.record_offset != 0 && r.steps == 0;
  const bool record = o.record_chunks && (r.steps % kChunk == o.record_offset || stand_in);
  if (record && o.record_offset != 0 && r.steps == o.record_offset) {
    VlaPolicy::ResizeBatch(0, policy_.config().image, &r.chunks);
    r.chunk_tokens.clear();
    r.chunk_logp.clear();
  }
  if (!o.record_chunks || record) r.chunk_tokens.insert(r.chunk_tokens.end(), tokens.begin(), tokens.end());
  if (record) {
    const int n = r.chunks.size();
    r.chunks.images.conservativeResize(n + 1, Eigen::NoChange);
    r.chunks.images.row(n) = batch.images.row(row);
    r.chunks.proprio.conservativeResize(n + 1, Eigen::NoChange);
    r.chunks.proprio.row(n) = batch.proprio.row(row);
    r.chunks.tokens.push_back(tokens_);
    const nn::Mat lp = policy_.head().LogProb(mine, tokens, o.temperature);
    for (int j = 0; j < kTokens; ++j) r.chunk_logp.push_back(lp(0, j));
  }
  const std::vector<double> actions = VlaPolicy::TokensToActions(tokens.data());
  if (o.ensemble_decay) {
    const int now = r.steps;
    plans_.erase(std::remove_if(plans_.begin(), plans_.end(), [now](const Plan& p) { return p.start + kChunk <= now; }),
                 plans_.end());
    plans_.push_back({now, actions});
  }
  policy_time.reset();
  for (int k = 0; k < o.execute_steps && r.steps < o.max_steps; ++k) {
    if (o.record_frames) {
      auto t = MeasureIf(o.times, "render");
      if (k > 0) renderer_.Render(env_.data(), "agentview", &agentview_);
      r.frames.push_back(agentview_);
    }
    if (o.halt && o.halt()) {
      r.halted = true;
      over_ = true;
      return;
    }
    Action a;
    if (o.ensemble_decay) {
      a = Blend(r.steps);
    } else {
      for (int j = 0; j < kActionDims; ++j) a[j] = actions[k * kActionDims + j];
    }
    if (o.limits && ClampAction(*o.limits, env_.GetProprio().ee_pos, &a)) ++r.clamped_actions;
    StepStatus st;
    {
      auto t = MeasureIf(o.times, "physics");
      st = env_.Step(a);
    }
    cycles_.Add(a[6]);
    ++r.steps;
    if (st == StepStatus::kUnstable) {
      r.unstable = true;
      over_ = true;
      return;
    }
    if (o.limits) {
      r.unsafe_reason = SafetyViolation(*o.limits, env_);
      if (!r.unsafe_reason.empty()) {
        r.unsafe = true;
        over_ = true;
        return;
      }
    }
    if (stop_ && *stop_ && (*stop_)(env_)) {
      r.stopped = true;
      over_ = true;
      return;
    }
  }
}

Action PolicyRollout::Blend(int step) const {
  Action a{};
  double total = 0;
  // Oldest plan first: the same sum in the same order every time.
  for (const Plan& p : plans_) {
    const int age = step - p.start;  // >= 0: the newest plan starts at its chunk boundary
    if (age >= kChunk) continue;
    const double w = std::exp(-*options_->ensemble_decay * age);
    for (int j = 0; j < kActionDims; ++j) a[j] += w * p.actions[age * kActionDims + j];
    total += w;
  }
  for (int j = 0; j < kActionDims; ++j) a[j] /= total;
  if (!options_->ensemble_gripper) {
    const Plan& newest = plans_.back();
    a[kActionDims - 1] = newest.actions[(step - newest.start) * kActionDims + kActionDims - 1];
  }
  return a;
}

}  // namespace evolve
