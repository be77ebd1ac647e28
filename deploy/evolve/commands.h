#pragma once
/// @file
/// Sub-commands of the `evolve` front door. Each takes the argv after the sub-command's
/// name, returns the process exit status, and throws UsageError for bad flags (exit 2) or
/// std::exception for failures (exit 1); main() prints the message.

#include "actor/sim/physics_options.h"

namespace evolve {
struct TaskSpec;
}

namespace evolve::cli {

int Suites(int argc, char** argv);
int Render(int argc, char** argv);
int Demos(int argc, char** argv);
int Replay(int argc, char** argv);
int Bench(int argc, char** argv);
int BenchTtt(int argc, char** argv);  ///< `evolve bench ttt`
/// Control steps per second of `steps` expert-driven steps of `task` on this thread,
/// rendering agentview at every `render_every`-th step at `size` pixels (0: physics only).
/// Episodes restart when they end. The scenes are built with `physics`.
double SimStepsPerSecond(const TaskSpec& task, int steps, int render_every, int size,
                         const PhysicsOptions& physics = PhysicsOptions());
int BenchAuth(int argc, char** argv);  ///< `evolve bench auth`
int BenchLearner(int argc, char** argv);  ///< `evolve bench learner`
int Sft(int argc, char** argv);
int Eval(int argc, char** argv);
int CriticTrain(int argc, char** argv);
int CriticEval(int argc, char** argv);
int TttLocal(int argc, char** argv);
int Ttt(int argc, char** argv);
int Monitor(int argc, char** argv);
int Stop(int argc, char** argv);
int Netcheck(int argc, char** argv);  ///< `evolve netcheck`: LCM loss, latency, bandwidth between two hosts  ///< `evolve stop`: emergency stop (or resume) of a run
int Audit(int argc, char** argv);  ///< `evolve audit`: replay a run's rollouts, oracle offline
int Doctor(int argc, char** argv);  ///< `evolve doctor`: is this host ready for a run
int Experiment(int argc, char** argv);  ///< `evolve experiment list|run|report`: the paper's tables
int Keys(int argc, char** argv);  ///< `evolve keys`: a run directory's keys

}  // namespace evolve::cli
