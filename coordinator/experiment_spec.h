#pragma once
/// @file
/// ExperimentSpec: one of the paper's experiments (issue 17) as plain data: a list of
/// cells, each a TTT run (suite, SFT setting, reward, horizon schedule, seed) whose result
/// is the SFT policy's success before and after, and the paper's figures to read them
/// against. The six built-in experiments are the paper's tables; a JSON file describes any
/// other (the tests' tiny one). The runner (`evolve experiment`) turns a spec into runs;
/// this file knows nothing of processes or files. Plain data; any thread.

#include <map>
#include <string>
#include <vector>

namespace evolve {

struct ExperimentCell {
  std::string row;           ///< the table row it belongs to, e.g. "SFT + TTT" or "uniform-4"
  std::string suite;         ///< where TTT runs and the policy is evaluated
  std::string sft_suite;     ///< the demonstrations the policy learned from (crosstask: long)
  std::string critic_suite;  ///< the demonstrations the critic learned from
  int demos_per_task = 1;    ///< SFT demonstrations per task: 1 (oneshot) or 50
  std::string reward = "interval";
  bool horizon_stages = true;  ///< progressive horizon (false: every rollout may run the full horizon)
  int seed = 0;                ///< the TTT seed
  /// A file-name-safe id, unique within an experiment, e.g. "object_1demo_interval_s0".
  std::string Id() const;
};

struct ExperimentSpec {
  std::string name, title;
  std::vector<ExperimentCell> cells;
  /// The paper's figure for a (row, suite), e.g. {"SFT + TTT|object", "40.1 -> 70.0"}.
  std::map<std::string, std::string> paper;
  /// Also score the critic's strategies on the suite's validation set (critic calls, F1).
  bool critic_eval = false;
  // Scale: the settings of the README's figures unless a spec file shrinks them.
  int record_per_task = 0;        ///< demonstrations recorded per task (0: 10 for 1-demo SFT, else demos_per_task)
  int sft_steps = 0;              ///< 0: evolve sft's own choice from the data
  /// evolve sft --hidden; 0: the width every table was made with (256 for long from 50
  /// demonstrations per task, 128 otherwise). Another width names its policy `..._hH`.
  int sft_hidden = 0;
  int critic_steps = 2000;        ///< evolve critic-train --steps
  int critic_failures_per_task = -1;  ///< -1: critic-train's default
  /// Critics of the cell's ensemble (TttConfig::critic_ensemble combines them): the first is
  /// the one every cell shares; member k >= 1 is trained with --seed k --failure-seed k.
  int critic_members = 1;
  /// Rollouts per task of the cell's own SFT policy (sampled, critic init states, labelled
  /// offline by goal predicates) added to every member's training data; 0: none.
  int critic_policy_rollouts = 0;
  /// Steps each of those rollouts that succeeded is held still after it finishes, labelled
  /// finished (critic-train --policy-success-hold; named _hold<N> in the critic's file); 0: none.
  int critic_policy_success_hold = 0;
  /// Temperature those rollouts are sampled at (critic-train --policy-temperature; named
  /// _T<t> in the critic's file), e.g. the TTT run's own; negative: critic-train's default.
  double critic_policy_temperature = -1;
  /// evolve critic-train --failure-fraction; negative: its default.
  double critic_failure_fraction = -1;
  /// evolve critic-train --mismatch-fraction (pairs under another task's instruction, label
  /// 0; named _mm<f> in the critic's file); negative: its default (none).
  double critic_mismatch_fraction = -1;
  /// critic-train --wrong-object (named _wo in the critic's file), and critic-eval's set too.
  bool critic_wrong_object = false;
  /// critic-train --image (the critic's input size, named _i<N> in the critic's file); 0:
  /// its default (64).
  int critic_image = 0;
  int trials = 50;                ///< evaluation trials per task
  int actors = 3, critics = 2;
  /// Extra keys of the TTT configuration (JSON object text), e.g. iterations or tasks.
  std::string ttt_overrides = "{}";
  /// An experiment in the same OUT whose finished cells this one continues to more
  /// iterations: a cell whose run is that experiment's same cell's but for a larger
  /// `iterations` starts from a copy of its run directory (`evolve ttt --resume`), so the
  /// first part is not run again; "" (the default): every run starts from the beginning.
  std::string continues;

  /// Demonstrations recorded for a cell's SFT setting.
  int RecordPerTask(const ExperimentCell& c) const;
};

/// sft50, oneshot, crosstask, sampling, horizon, oracle: the paper's tables, three TTT seeds
/// per cell.
const std::vector<ExperimentSpec>& BuiltinExperiments();

/// Reads an experiment from JSON text (`source` names it in errors). Keys: name, title,
/// cells (each suite and optional row, sft_suite, critic_suite, demos_per_task, reward,
/// horizon_stages, seed), seeds (copies every cell for each), paper, critic_eval,
/// record_per_task, sft_steps, sft_hidden [0, 4096], critic_steps, critic_failures_per_task, critic_members [1, 4],
/// critic_policy_rollouts [0, 1000], critic_policy_success_hold [0, 64] and
/// critic_policy_temperature (0, 10] (both with policy rollouts), critic_failure_fraction [0, 0.9],
/// critic_mismatch_fraction [0, 0.5] (with the failure fraction below 0.95), critic_wrong_object,
/// critic_image (32, 64 or 128), trials, actors, critics, ttt (an object of TTT configuration keys), continues (an
/// experiment name, not this one's). Returns false with the reason in
/// *error (the key, what it held and what is accepted).
bool ParseExperimentSpec(const std::string& text, const std::string& source, ExperimentSpec* spec, std::string* error);

/// "0,1,2" or "0-2" into seeds; false with the reason for anything else.
bool ParseSeedList(const std::string& text, std::vector<int>* seeds, std::string* error);

}  // namespace evolve
