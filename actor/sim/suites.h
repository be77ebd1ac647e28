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

}  // namespace evolve
