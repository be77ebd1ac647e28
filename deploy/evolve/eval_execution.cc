#include "deploy/evolve/eval_execution.h"

#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace evolve::cli {

const std::vector<Execution>& ExecutionCandidates() {
  static const std::vector<Execution> candidates = {{std::nullopt, 8}, {0.0, 1}, {0.5, 1}, {1.0, 1}, {std::nullopt, 4}};
  return candidates;
}

std::string EnsembleWord(const std::optional<double>& decay) {
  if (!decay) return "off";
  std::ostringstream os;
  os << *decay;  // shortest form: 0, 0.5, 1
  return os.str();
}

int DefaultExecuteSteps(const std::optional<double>& decay) { return decay ? 1 : 8; }

std::string ExecutionWord(const Execution& execution) {
  return EnsembleWord(execution.decay) +
         (execution.execute == DefaultExecuteSteps(execution.decay) ? "" : "/" + std::to_string(execution.execute));
}

std::string ExecutionText(const Execution& e) {
  const bool plain = e.execute == DefaultExecuteSteps(e.decay);
  if (e.decay) return "D = " + EnsembleWord(e.decay) + (plain ? "" : ", every " + std::to_string(e.execute) + " steps");
  return "whole chunks" + (plain ? std::string() : ", " + std::to_string(e.execute) + " of 8 steps");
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

Execution ExecutionOf(const nlohmann::json& record) {
  Execution e;
  const auto d = record.find("ensemble_decay");
  if (d != record.end() && d->is_number()) e.decay = d->get<double>();
  e.execute = DefaultExecuteSteps(e.decay);
  const auto k = record.find("execute_steps");
  if (k != record.end() && k->is_number_integer() && k->get<int>() >= 1 && k->get<int>() <= 8) e.execute = k->get<int>();
  return e;
}

}  // namespace

Execution AutoExecution(const std::string& metadata) {
  const nlohmann::json e = ExecutionRecord(metadata);
  if (e.is_null()) return Execution();
  return ExecutionOf(e);
}

bool HasExecutionRecord(const std::string& metadata) { return !ExecutionRecord(metadata).is_null(); }

Execution AutoExecution(const std::string& metadata, const std::string& task) {
  const nlohmann::json e = ExecutionRecord(metadata);
  if (e.is_null()) return Execution();
  const auto tasks = e.find("tasks");
  if (tasks != e.end() && tasks->is_object()) {
    const auto mine = tasks->find(task);
    if (mine != tasks->end() && mine->is_object()) return ExecutionOf(*mine);
  }
  return ExecutionOf(e);
}

}  // namespace evolve::cli
