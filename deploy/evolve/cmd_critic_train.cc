// evolve critic-train: the progress critic, from demonstrations, labelled perturbed-expert
// failures and (with --policy) the policy's own rollouts labelled by goal predicates.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <map>
#include <set>

#include "actor/critic_failures.h"
#include "actor/frame_recorder.h"
#include "actor/policy_critic_rollouts.h"
#include "actor/sim/demo_dataset.h"

#include "actor/sim/suites.h"
#include "critic/critic_trainer.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "learner/nn/checkpoint.h"

namespace evolve::cli {

int CriticTrain(int argc, char** argv) {
  const std::string prog = "evolve critic-train";
  FlagParser flags(prog,
                   "Train the progress critic from demonstrations (time-progress labels, reversed and equal pairs), "
                   "perturbed-expert failures with truthful progress labels, and mismatched instructions.");
  flags.Add("data", "", "demonstration files (HDF5), comma-separated", true);
  flags.Add("exclude-suite", "", "keep this suite's demonstrations out (cross-task experiments)");
  flags.Add("out", "", "output critic checkpoint", true);
  flags.Add("failures-per-task", "16",
            "labelled rollouts per task of each suite of the data, from the critic's init states, the kinds taking "
            "turns: perturbed experts that stall, drop or misplace, and successes held past the finish; 0: "
            "demonstrations only, [0, 1000]");
  flags.Add("failure-fraction", "0.3", "share of pairs drawn from the failures and the policy rollouts together (each rollout equally likely), [0, 0.9]");
  flags.Add("mismatch-fraction", "0", "share of pairs under another task's instruction (label 0), [0, 0.5]");
  flags.Add("failure-seed", "0", "selects the failures' init states and perturbations, [0, 3]");
  flags.AddSwitch("wrong-object", "with --failures-per-task: also the expert moving the wrong object (the scene's other object of its kind: spatial's other black bowl), labelled no progress from that skill's start, in turn with the other kinds in tasks that have one");
  flags.Add("policy", "",
            "a policy checkpoint (the SFT policy TTT will start from): its own sampled rollouts of every task, from "
            "critic init states, labelled offline by the oracle's goal predicates, join the failures' pairs");
  flags.Add("policy-rollouts-per-task", "16", "with --policy: rollouts per task, [1, 1000]");
  flags.Add("policy-temperature", "1.0", "with --policy: sampling temperature (TTT's default), (0, 10]");
  flags.Add("policy-stride", "4", "with --policy: every n-th frame of a rollout is kept, [1, 64]");
  flags.Add("policy-success-hold", "0",
            "with --policy: steps a successful rollout is held still after it finishes, labelled finished (the "
            "experts' successes are held 32), [0, 64]");
  flags.Add("image", "64",
            "the critic's input size in pixels, both cameras (square; the 128 px camera frames are averaged down to "
            "it): 32, 64 or 128");
  AddTrainingFlags(&flags, "4000");
  if (!flags.Parse(argc, argv)) return 0;
  for (const char* f : {"policy-rollouts-per-task", "policy-temperature", "policy-stride", "policy-success-hold"})
    if (flags.Get("policy").empty() && flags.Has(f))
      throw UsageError(prog + ": --" + f + " needs --policy (the policy to roll out)");
  const std::string out = flags.Get("out");
  CheckOutputPath(out, ".ckpt", prog);
  const std::string exclude = flags.Get("exclude-suite");
  if (!exclude.empty()) {
    try {
      FindSuite(exclude);
    } catch (const std::invalid_argument& e) {
      throw UsageError(prog + ": --exclude-suite: " + e.what());
    }
  }
  const TrainingFlags t = ReadTrainingFlags(flags);
  CriticTrainOptions o;
  o.steps = t.steps;
  o.batch = t.batch;
  o.lr = t.lr;
  o.threads = t.threads;
  o.seed = t.seed;
  o.failure_fraction = flags.GetDouble("failure-fraction", 0.0, 0.9);
  o.mismatch_fraction = flags.GetDouble("mismatch-fraction", 0.0, 0.5);
  if (o.failure_fraction + o.mismatch_fraction >= 0.95) {
    throw UsageError(prog + ": --failure-fraction plus --mismatch-fraction must stay below 0.95, got " +
                     std::to_string(o.failure_fraction + o.mismatch_fraction));
  }
  const int failures_per_task = static_cast<int>(flags.GetInt("failures-per-task", 0, 1000));
  const uint64_t failure_seed = static_cast<uint64_t>(flags.GetInt("failure-seed", 0, 3));
  const bool wrong_object = flags.Switch("wrong-object");
  const int image = static_cast<int>(flags.GetInt("image", 32, kCriticRenderSize));
  if (!IsCriticImageSize(image)) {
    throw UsageError(prog + ": --image must divide the " + std::to_string(kCriticRenderSize) +
                     " px camera frames and be a multiple of 16: 32, 64 or 128, got " + std::to_string(image));
  }
  ProgressCritic critic(ProgressCritic::Config{.image = image});
  const std::vector<std::string> paths = SplitList(flags.Get("data"));
  SftDataset data;
  try {
    data.Load(paths, 0, critic.config().image, exclude);
  } catch (const std::runtime_error& e) {
    throw UsageError(prog + ": --data: " + e.what());
  }
  std::printf("critic-train: %d demonstrations, %zu frames%s, critic %d parameters\n", data.num_demos(),
              data.frames().size(), exclude.empty() ? "" : (" (without " + exclude + ")").c_str(), critic.num_params());
  // The suites of the data (less the excluded one) get failure rollouts of their own tasks.
  std::vector<LabelledRollout> failures;
  std::set<std::string> suites;
  const std::string policy_path = flags.Get("policy");
  LoadedPolicy weak;
  PolicyCriticRolloutOptions policy_options;
  int policy_rollouts = 0;
  if (!policy_path.empty()) {
    weak = LoadPolicyFlag(policy_path, prog, "policy");
    policy_options = {.per_task = static_cast<int>(flags.GetInt("policy-rollouts-per-task", 1, 1000)),
                      .image = critic.config().image,
                      .seed = failure_seed,
                      .temperature = static_cast<float>(flags.GetDouble("policy-temperature", 1e-3, 10.0)),
                      .stride = static_cast<int>(flags.GetInt("policy-stride", 1, 64)),
                      .success_hold = static_cast<int>(flags.GetInt("policy-success-hold", 0, 64)),
                      .policy = weak.policy.get(),
                      .params = weak.checkpoint.params.data()};
  }
  if (failures_per_task > 0 || !policy_path.empty()) {
    for (const auto& path : paths) {
      std::string error;
      auto reader = DemoReader::Open(path, &error);
      if (!reader) throw UsageError(prog + ": --data: " + error);
      const auto info = nlohmann::json::parse(reader->problem_info(), nullptr, false);
      if (info.is_discarded() || !info.contains("suite") || !info["suite"].is_string()) {
        throw UsageError(prog + ": --data: " + path + " names no suite in its problem_info; failures need one");
      }
      if (info["suite"] != exclude) suites.insert(info["suite"].get<std::string>());
    }
    // What a source made: its rollouts, frames and kinds, on one line.
    auto summarize = [&](const std::string& what, const std::string& suite, std::vector<LabelledRollout>* made) {
      std::map<std::string, int> kinds;
      size_t frames = 0;
      for (const auto& r : *made) {
        ++kinds[r.kind];
        frames += r.frames();
      }
      std::printf("critic-train: %s %s: %zu rollouts, %zu frames (", suite.c_str(), what.c_str(), made->size(), frames);
      for (const auto& [kind, n] : kinds) std::printf(" %s %d", kind.c_str(), n);
      std::printf(" )\n");
      for (auto& r : *made) failures.push_back(std::move(r));
    };
    for (const auto& name : suites) {
      const SuiteSpec& suite = FindSuite(name);
      if (failures_per_task > 0) {
        ProgressBar fbar("critic failures " + name, failures_per_task * static_cast<long>(suite.tasks.size()));
        auto made = BuildCriticFailures(suite, {.per_task = failures_per_task, .image = critic.config().image,
                                                .seed = failure_seed, .wrong_object = wrong_object},
                                        [&](int, int) { fbar.Add(); });
        fbar.Finish();
        summarize("failures", name, &made);
      }
      if (weak.policy) {
        ProgressBar pbar("policy rollouts " + name, policy_options.per_task * static_cast<long>(suite.tasks.size()));
        auto made = BuildPolicyCriticRollouts(suite, policy_options, [&](int, int) { pbar.Add(); });
        pbar.Finish();
        policy_rollouts += static_cast<int>(made.size());
        summarize("policy rollouts", name, &made);
      }
    }
  }
  nn::Vec params;
  critic.Init(&params, o.seed);
  CriticTrainer trainer(critic, data, o, &failures);
  ProgressBar bar("critic-train", o.steps);
  const float final_loss = trainer.Train(&params, SmoothedLossProgress(&bar, "mse"));
  bar.Finish();
  nlohmann::json meta = {{"kind", "critic"}, {"data", paths}, {"exclude_suite", exclude}, {"demos", data.num_demos()},
                         {"steps", o.steps}, {"batch", o.batch}, {"lr", o.lr}, {"seed", o.seed}, {"final_mse", final_loss},
                         {"failures_per_task", failures_per_task}, {"failure_rollouts", failures.size()},
                         {"failure_fraction", o.failure_fraction}, {"failure_seed", failure_seed},
                         {"mismatch_fraction", o.mismatch_fraction}};
  // Only when given: a critic made without a policy keeps the bytes of the published build.
  if (wrong_object) meta["wrong_object"] = true;
  if (!policy_path.empty()) {
    meta["policy"] = policy_path;
    meta["policy_rollouts"] = policy_rollouts;
    if (policy_options.success_hold > 0) meta["policy_success_hold"] = policy_options.success_hold;
  }
  std::string error;
  if (!nn::SaveCheckpoint(out, {critic.architecture(), params, {}, meta.dump()}, &error)) throw std::runtime_error(error);
  std::printf("critic-train: final mse %.4f (of c/100), %.0f pairs/s on %d threads; wrote %s\n", final_loss,
              trainer.samples_per_second(), o.threads, out.c_str());
  return 0;
}

}  // namespace evolve::cli
