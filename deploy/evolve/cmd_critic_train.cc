// evolve critic-train: the progress critic, from demonstrations only.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "actor/sim/suites.h"
#include "critic/critic_trainer.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "learner/nn/checkpoint.h"

namespace evolve::cli {

int CriticTrain(int argc, char** argv) {
  const std::string prog = "evolve critic-train";
  FlagParser flags(prog, "Train the progress critic from demonstrations (time-progress labels, reversed and equal pairs).");
  flags.Add("data", "", "demonstration files (HDF5), comma-separated", true);
  flags.Add("exclude-suite", "", "keep this suite's demonstrations out (cross-task experiments)");
  flags.Add("out", "", "output critic checkpoint", true);
  AddTrainingFlags(&flags, "4000");
  if (!flags.Parse(argc, argv)) return 0;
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
  ProgressCritic critic;
  const std::vector<std::string> paths = SplitList(flags.Get("data"));
  SftDataset data;
  try {
    data.Load(paths, 0, critic.config().image, exclude);
  } catch (const std::runtime_error& e) {
    throw UsageError(prog + ": --data: " + e.what());
  }
  std::printf("critic-train: %d demonstrations, %zu frames%s, critic %d parameters\n", data.num_demos(),
              data.frames().size(), exclude.empty() ? "" : (" (without " + exclude + ")").c_str(), critic.num_params());
  nn::Vec params;
  critic.Init(&params, o.seed);
  CriticTrainer trainer(critic, data, o);
  ProgressBar bar("critic-train", o.steps);
  const float final_loss = trainer.Train(&params, SmoothedLossProgress(&bar, "mse"));
  bar.Finish();
  nlohmann::json meta = {{"kind", "critic"}, {"data", paths}, {"exclude_suite", exclude}, {"demos", data.num_demos()},
                         {"steps", o.steps}, {"batch", o.batch}, {"lr", o.lr}, {"seed", o.seed}, {"final_mse", final_loss}};
  std::string error;
  if (!nn::SaveCheckpoint(out, {critic.architecture(), params, {}, meta.dump()}, &error)) throw std::runtime_error(error);
  std::printf("critic-train: final mse %.4f (of c/100), %.0f pairs/s on %d threads; wrote %s\n", final_loss,
              trainer.samples_per_second(), o.threads, out.c_str());
  return 0;
}

}  // namespace evolve::cli
