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

std::vector<size_t> ChooseExecutionPerTask(const std::vector<std::vector<double>>& rates, size_t suite, double margin) {
  if (rates.size() != ExecutionCandidates().size())
    throw std::invalid_argument("ChooseExecutionPerTask: " + std::to_string(rates.size()) + " candidates' rates for " +
                                std::to_string(ExecutionCandidates().size()) + " candidates");
  for (size_t c = 1; c < rates.size(); ++c)
    if (rates[c].size() != rates[0].size())
      throw std::invalid_argument("ChooseExecutionPerTask: candidate " + std::to_string(c) + " has " +
                                  std::to_string(rates[c].size()) + " tasks' rates, candidate 0 " +
                                  std::to_string(rates[0].size()));
  if (suite >= rates.size())
    throw std::invalid_argument("ChooseExecutionPerTask: suite choice " + std::to_string(suite) + " of " +
                                std::to_string(rates.size()) + " candidates");
  if (!(margin >= 0 && margin <= 1))
    throw std::invalid_argument("ChooseExecutionPerTask: margin must be in [0, 1], got " + std::to_string(margin));
  std::vector<size_t> pick(rates[0].size(), suite);
  for (size_t t = 0; t < pick.size(); ++t) {
    std::vector<double> column;
    for (const auto& row : rates) column.push_back(row[t]);
    const size_t best = ChooseExecution(column);
    if (column[best] - column[suite] > margin + 1e-9) pick[t] = best;  // 1e-9: rates are ratios of small counts
  }
  return pick;
}

namespace {

// The "execution" object of a checkpoint's metadata, or null.
nlohmann::json ExecutionRecord(const std::string& metadata) {
  const nlohmann::json m = nlohmann::json::parse(metadata, nullptr, /*allow_exceptions=*/false);
  if (!m.is_object()) return nullptr;
  const auto e = m.find("execution");
  if (e == m.end() || !e->is_object()) return nullptr;
  return *e;
}

std::optional<double> DecayOf(const nlohmann::json& record) {
  const auto d = record.find("ensemble_decay");
  if (d == record.end() || !d->is_number()) return std::nullopt;
  return d->get<double>();
}

}  // namespace

std::optional<double> AutoEnsembleDecay(const std::string& metadata) {
  const nlohmann::json e = ExecutionRecord(metadata);
  if (e.is_null()) return std::nullopt;
  return DecayOf(e);
}

bool HasExecutionRecord(const std::string& metadata) { return !ExecutionRecord(metadata).is_null(); }

std::optional<double> AutoEnsembleDecay(const std::string& metadata, const std::string& task) {
  const nlohmann::json e = ExecutionRecord(metadata);
  if (e.is_null()) return std::nullopt;
  const auto tasks = e.find("tasks");
  if (tasks != e.end() && tasks->is_object()) {
    const auto mine = tasks->find(task);
    if (mine != tasks->end() && mine->is_object()) return DecayOf(*mine);
  }
  return DecayOf(e);
}

}  // namespace evolve::cli
