#pragma once
/// @file
/// EnsembleScorer: scores batches of frame pairs with one or several progress critics and
/// makes each pair's answers one by an EnsembleRule (issue 16 §3: the conservative
/// ensemble). Each member has its own PairScorer (and encoding cache), so every member's
/// answer is bit for bit the one it gives alone; with one member the values are exactly
/// PairScorer's. One thread; the critics and their parameters outlive it and do not change.

#include <memory>
#include <vector>

#include "critic/critic_ensemble.h"
#include "critic/pair_scorer.h"

namespace evolve {

class EnsembleScorer {
 public:
  /// One member: a critic and its parameters.
  struct Member {
    const ProgressCritic* critic;
    const nn::Vec* params;
  };
  /// At least one member, all of one architecture; throws std::invalid_argument otherwise.
  /// `cache_entries` is each member's EncodingCache size.
  EnsembleScorer(const std::vector<Member>& members, EnsembleRule rule, int cache_entries);

  /// values (n), one per pair: the rule over the members' answers, in [-100, 100].
  void Score(const std::vector<PairScorer::Pair>& pairs, std::vector<float>* values, int image = 0);

  int size() const { return static_cast<int>(scorers_.size()); }
  const EnsembleRule& rule() const { return rule_; }
  /// Summed over the members.
  long frames_encoded() const;
  long cache_hits() const;

 private:
  std::vector<std::unique_ptr<PairScorer>> scorers_;
  EnsembleRule rule_;
  std::vector<std::vector<float>> member_values_;
  std::vector<double> answers_;
};

}  // namespace evolve
