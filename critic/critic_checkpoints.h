#pragma once
/// @file
/// One critic or an ensemble of several, loaded from checkpoints named in one list
/// ("a.ckpt[,b.ckpt,...]"): what `evolve-critic`, `evolve ttt`, `ttt-local` and `critic-eval`
/// take as --critic. Every checkpoint must hold a progress critic of this build's
/// architecture, all the same one. The loader returns error text naming the path (MuJoCo's
/// style); the members point into the object, valid while it lives and is not moved.

#include <memory>
#include <string>
#include <vector>

#include "critic/ensemble_scorer.h"
#include "critic/progress_critic.h"
#include "learner/nn/checkpoint.h"

namespace evolve {

struct CriticCheckpoints {
  std::vector<std::string> paths;
  std::vector<nn::Checkpoint> checkpoints;
  std::vector<std::unique_ptr<ProgressCritic>> critics;

  int size() const { return static_cast<int>(critics.size()); }
  /// Each critic with its parameters, for EnsembleScorer.
  std::vector<EnsembleScorer::Member> Members() const;
};

/// Loads 1 to 8 comma-separated checkpoints into `*out` (replacing what it held). Returns ""
/// or what was wrong: the path and why (unreadable, not a progress critic, another
/// architecture than this build's or than the first checkpoint's, too many).
std::string LoadCriticCheckpoints(const std::string& list, CriticCheckpoints* out);

}  // namespace evolve
