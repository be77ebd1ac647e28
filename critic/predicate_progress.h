#pragma once
/// @file
/// PredicateProgressLabels: per-frame progress labels for a recorded rollout of the policy
/// itself, from the fraction of the task's goal predicates that held at each frame (the
/// oracle, asked offline when the critic's training data is made, never in a TTT run).
/// The labels speak the critic's language, the demonstrations' time progress, as far as
/// the oracle can vouch for it:
///   - the fraction is first rebased on the first frame (a predicate that held at the start
///     is no progress): g_t = max(0, (f_t - f_0) / (1 - f_0)), and 1 from the frame it reaches 1;
///   - between two frames where the high-water mark of g rises, the label rises linearly from
///     the first mark to the next (a demonstration's progress is about linear between its
///     sub-goals);
///   - after the last rise it stays flat: steps that achieve no further predicate are no
///     progress, however finished they look (the critic's failure on the long suite);
///   - a frame where a predicate is undone (g_t below the mark) is labelled g_t: a drop
///     sends progress back.
/// Pure function; any thread.

#include <vector>

namespace evolve {

/// `goal_fraction`: the oracle's fraction of goal predicates holding at each frame, in
/// [0, 1], frame 0 first. Returns one label in [0, 1] per frame. Throws
/// std::invalid_argument for a value outside [0, 1] (with its frame and value).
std::vector<float> PredicateProgressLabels(const std::vector<float>& goal_fraction);

}  // namespace evolve
