// evolve sft: supervised finetuning of the VLA policy on demonstrations.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "actor/sim/suites.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "deploy/evolve/eval_execution.h"
#include "learner/nn/checkpoint.h"
#include "learner/sft_schedule.h"
#include "learner/sft_trainer.h"

namespace evolve::cli {
namespace {

// The suite every instruction of the data belongs to and the indices of its tasks there;
// nullptr where the data spans several suites or holds an instruction of none.
const SuiteSpec* SuiteOfInstructions(const std::vector<std::string>& instructions, std::vector<int>* tasks) {
  for (const SuiteSpec& suite : AllSuites()) {
    tasks->clear();
    for (const std::string& text : instructions)
      for (size_t t = 0; t < suite.tasks.size(); ++t)
        if (suite.tasks[t].instruction == text) tasks->push_back(static_cast<int>(t));
    if (tasks->size() == instructions.size()) {
      std::sort(tasks->begin(), tasks->end());
      return &suite;
    }
  }
  return nullptr;
}

// Runs `policy` with `evolve eval` on the first `trials` validation states of each of
// `tasks`, once per ExecutionCandidates() entry, and returns the "execution" record of
// eval_execution.h with the best over the suite and, with `per_task`, each task's best.
// The evaluation states play no part.
nlohmann::json ChooseExecutionOnValidation(const std::string& policy, const SuiteSpec& suite, const std::vector<int>& tasks,
                                           int trials, bool per_task, double margin, const std::string& prog) {
  std::string task_list;
  for (int t : tasks) task_list += (task_list.empty() ? "" : ",") + std::to_string(t);
  std::vector<double> success;
  std::vector<std::vector<double>> task_rates;  // [candidate][task, in the order of `tasks`]
  nlohmann::json rates = nlohmann::json::object();
  for (const Execution& mode : ExecutionCandidates()) {
    std::string word = ExecutionWord(mode), file_word = word;
    std::replace(file_word.begin(), file_word.end(), '/', '_');
    const std::string json = policy + ".execution_" + file_word + ".json", log = json + ".log";
    RunEvolveEval({"--policy", policy, "--suite", suite.name, "--tasks", task_list, "--states", "validation", "--trials",
                   std::to_string(trials), "--ensemble", EnsembleWord(mode.decay), "--execute",
                   std::to_string(mode.execute), "--json", json},
                  log, prog + ": choosing the execution: evaluation");
    std::ifstream in(json);
    const nlohmann::json result = nlohmann::json::parse(in);
    const double rate = result.at("success_rate").get<double>();
    std::filesystem::remove(json);
    std::filesystem::remove(log);
    success.push_back(rate);
    rates[word] = rate;
    std::map<std::string, double> by_name;
    for (const auto& t : result.at("tasks")) by_name[t.at("name").get<std::string>()] = t.at("success_rate").get<double>();
    task_rates.emplace_back();
    for (int t : tasks) {
      const auto it = by_name.find(suite.tasks[t].name);
      if (it == by_name.end())
        throw std::runtime_error(prog + ": choosing the execution: evolve eval reported no rate for task " + suite.tasks[t].name);
      task_rates.back().push_back(it->second);
    }
    std::printf("sft: validation states, %s: %.1f%%\n",
                (mode.decay ? "temporal ensembling " + ExecutionText(mode) : ExecutionText(mode)).c_str(), 100 * rate);
    std::fflush(stdout);
  }
  const size_t best_index = ChooseExecution(success);
  const Execution best = ExecutionCandidates()[best_index];
  auto decay_json = [](const Execution& e) { return e.decay ? nlohmann::json(*e.decay) : nlohmann::json(nullptr); };
  nlohmann::json record = {{"ensemble_decay", decay_json(best)}, {"execute_steps", best.execute}, {"states", "validation"},
                           {"trials_per_task", trials}, {"success", rates}};
  if (per_task) {
    const std::vector<size_t> choice = ChooseExecutionPerTask(task_rates, best_index, margin);
    nlohmann::json by_task = nlohmann::json::object();
    std::string line;
    for (size_t i = 0; i < tasks.size(); ++i) {
      const Execution& mode = ExecutionCandidates()[choice[i]];
      nlohmann::json task_success = nlohmann::json::object();
      for (size_t c = 0; c < ExecutionCandidates().size(); ++c) task_success[ExecutionWord(ExecutionCandidates()[c])] = task_rates[c][i];
      by_task[suite.tasks[tasks[i]].name] = {
          {"ensemble_decay", decay_json(mode)}, {"execute_steps", mode.execute}, {"success", task_success}};
      line += (i ? "; " : "") + std::to_string(tasks[i]) + " " + ExecutionText(mode);
    }
    record["tasks"] = by_task;
    record["task_margin"] = margin;
    std::printf("sft: evolve eval runs each task as chosen on %d validation states per task (tasks %s; over the suite "
                "the best is %s, and a task runs another mode where that beats it there by more than %s)\n",
                trials, line.c_str(), ExecutionText(best).c_str(), DefaultText(margin).c_str());
    std::fflush(stdout);
  } else {
    std::printf("sft: evolve eval runs it with %s by default (chosen on %d validation states per task)\n",
                best.decay ? ("temporal ensembling, " + ExecutionText(best)).c_str() : ExecutionText(best).c_str(), trials);
  }
  return record;
}

}  // namespace

int Sft(int argc, char** argv) {
  const std::string prog = "evolve sft";
  FlagParser flags(prog, "Supervised finetuning of the VLA policy on demonstrations (cross-entropy on action tokens).");
  flags.Add("data", "", "demonstration files (HDF5), comma-separated", true);
  flags.Add("demos-per-task", "0", "demonstrations kept per task and file (0: all; 1: the 1-demo setting)");
  flags.Add("out", "", "output policy checkpoint", true);
  AddTrainingFlags(&flags, "auto");
  AddPolicyShapeFlags(&flags, /*auto_hidden=*/true);
  flags.Add("smooth-bins", DefaultText(SftOptions().smooth_bins),
            "Gaussian smoothing of the action targets, in bins, [0, 32] (0: one-hot)");
  flags.Add("ema", DefaultText(SftOptions().ema),
            "decay of the moving average of the weights that is saved, [0, 1) (0: the last iterate)");
  flags.Add("labels", "auto",
            "action targets: expert (the scripted expert's commands before execution noise), executed, or auto "
            "(expert where recorded)");
  flags.Add("execution-trials", "50",
            "after training, validation init states per task (evolve eval --states validation, never the evaluation "
            "states) on which the policy runs whole chunks, temporal ensembling at D = 0, 0.5 and 1, and whole chunks "
            "executing 4 of their 8 steps; what is "
            "best is recorded in the checkpoint and is how evolve eval runs it by default, [0, 50] (0: no choice, "
            "whole chunks; data of several suites makes none either)");
  flags.Add("execution-choice", "task",
            "task: each task runs the mode that succeeds most on its own validation states where that beats the "
            "suite's best there by more than --execution-margin, else the suite's best (tasks differ: the 50-demo "
            "long policy's task 4 succeeds most in whole chunks, its task 6 with ensembling); suite: every task "
            "the suite's best");
  flags.Add("execution-margin", "0",
            "with --execution-choice task: how much more validation success, [0, 1], a task's own best needs to "
            "replace the suite's choice there (0: any more)");
  if (!flags.Parse(argc, argv)) return 0;
  const std::string out = flags.Get("out");
  CheckOutputPath(out, ".ckpt", prog);
  const TrainingFlags t = ReadTrainingFlags(flags, /*auto_steps=*/true);
  SftOptions o;
  o.steps = t.steps;
  o.batch = t.batch;
  o.lr = t.lr;
  o.threads = t.threads;
  o.seed = t.seed;
  o.smooth_bins = static_cast<float>(flags.GetDouble("smooth-bins", 0, 32));
  o.ema = static_cast<float>(flags.GetDouble("ema", 0, 0.99999));
  const int demos_per_task = static_cast<int>(flags.GetInt("demos-per-task", 0, 100000));
  const int execution_trials = static_cast<int>(flags.GetInt("execution-trials", 0, 50));
  const std::string execution_choice = flags.Get("execution-choice");
  if (execution_choice != "task" && execution_choice != "suite")
    throw UsageError(prog + ": --execution-choice must be task or suite, got '" + execution_choice + "'");
  const double execution_margin = flags.GetDouble("execution-margin", 0, 1);
  VlaPolicy::Config pc = ReadPolicyShapeFlags(flags, /*auto_hidden=*/true);

  ActionLabels labels;
  try {
    labels = ParseActionLabels(flags.Get("labels"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(prog + ": --labels: " + e.what());
  }
  const auto paths = SplitList(flags.Get("data"));
  SftDataset data;
  try {
    data.Load(paths, demos_per_task, pc.image, "", labels);
  } catch (const std::runtime_error& e) {
    throw UsageError(prog + ": --data: " + e.what());
  } catch (const std::invalid_argument& e) {  // the frames' size is not a multiple of --image
    throw UsageError(prog + ": --image " + std::to_string(pc.image) + ": " + e.what() +
                     "; the demonstrations' frames are averaged down to it");
  }
  if (data.frames().empty()) throw UsageError(prog + ": --data: no frames in " + flags.Get("data"));
  // Length and width from the data unless given (learner/sft_schedule.h: the README's figures).
  const double frames_per_task = static_cast<double>(data.frames().size()) / std::max<size_t>(1, data.instruction_tokens().size());
  const SftSchedule schedule = ChooseSftSchedule(frames_per_task);
  if (o.steps == 0) o.steps = schedule.steps;
  if (pc.hidden == 0) pc.hidden = schedule.hidden;
  std::printf("sft: %s; this run: %d steps, hidden %d\n", schedule.Describe(frames_per_task).c_str(), o.steps, pc.hidden);
  VlaPolicy policy(pc);
  std::printf("sft: %d demonstrations (%d labelled by the expert's commands, %d by executed actions), %zu frames, "
              "policy %d parameters\n",
              data.num_demos(), data.num_expert_labelled(), data.num_demos() - data.num_expert_labelled(),
              data.frames().size(), policy.num_params());
  nn::Vec params;
  policy.Init(&params, o.seed);
  SftTrainer trainer(policy, data, o);
  ProgressBar bar("sft", o.steps);
  const float final_loss = trainer.Train(&params, SmoothedLossProgress(&bar, "loss"));
  bar.Finish();
  nlohmann::json meta = {{"kind", "policy"}, {"data", paths}, {"demos_per_task", demos_per_task},
                         {"demos", data.num_demos()}, {"frames", data.frames().size()}, {"steps", o.steps},
                         {"batch", o.batch}, {"lr", o.lr}, {"seed", o.seed}, {"final_loss", final_loss},
                         {"hidden", pc.hidden}, {"views", pc.views}, {"depth", pc.depth}, {"smooth_bins", o.smooth_bins}, {"ema", o.ema},
                         {"labels", flags.Get("labels")}, {"expert_labelled_demos", data.num_expert_labelled()},
                         {"weight_version", 0}};
  if (pc.bigrams) meta["bigrams"] = pc.bigrams;  // absent when off: a default run's checkpoint keeps its bytes
  std::string error;
  std::printf("sft: final loss %.4f, %.0f samples/s on %d threads\n", final_loss, trainer.samples_per_second(), o.threads);
  std::vector<int> tasks;
  const SuiteSpec* suite = execution_trials > 0 ? SuiteOfInstructions(data.instructions(), &tasks) : nullptr;
  if (suite) {
    // The policy as trained, under a temporary name, for the evaluations of the choice; the
    // checkpoint under --out appears only with its choice recorded.
    const std::string trial = PartialPath(out);
    if (!nn::SaveCheckpoint(trial, {policy.architecture(), params, {}, meta.dump()}, &error)) throw std::runtime_error(error);
    try {
      meta["execution"] = ChooseExecutionOnValidation(trial, *suite, tasks, execution_trials, execution_choice == "task",
                                                      execution_margin, prog);
    } catch (...) {
      std::filesystem::remove(trial);
      throw;
    }
    std::filesystem::remove(trial);
  } else if (execution_trials > 0) {
    std::printf("sft: the data's instructions are not those of one suite: no execution chosen (evolve eval runs whole chunks)\n");
  }
  if (!nn::SaveCheckpoint(out, {policy.architecture(), params, {}, meta.dump()}, &error)) throw std::runtime_error(error);
  std::printf("sft: wrote %s\n", out.c_str());
  return 0;
}

}  // namespace evolve::cli
