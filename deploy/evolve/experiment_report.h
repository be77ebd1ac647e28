#pragma once
/// @file
/// The experiments' report (issue 17): docs/RESULTS.md made from the cells' result.json
/// files alone (small, committed), so running it again on the same results gives the same
/// file. Per experiment, a table of every (row, suite): the SFT success, the success after
/// TTT as mean ± sd over seeds with n and every run, the gain, the paper's figure beside it,
/// the CPU hours spent and the cells still to run; and gnuplot plots of the critic's mean
/// reward and of the audit's reward-hacking share against the TTT iteration.

#include <string>
#include <vector>

#include "coordinator/experiment_spec.h"

namespace evolve::cli {

/// Reads OUT/<experiment>/*/result.json of each spec, writes `md_path` and the plots into
/// `figures_dir` (linked from the text by `figures_link`, a path relative to md_path).
/// Throws std::runtime_error on an unreadable result or a failed plot.
void WriteExperimentReport(const std::vector<ExperimentSpec>& specs, const std::string& out, const std::string& md_path,
                           const std::string& figures_dir, const std::string& figures_link);

}  // namespace evolve::cli
