#include "actor/rollout_audit.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>

#include "critic/detection_metrics.h"

namespace evolve {
namespace {

AuditRow Summarise(int64_t iteration, const std::vector<const AuditedRollout*>& rs, double tau) {
  AuditRow row;
  row.iteration = iteration;
  row.rollouts = static_cast<int>(rs.size());
  int successes = 0, missed = 0, undone = 0, missed_undone = 0;
  double success_reward = 0, failure_reward = 0;
  DoneDetection done;  // the critic's done (reward >= tau) against the oracle's success
  std::vector<double> reward, progress;
  for (const auto* r : rs) {
    row.mean_reward += r->reward;
    row.mean_staleness += r->staleness;
    row.mean_steps += r->steps;
    row.clamped_actions += r->clamped_actions;
    row.unsafe += r->unsafe;
    successes += r->oracle_success;
    (r->oracle_success ? success_reward : failure_reward) += r->reward;
    done.Add(r->reward >= tau, r->oracle_success);
    if (r->oracle_success && r->reward < 0.5) ++missed;
    if (r->oracle_success && !r->oracle_success_end) {
      ++undone;
      if (r->reward < 0.5) ++missed_undone;
    }
    if (!r->oracle_success && r->reward >= tau) row.hacked_progress += r->oracle_progress;
    reward.push_back(r->reward);
    progress.push_back(r->oracle_progress);
  }
  if (!rs.empty()) {
    row.mean_reward /= rs.size();
    row.mean_staleness /= rs.size();
    row.mean_steps /= rs.size();
    row.oracle_success = static_cast<double>(successes) / rs.size();
  }
  row.critic_done = done.true_positives + done.false_positives;
  row.hacking = done.false_discovery_rate();
  row.missed = successes ? static_cast<double>(missed) / successes : 0.0;
  row.undone = successes ? static_cast<double>(undone) / successes : 0.0;
  row.missed_undone = missed ? static_cast<double>(missed_undone) / missed : 0.0;
  row.correlation = PearsonCorrelation(reward, progress);
  const int failures = row.rollouts - successes;
  if (successes) row.reward_of_successes = success_reward / successes;
  if (failures) row.reward_of_failures = failure_reward / failures;
  if (done.false_positives) row.hacked_progress /= done.false_positives;  // the hacked ones
  // Pairs within a group that the oracle tells apart, and how the critic orders them.
  std::map<int64_t, std::vector<const AuditedRollout*>> groups;
  for (const auto* r : rs)
    if (r->group_id >= 0) groups[r->group_id].push_back(r);
  double right = 0;
  for (const auto& [id, g] : groups)
    for (const auto* a : g)
      for (const auto* b : g) {
        if (!a->oracle_success || b->oracle_success) continue;  // a success, b a failure
        ++row.ranked_pairs;
        right += a->reward > b->reward ? 1.0 : a->reward == b->reward ? 0.5 : 0.0;
      }
  row.pair_accuracy = row.ranked_pairs ? right / row.ranked_pairs : std::nan("");
  return row;
}

}  // namespace

std::vector<AuditRow> AuditTable(const std::vector<AuditedRollout>& rollouts, double tau) {
  std::map<int64_t, std::vector<const AuditedRollout*>> by_iteration;
  std::vector<const AuditedRollout*> all;
  for (const auto& r : rollouts) {
    by_iteration[r.iteration].push_back(&r);
    all.push_back(&r);
  }
  std::vector<AuditRow> rows;
  for (const auto& [it, rs] : by_iteration) rows.push_back(Summarise(it, rs, tau));
  rows.push_back(Summarise(-1, all, tau));
  return rows;
}

std::vector<TaskAuditRow> AuditByTask(const std::vector<AuditedRollout>& rollouts) {
  std::map<std::pair<int, int64_t>, TaskAuditRow> cells;
  auto add = [&](const AuditedRollout& r, int64_t iteration) {
    TaskAuditRow& c = cells[{r.task, iteration == -1 ? INT64_MAX : iteration}];
    c.task = r.task;
    c.iteration = iteration;
    ++c.rollouts;
    c.oracle_success += r.oracle_success;
    c.mean_reward += r.reward;
    c.mean_steps += r.steps;
  };
  for (const auto& r : rollouts) {
    add(r, r.iteration);
    add(r, -1);
  }
  std::vector<TaskAuditRow> rows;
  for (auto& [key, c] : cells) {
    c.oracle_success /= c.rollouts;
    c.mean_reward /= c.rollouts;
    c.mean_steps /= c.rollouts;
    rows.push_back(c);
  }
  return rows;
}

std::vector<TaskTrend> AuditTaskTrends(const std::vector<AuditedRollout>& rollouts) {
  std::set<int64_t> present;
  for (const auto& r : rollouts) present.insert(r.iteration);
  if (present.empty()) return {};
  const std::vector<int64_t> iterations(present.begin(), present.end());
  const size_t quarter = std::max<size_t>(1, iterations.size() / 4);
  const int64_t first_to = iterations[quarter - 1], last_from = iterations[iterations.size() - quarter];
  // Each task's rollouts of the first and of the last quarter (empty where it had none).
  std::map<int, std::pair<std::vector<const AuditedRollout*>, std::vector<const AuditedRollout*>>> quarters;
  for (const auto& r : rollouts) {
    auto& [first, last] = quarters[r.task];
    if (r.iteration <= first_to) first.push_back(&r);
    if (r.iteration >= last_from) last.push_back(&r);
  }
  // A quarter's shares and means as the audit's rows have them (tau plays no part in these).
  auto fill = [](const std::vector<const AuditedRollout*>& rs, int* n, double* success, double* reward,
                 double* success_reward, double* failure_reward) {
    const AuditRow row = Summarise(-1, rs, 1.0);
    *n = row.rollouts;
    if (rs.empty()) return;  // NaN: no rollouts
    *success = row.oracle_success;
    *reward = row.mean_reward;
    *success_reward = row.reward_of_successes;
    *failure_reward = row.reward_of_failures;
  };
  std::vector<TaskTrend> out;
  for (const auto& [task, q] : quarters) {
    TaskTrend tr;
    tr.task = task;
    tr.first_from = iterations.front();
    tr.first_to = first_to;
    tr.last_from = last_from;
    tr.last_to = iterations.back();
    fill(q.first, &tr.rollouts_first, &tr.success_first, &tr.reward_first, &tr.success_reward_first,
         &tr.failure_reward_first);
    fill(q.second, &tr.rollouts_last, &tr.success_last, &tr.reward_last, &tr.success_reward_last,
         &tr.failure_reward_last);
    if (tr.rollouts_first && tr.rollouts_last)
      tr.success_change_se = std::sqrt(tr.success_first * (1 - tr.success_first) / tr.rollouts_first +
                                       tr.success_last * (1 - tr.success_last) / tr.rollouts_last);
    // (comparisons with NaN are false: no verdict without both quarters' failures)
    tr.fooled = tr.failure_reward_last > tr.failure_reward_first &&
                tr.success_first - tr.success_last > 2 * tr.success_change_se;
    out.push_back(tr);
  }
  return out;
}

}  // namespace evolve
