#include "actor/lockstep_rollouts.h"

#include <memory>
#include <optional>

namespace evolve {

std::vector<ScoredRollout> RunLockstepRollouts(const VlaPolicy& policy, const float* params,
                                               const std::vector<LockstepMember>& members, const CriticFn& critic,
                                               const std::function<void()>& service) {
  const int n = static_cast<int>(members.size());
  const int image = policy.config().image;
  std::vector<std::unique_ptr<RolloutScorer>> scorers;
  std::vector<RolloutOptions> options;  // each PolicyRollout keeps a pointer to its own
  std::vector<std::unique_ptr<PolicyRollout>> rollouts;
  options.reserve(n);
  for (const LockstepMember& m : members) {
    scorers.push_back(std::make_unique<RolloutScorer>(m.options, image, *m.env, static_cast<bool>(critic)));
    options.push_back(RolloutOptionsFor(m.options));
  }
  for (int i = 0; i < n; ++i) {
    rollouts.push_back(std::make_unique<PolicyRollout>(policy, *members[i].env, *members[i].renderer));
    rollouts.back()->Begin(options[i], nullptr);
  }
  TimeShares* times = n > 0 ? members[0].options.times : nullptr;
  VlaPolicy::Batch batch;
  VlaPolicy::Workspace ws;
  RolloutScorer::Pairs pairs;
  std::vector<int> live, acting;
  std::vector<size_t> first;  // each live member's first pair in `pairs`
  std::vector<double> values;
  for (;;) {
    live.clear();
    for (int i = 0; i < n; ++i)
      if (!rollouts[i]->over()) live.push_back(i);
    if (live.empty()) break;
    if (service) {
      auto m = MeasureIf(times, "lcm");
      service();
    }
    // Every live member's frames and the pairs its check needs, then one critic call.
    pairs.clear();
    first.clear();
    for (int i : live) {
      PolicyRollout& r = *rollouts[i];
      r.Render();
      first.push_back(pairs.size());
      if (!r.AsksChunkHook()) continue;  // a plan between checks (execute_steps < 8)
      const RolloutScorer::Pairs& mine =
          scorers[i]->Boundary(r.result().steps, r.agentview(), r.eye(), members[i].renderer->size());
      pairs.insert(pairs.end(), mine.begin(), mine.end());
    }
    first.push_back(pairs.size());
    values.clear();
    if (!pairs.empty()) {
      auto m = MeasureIf(times, "critic");
      values = critic(pairs, scorers[live[0]]->image());  // one options' critic_image for all
    }
    acting.clear();
    for (size_t k = 0; k < live.size(); ++k) {
      PolicyRollout& r = *rollouts[live[k]];
      const std::vector<double> mine(values.begin() + first[k], values.begin() + first[k + 1]);
      const bool end = r.AsksChunkHook() && scorers[live[k]]->Decide(r.result().steps, mine);
      if (r.at_horizon() || end) {
        r.Finish(end);
      } else {
        acting.push_back(live[k]);
      }
    }
    if (acting.empty()) continue;
    // One forward for every member that goes on; each row as a batch-1 forward's.
    {
      auto m = MeasureIf(times, "policy");
      VlaPolicy::ResizeBatch(static_cast<int>(acting.size()), image, &batch);
      for (size_t k = 0; k < acting.size(); ++k) rollouts[acting[k]]->AddTo(&batch, static_cast<int>(k));
      policy.Forward(params, batch, &ws, VlaPolicy::Rows::kAsAlone);
    }
    for (size_t k = 0; k < acting.size(); ++k) rollouts[acting[k]]->Act(batch, ws.logits, static_cast<int>(k));
  }
  std::vector<ScoredRollout> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) out.push_back(scorers[i]->Finish(std::move(rollouts[i]->result())));
  return out;
}

}  // namespace evolve
