#pragma once
/// @file
/// ExperimentRunner: turns an ExperimentSpec's cells into runs of the evolve commands, each
/// its own process: demonstrations, SFT, the SFT evaluation, the critic (and its
/// validation), the distributed TTT run, its audit. Everything a cell needs that other cells
/// share (demonstrations, policies, critics, evaluations) lives in OUT/shared/<scale>/ and is
/// made once, under a file lock, so Slurm jobs of one experiment can run side by side; a
/// cell's own files live in OUT/<experiment>/<cell id>/. Every output is written under a
/// partial name and renamed when its command exits 0, so a stage whose output exists is
/// done: a cell cut off anywhere goes on where it stopped (its TTT run with --resume), and a
/// cell whose result.json exists is not run again. A cell whose TTT run is the same run as
/// a finished cell of another experiment in OUT (the same configuration, policy, critics and
/// evaluation: its `run_key`) takes that cell's figures instead of running it again, and
/// says so (`reused_from`). A spec that `continues` another experiment starts each cell whose
/// run is that experiment's same cell's with fewer iterations from a copy of its run
/// directory, and says so (`continued_from`). One thread.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coordinator/experiment_spec.h"

namespace evolve::cli {

class ExperimentRunner {
 public:
  /// `evolve` is the path of the evolve binary the stages run.
  ExperimentRunner(const ExperimentSpec& spec, std::string out, std::string evolve);

  /// Refuses (std::invalid_argument) an OUT/<experiment> that holds cells of another
  /// experiment of the same name (its manifest lists cells this spec does not have), and
  /// otherwise writes the manifest.
  void CheckAndWriteManifest() const;
  std::string CellDir(const ExperimentCell& c) const;
  std::string ResultPath(const ExperimentCell& c) const { return CellDir(c) + "/result.json"; }
  bool CellDone(const ExperimentCell& c) const;
  /// Runs what is not done of one cell and writes its result.json. `stage` is told each
  /// stage as it starts. Throws std::runtime_error naming the stage and its log when one
  /// fails, or when a stop signal arrives (the stage's processes are stopped first).
  void RunCell(const ExperimentCell& c, const std::function<void(const std::string& stage)>& stage);

 private:
  std::string Shared() const;
  // The "<experiment>/<cell>" of a finished cell of another experiment in out_ whose run_key
  // is `run_key`, with its result in `*result`; "" when there is none.
  std::string FindSameRun(const nlohmann::json& run_key, nlohmann::json* result) const;
  // With spec_.continues: copies that experiment's finished run of the same cell into `run`
  // (its end's evaluation retired, continued_from.json written in the cell) when its run_key
  // is `run_key` but for fewer iterations; throws std::runtime_error naming what differs when
  // it is another run; nothing (the cell runs from the start) when that cell is not finished.
  void CopyRunToContinue(const ExperimentCell& c, const nlohmann::json& run_key, const std::string& run);
  // The figures of a finished TTT run: the evaluations before and after, rewards and audit.
  nlohmann::json RunResult(const ExperimentCell& c, const std::string& run, const std::string& eval_before,
                           const std::string& audit_path) const;
  // Runs argv (output to `log`) unless `output` exists; the command writes `partial`, renamed
  // to `output` when it exits 0. Shared outputs are made under a lock.
  void Stage(const std::string& name, const std::string& output, const std::string& partial,
             const std::vector<std::string>& argv, const std::string& log, bool shared);

  const ExperimentSpec& spec_;
  std::string out_, evolve_;
  std::function<void(const std::string&)> on_stage_;
  std::vector<std::string> commands_;
  std::string stages_log_;  // the cell's stages.jsonl: each stage of every attempt, its CPU seconds
  double cpu_s_ = 0;
};

}  // namespace evolve::cli
