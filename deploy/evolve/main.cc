// evolve: the user's front door to EVOLVE's offline jobs.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "deploy/cli/flag_parser.h"
#include "deploy/cli/run_main.h"
#include "deploy/evolve/commands.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* help;
};

const Command kCommands[] = {
    {"suites", evolve::cli::Suites, "list the benchmark suites, tasks, instructions and max steps"},
    {"render", evolve::cli::Render, "render a task's scene from a camera to a PNG"},
    {"demos", evolve::cli::Demos, "record scripted-expert demonstrations (LIBERO robomimic HDF5)"},
    {"replay", evolve::cli::Replay, "turn a recorded demonstration into an MP4 video"},
    {"sft", evolve::cli::Sft, "supervised finetuning of the VLA policy on demonstrations"},
    {"critic-train", evolve::cli::CriticTrain, "train the progress critic from demonstrations"},
    {"critic-eval", evolve::cli::CriticEval, "F1 / calls / correlation of progress-estimation strategies, and a plot"},
    {"audit", evolve::cli::Audit, "replay a TTT run's rollouts and set the critic's reward against the oracle, offline"},
    {"doctor", evolve::cli::Doctor, "check this host for a run: EGL, UDP buffers, multicast, auth key, disk, CPU"},
    {"netcheck", evolve::cli::Netcheck, "LCM between two hosts: ping loss, latency p50/p99, a weight-sized burst's loss and MB/s"},
    {"eval", evolve::cli::Eval, "success rates of a policy on a suite's evaluation init states"},
    {"ttt-local", evolve::cli::TttLocal, "test-time training in one process (the reference loop)"},
    {"monitor", evolve::cli::Monitor, "live dashboard of a run from its LCM traffic (or a played-back log)"},
    {"stop", evolve::cli::Stop, "emergency stop of a run: every actor halts, the run pauses; --resume goes on"},
    {"ttt", evolve::cli::Ttt, "distributed test-time training: every role its own process over LCM, evaluation before and after"},
    {"bench", evolve::cli::Bench, "benchmarks: `evolve bench sim`, `evolve bench policy`"},
    {"experiment", evolve::cli::Experiment, "the paper's experiments: `list`, `run NAME` (resumable, --slurm), `report` (docs/RESULTS.md)"},
    {"keys", evolve::cli::Keys, "make a run directory's keys (MAC key, learner and coordinator signing keys)"},
};

void Usage(FILE* out) {
  std::fprintf(out, "usage: evolve COMMAND [flags]   (evolve COMMAND --help for its flags)\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-13s %s\n", c.name, c.help);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    Usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : kCommands) {
    if (std::strcmp(argv[1], c.name) != 0) continue;
    return evolve::RunMain(std::string("evolve ") + c.name, [&] { return c.run(argc - 1, argv + 1); });
  }
  std::fprintf(stderr, "evolve: unknown command '%s'\n", argv[1]);
  Usage(stderr);
  return 2;
}
