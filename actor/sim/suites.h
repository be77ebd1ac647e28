#pragma once
/// @file
/// The four benchmark suites (spatial, object, goal, long), ten tasks each, mirroring the
/// structure of LIBERO's suites with scenes built from primitives. Built once on first use;
/// the returned references live for the whole program and are safe to read from any thread.

#include <string>
#include <vector>

#include "actor/sim/task_spec.h"

namespace evolve {

/// All four suites, in the order spatial, object, goal, long.
const std::vector<SuiteSpec>& AllSuites();

/// The suite named `name`; throws std::invalid_argument naming the accepted suites.
const SuiteSpec& FindSuite(const std::string& name);

/// Task `index` of suite `suite`; throws std::invalid_argument with the accepted range.
const TaskSpec& FindTask(const std::string& suite, int index);

/// The decoy of a pick-and-place skill of `task`: the first other object of the scene of the
/// same kind as the one the skill moves (spatial: the other black bowl) that the task's plan
/// never moves, and that is neither the skill's target nor carrying the moved object; ""
/// when there is none or `skill` is not a pick-and-place. Moving it instead is the "wrong
/// object" failure.
std::string DecoyObject(const TaskSpec& task, const Skill& skill);

/// Whether some skill of `task` has a decoy (DecoyObject), so the wrong object can be made.
bool HasDecoy(const TaskSpec& task);

}  // namespace evolve
