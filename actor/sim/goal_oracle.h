#pragma once
/// @file
/// The oracle: goal predicates (On, In, Open, Closed, TurnedOn, InRegion) evaluated on the
/// simulator state, and task success as their conjunction. Used for evaluation, labelling
/// validation sets and the oracle-reward baseline only, never as a test-time-training
/// reward. Stateless; call from the thread that owns the SimEnv.

#include <string>

#include "actor/sim/sim_env.h"
#include "actor/sim/task_spec.h"

namespace evolve {

/// True when `p` holds in the current state of `env`.
bool PredicateHolds(const Predicate& p, const SimEnv& env);

/// A predicate as text for reports, e.g. "In(alphabet_soup, basket_interior)".
std::string DescribePredicate(const Predicate& p);

/// True when every predicate of the task's goal holds.
bool TaskSucceeded(const SimEnv& env);

/// Which of the goal's predicates hold: bit g is set when goal[g] does.
unsigned GoalHeldMask(const SimEnv& env);

/// The fraction of the goal's predicates that hold, in [0, 1] (1 exactly on success).
double GoalProgress(const SimEnv& env);

/// How many times the oracle has been consulted in this process (any thread). Tests use it
/// to prove that test-time-training rewards never read the simulator's success.
long OracleCalls();

}  // namespace evolve
