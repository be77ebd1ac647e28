// evolve sft: supervised finetuning of the VLA policy on demonstrations.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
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
// eval_execution.h with the best. The evaluation states play no part.
nlohmann::json ChooseExecutionOnValidation(const std::string& policy, const SuiteSpec& suite, const std::vector<int>& tasks,
                                           int trials, const std::string& prog) {
  std::string task_list;
  for (int t : tasks) task_list += (task_list.empty() ? "" : ",") + std::to_string(t);
  std::vector<double> success;
  nlohmann::json rates = nlohmann::json::object();
  for (const std::optional<double>& decay : ExecutionCandidates()) {
    const std::string word = ExecutionWord(decay), json = policy + ".execution_" + word + ".json", log = json + ".log";
    RunEvolveEval({"--policy", policy, "--suite", suite.name, "--tasks", task_list, "--states", "validation", "--trials",
                   std::to_string(trials), "--ensemble", word, "--json", json},
                  log, prog + ": choosing the execution: evaluation");
    std::ifstream in(json);
    const double rate = nlohmann::json::parse(in).at("success_rate").get<double>();
    std::filesystem::remove(json);
    std::filesystem::remove(log);
    success.push_back(rate);
    rates[word] = rate;
    std::printf("sft: validation states, %s: %.1f%%\n", decay ? ("temporal ensembling D = " + word).c_str() : "whole chunks",
                100 * rate);
    std::fflush(stdout);
  }
  const std::optional<double> best = ExecutionCandidates()[ChooseExecution(success)];
  return {{"ensemble_decay", best ? nlohmann::json(*best) : nlohmann::json(nullptr)}, {"states", "validation"},
          {"trials_per_task", trials}, {"success", rates}};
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
  flags.Add("execution-trials", "10",
            "after training, validation init states per task (evolve eval --states validation, never the evaluation "
            "states) on which the policy runs whole chunks and temporal ensembling at D = 0, 0.5 and 1; the best "
            "is recorded in the checkpoint and is how evolve eval runs it by default, [0, 50] (0: no choice, whole "
            "chunks; data of several suites makes none either)");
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
      meta["execution"] = ChooseExecutionOnValidation(trial, *suite, tasks, execution_trials, prog);
    } catch (...) {
      std::filesystem::remove(trial);
      throw;
    }
    std::filesystem::remove(trial);
    std::printf("sft: evolve eval runs it with %s by default (chosen on %d validation states per task)\n",
                meta["execution"]["ensemble_decay"].is_null()
                    ? "whole chunks"
                    : ("temporal ensembling, D = " + ExecutionWord(meta["execution"]["ensemble_decay"].get<double>())).c_str(),
                execution_trials);
  } else if (execution_trials > 0) {
    std::printf("sft: the data's instructions are not those of one suite: no execution chosen (evolve eval runs whole chunks)\n");
  }
  if (!nn::SaveCheckpoint(out, {policy.architecture(), params, {}, meta.dump()}, &error)) throw std::runtime_error(error);
  std::printf("sft: wrote %s\n", out.c_str());
  return 0;
}

}  // namespace evolve::cli
