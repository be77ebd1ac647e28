#include "actor/rollout_audit.h"

#include <cmath>
#include <map>

namespace evolve {
namespace {

AuditRow Summarise(int64_t iteration, const std::vector<const AuditedRollout*>& rs, double tau) {
  AuditRow row;
  row.iteration = iteration;
  row.rollouts = static_cast<int>(rs.size());
  int successes = 0, hacked = 0, missed = 0;
  std::vector<double> reward, progress;
  for (const auto* r : rs) {
    row.mean_reward += r->reward;
    row.mean_staleness += r->staleness;
    row.mean_steps += r->steps;
    row.clamped_actions += r->clamped_actions;
    row.unsafe += r->unsafe;
    successes += r->oracle_success;
    if (r->reward >= tau) {
      ++row.critic_done;
      hacked += !r->oracle_success;
    }
    if (r->oracle_success && r->reward < 0.5) ++missed;
    reward.push_back(r->reward);
    progress.push_back(r->oracle_progress);
  }
  if (!rs.empty()) {
    row.mean_reward /= rs.size();
    row.mean_staleness /= rs.size();
    row.mean_steps /= rs.size();
    row.oracle_success = static_cast<double>(successes) / rs.size();
  }
  row.hacking = row.critic_done ? static_cast<double>(hacked) / row.critic_done : 0.0;
  row.missed = successes ? static_cast<double>(missed) / successes : 0.0;
  row.correlation = PearsonCorrelation(reward, progress);
  return row;
}

}  // namespace

double PearsonCorrelation(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return 0.0;
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= n;
  mb /= n;
  double cov = 0, va = 0, vb = 0;
  for (size_t i = 0; i < n; ++i) {
    cov += (a[i] - ma) * (b[i] - mb);
    va += (a[i] - ma) * (a[i] - ma);
    vb += (b[i] - mb) * (b[i] - mb);
  }
  return va > 0 && vb > 0 ? cov / std::sqrt(va * vb) : 0.0;
}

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

}  // namespace evolve
