#pragma once
/// @file
/// CoordinatorState: the persistence of a RunPlan, apart from the plan itself (as LevelDB
/// keeps VersionEdit apart from VersionSet). coordinator_state.json in the run directory
/// holds the run id, the plan's counters, the iterations in flight with their slots and
/// metrics so far, and their groups; it is written atomically (nn::AtomicWriteFile) and only
/// when it changed. Loading restores a fresh plan from it and closes the iterations whose
/// line metrics.jsonl already holds (the stop came between the two writes); the jobs of
/// unfinished groups are handed out again. Not thread-safe: the coordinator's thread.

#include <nlohmann/json.hpp>

#include <string>

#include "coordinator/run_plan.h"

namespace evolve {

class CoordinatorState {
 public:
  /// `out_dir` "" : nothing is written or read.
  explicit CoordinatorState(std::string out_dir) : out_dir_(std::move(out_dir)) {}

  /// The plan as JSON.
  static nlohmann::json Encode(const RunPlan& plan);
  /// Restores `plan` (freshly constructed, same configuration) from `state`. Returns false
  /// with `*error` (naming `where`) when the state is malformed or of another run.
  static bool Decode(const nlohmann::json& state, const std::string& where, RunPlan* plan, std::string* error);
  /// Closes the iterations listed in metrics.jsonl text (a line cut short ends the list).
  static void CloseReported(const std::string& metrics_text, RunPlan* plan);

  /// Writes coordinator_state.json when the plan changed since the last write. Returns
  /// false with `*error` when the write failed (the previous file is left intact).
  bool Save(const RunPlan& plan, std::string* error);
  /// Reads coordinator_state.json and metrics.jsonl into `plan`. False with `*error`.
  bool Load(RunPlan* plan, std::string* error);
  std::string path() const { return out_dir_ + "/coordinator_state.json"; }
  long writes() const { return writes_; }

 private:
  std::string out_dir_;
  std::string last_;  ///< the text last written
  long writes_ = 0;
};

}  // namespace evolve
