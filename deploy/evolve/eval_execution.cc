#include "deploy/evolve/eval_execution.h"

#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace evolve::cli {

const std::vector<std::optional<double>>& ExecutionCandidates() {
  static const std::vector<std::optional<double>> candidates = {std::nullopt, 0.0, 0.5, 1.0};
  return candidates;
}

std::string ExecutionWord(const std::optional<double>& decay) {
  if (!decay) return "off";
  std::ostringstream os;
  os << *decay;  // shortest form: 0, 0.5, 1
  return os.str();
}

size_t ChooseExecution(const std::vector<double>& success) {
  if (success.size() != ExecutionCandidates().size())
    throw std::invalid_argument("ChooseExecution: " + std::to_string(success.size()) + " rates for " +
                                std::to_string(ExecutionCandidates().size()) + " candidates");
  size_t best = 0;
  for (size_t i = 1; i < success.size(); ++i)
    if (success[i] > success[best]) best = i;
  return best;
}

std::optional<double> AutoEnsembleDecay(const std::string& metadata) {
  const nlohmann::json m = nlohmann::json::parse(metadata, nullptr, /*allow_exceptions=*/false);
  if (!m.is_object()) return std::nullopt;
  const auto e = m.find("execution");
  if (e == m.end() || !e->is_object()) return std::nullopt;
  const auto d = e->find("ensemble_decay");
  if (d == e->end() || !d->is_number()) return std::nullopt;
  return d->get<double>();
}

}  // namespace evolve::cli
