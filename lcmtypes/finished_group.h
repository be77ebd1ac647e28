#pragma once
/// @file
/// FinishedGroup: one group the learner has finished (used for a GRPO update, or dropped
/// because all its rewards were equal), as `learner_status_t` lists it in its parallel
/// `done_*` arrays. LCM encodes `num_done` entries of every array and reads past the end of
/// a shorter vector, so the arrays are written only through AppendFinished, which keeps them
/// and `num_done` in step, and read through FinishedAt. Plain data and free functions; no
/// state, so thread-safe on distinct messages. Header-only, so that the plan (which links no
/// LCM transport) can use it too.

#include <cstdint>
#include <stdexcept>
#include <string>

#include "evolve/learner_status_t.hpp"

namespace evolve {

struct FinishedGroup {
  int64_t group = 0;
  // True when GRPO learned from the group; false when it was dropped.
  bool used = false;
  // The sum of its rollouts' rewards.
  double reward_sum = 0;
  int32_t rollouts = 0;
  int32_t critic_calls = 0;
  // The weight version after the group (unchanged if it was dropped).
  int64_t version = 0;
  // The group's TTT iteration (from its jobs); -1 when not known (an older checkpoint).
  int32_t iteration = -1;
  // When the learner finished it, microseconds since the Unix epoch (its own clock).
  int64_t utime = 0;
};

/// Appends `g` to every `done_*` array of `*s` and sets `num_done` to their length.
inline void AppendFinished(learner_status_t* s, const FinishedGroup& g) {
  s->done_group.push_back(g.group);
  s->done_used.push_back(g.used);
  s->done_reward_sum.push_back(g.reward_sum);
  s->done_rollouts.push_back(g.rollouts);
  s->done_critic_calls.push_back(g.critic_calls);
  s->done_version.push_back(g.version);
  s->done_iteration.push_back(g.iteration);
  s->done_utime.push_back(g.utime);
  s->num_done = static_cast<int32_t>(s->done_group.size());
}

/// The `i`-th finished group of `s`, oldest first. Throws std::out_of_range naming `i` and
/// `num_done` when `i` is not in [0, num_done) or an array is shorter than `num_done`.
inline FinishedGroup FinishedAt(const learner_status_t& s, int i) {
  const size_t n = static_cast<size_t>(s.num_done < 0 ? 0 : s.num_done);
  const bool arrays_hold = s.done_group.size() >= n && s.done_used.size() >= n && s.done_reward_sum.size() >= n &&
                           s.done_rollouts.size() >= n && s.done_critic_calls.size() >= n &&
                           s.done_version.size() >= n && s.done_iteration.size() >= n && s.done_utime.size() >= n;
  if (i < 0 || i >= s.num_done || !arrays_hold)
    throw std::out_of_range("FinishedAt: index " + std::to_string(i) + " of a learner_status_t with num_done " +
                            std::to_string(s.num_done) + " and " + std::to_string(s.done_group.size()) +
                            " done_group entries" + (arrays_hold ? "" : " (a done_* array is shorter than num_done)"));
  return {s.done_group[i],   s.done_used[i] != 0, s.done_reward_sum[i], s.done_rollouts[i],
          s.done_critic_calls[i], s.done_version[i], s.done_iteration[i], s.done_utime[i]};
}

}  // namespace evolve
