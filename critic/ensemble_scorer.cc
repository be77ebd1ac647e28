#include "critic/ensemble_scorer.h"

#include <stdexcept>
#include <string>

namespace evolve {

EnsembleScorer::EnsembleScorer(const std::vector<Member>& members, EnsembleRule rule, int cache_entries) : rule_(rule) {
  if (members.empty()) throw std::invalid_argument("a critic ensemble needs at least one member, got none");
  for (size_t m = 0; m < members.size(); ++m) {
    if (members[m].critic->architecture() != members[0].critic->architecture())
      throw std::invalid_argument("critic ensemble member " + std::to_string(m + 1) + " is a " +
                                  members[m].critic->architecture() + ", member 1 a " +
                                  members[0].critic->architecture() + ": one architecture expected");
    scorers_.push_back(std::make_unique<PairScorer>(*members[m].critic, *members[m].params, cache_entries));
  }
  member_values_.resize(members.size());
}

void EnsembleScorer::Score(const std::vector<PairScorer::Pair>& pairs, std::vector<float>* values, int image) {
  if (scorers_.size() == 1) {
    scorers_[0]->Score(pairs, values, image);
    return;
  }
  for (size_t m = 0; m < scorers_.size(); ++m) scorers_[m]->Score(pairs, &member_values_[m], image);
  values->resize(pairs.size());
  answers_.resize(scorers_.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    for (size_t m = 0; m < scorers_.size(); ++m) answers_[m] = member_values_[m][i];
    (*values)[i] = static_cast<float>(rule_.Combine(answers_));
  }
}

long EnsembleScorer::frames_encoded() const {
  long n = 0;
  for (const auto& s : scorers_) n += s->frames_encoded();
  return n;
}

long EnsembleScorer::cache_hits() const {
  long n = 0;
  for (const auto& s : scorers_) n += s->cache().hits();
  return n;
}

}  // namespace evolve
