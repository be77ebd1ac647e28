#include "critic/critic_checkpoints.h"

#include <algorithm>
#include <stdexcept>

namespace evolve {

std::vector<EnsembleScorer::Member> CriticCheckpoints::Members() const {
  std::vector<EnsembleScorer::Member> m;
  for (size_t i = 0; i < critics.size(); ++i) m.push_back({critics[i].get(), &checkpoints[i].params});
  return m;
}

std::string LoadCriticCheckpoints(const std::string& list, CriticCheckpoints* out) {
  *out = CriticCheckpoints();
  for (size_t start = 0; start <= list.size();) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string path = list.substr(start, comma - start);
    start = comma + 1;
    if (out->critics.size() == 8) return "at most 8 checkpoints, got more in '" + list + "'";
    nn::Checkpoint ckpt;
    std::string error;
    if (!nn::LoadCheckpoint(path, "", &ckpt, &error)) return error;
    std::unique_ptr<ProgressCritic> critic;
    try {
      critic = std::make_unique<ProgressCritic>(ProgressCritic::ConfigFromArchitecture(ckpt.architecture));
    } catch (const std::invalid_argument& e) {
      return path + ": " + e.what();
    }
    if (critic->architecture() != ckpt.architecture || critic->num_params() != ckpt.params.size())
      return path + ": architecture '" + ckpt.architecture + "' does not match this build's '" + critic->architecture() + "'";
    if (!out->critics.empty() && critic->architecture() != out->critics[0]->architecture())
      return path + " is a " + critic->architecture() + ", " + out->paths[0] + " a " + out->critics[0]->architecture() +
             ": an ensemble needs one architecture";
    out->paths.push_back(path);
    out->checkpoints.push_back(std::move(ckpt));
    out->critics.push_back(std::move(critic));
  }
  return "";
}

}  // namespace evolve
