#include "actor/sim/goal_oracle.h"

#include <atomic>
#include <cmath>
#include <stdexcept>

namespace evolve {
namespace {
std::atomic<long> g_oracle_calls{0};
}  // namespace

long OracleCalls() { return g_oracle_calls.load(); }

std::string DescribePredicate(const Predicate& p) {
  switch (p.kind) {
    case PredicateKind::kOn: return "On(" + p.a + ", " + p.b + ")";
    case PredicateKind::kIn: return "In(" + p.a + ", " + p.b + ")";
    case PredicateKind::kOpen: return "Open(" + p.a + ")";
    case PredicateKind::kClosed: return "Closed(" + p.a + ")";
    case PredicateKind::kTurnedOn: return "TurnedOn(" + p.a + ")";
    case PredicateKind::kInRegion: return "InRegion(" + p.a + ", " + p.b + ")";
  }
  return "?";
}

bool PredicateHolds(const Predicate& p, const SimEnv& env) {
  g_oracle_calls.fetch_add(1, std::memory_order_relaxed);
  switch (p.kind) {
    case PredicateKind::kOn: {
      const auto a = env.BodyPos(p.a), h = env.ObjectHalf(p.a);
      const auto s = env.SitePos(p.b), sh = env.SiteHalf(p.b);
      const double bottom = a[2] - h[2];
      return std::abs(a[0] - s[0]) <= sh[0] + 0.005 && std::abs(a[1] - s[1]) <= sh[1] + 0.005 &&
             bottom >= s[2] - 0.015 && bottom <= s[2] + 0.025;
    }
    case PredicateKind::kIn: {  // centre inside the interior's footprint, bottom inside its volume
      const auto a = env.BodyPos(p.a), h = env.ObjectHalf(p.a);
      const auto s = env.SitePos(p.b), sh = env.SiteHalf(p.b);
      const double bottom = a[2] - h[2];
      return std::abs(a[0] - s[0]) <= sh[0] && std::abs(a[1] - s[1]) <= sh[1] &&
             bottom >= s[2] - sh[2] - 0.01 && bottom <= s[2] + sh[2];
    }
    case PredicateKind::kOpen: return env.JointPos(p.a) >= kDrawerOpen;
    case PredicateKind::kClosed: return env.JointPos(p.a) <= kDrawerClosed;
    case PredicateKind::kTurnedOn: return env.JointPos(p.a + "_switch") > kStoveOnAngle;
    case PredicateKind::kInRegion: {
      const auto a = env.BodyPos(p.a), b = env.BodyPos(p.b);
      return std::abs(a[0] - b[0] - p.offset[0]) <= p.half[0] &&
             std::abs(a[1] - b[1] - p.offset[1]) <= p.half[1] && a[2] < 0.1;
    }
  }
  throw std::logic_error("unknown predicate kind");
}

bool TaskSucceeded(const SimEnv& env) {
  if (env.unstable()) return false;
  for (const auto& p : env.task().goal)
    if (!PredicateHolds(p, env)) return false;
  return true;
}

unsigned GoalHeldMask(const SimEnv& env) {
  const auto& goal = env.task().goal;
  unsigned mask = 0;
  for (size_t g = 0; g < goal.size(); ++g)
    if (PredicateHolds(goal[g], env)) mask |= 1u << g;
  return mask;
}

double GoalProgress(const SimEnv& env) {
  if (TaskSucceeded(env)) return 1.0;
  int holding = 0;
  for (const auto& p : env.task().goal) holding += PredicateHolds(p, env);
  return env.task().goal.empty() ? 0.0 : static_cast<double>(holding) / env.task().goal.size();
}

}  // namespace evolve
