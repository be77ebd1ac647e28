// evolve bench: measured throughput figures.
#include <chrono>
#include <cstdio>

#include "actor/init_states.h"
#include "actor/scene_renderer.h"
#include "actor/scripted_expert.h"
#include "actor/suites.h"
#include "deploy/evolve/commands.h"
#include "deploy/cli/flag_parser.h"
#include "learner/vla_policy.h"

namespace evolve::cli {

namespace {

// Control steps per second of `steps` expert-driven steps, rendering agentview at every
// `render_every`-th step (0: physics only). Episodes restart when they end.
double SimStepsPerSecond(const TaskSpec& task, int steps, int render_every, int size) {
  std::string error;
  auto env = SimEnv::Create(task, &error, size);
  if (!env) throw std::runtime_error(error);
  std::unique_ptr<SceneRenderer> renderer;
  if (render_every > 0) {
    renderer = SceneRenderer::Create(env->model(), size, &error);
    if (!renderer) throw std::runtime_error(error);
  }
  std::vector<uint8_t> rgb(static_cast<size_t>(size) * size * 3);
  uint64_t episode = 0;
  env->Reset(InitSeed(SeedUse::kDemo, episode));
  auto expert = std::make_unique<ScriptedExpert>(*env, episode);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < steps; ++i) {
    if (env->steps() >= task.max_steps || env->unstable() || expert->done()) {
      ++episode;
      env->Reset(InitSeed(SeedUse::kDemo, episode));
      expert = std::make_unique<ScriptedExpert>(*env, episode);
    }
    env->Step(expert->Act());
    if (renderer && i % render_every == 0) renderer->Render(env->data(), "agentview", rgb.data());
  }
  return steps / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int BenchSim(int argc, char** argv) {
  FlagParser flags("evolve bench sim", "Control steps per second, one core: physics only, and with agentview rendering.");
  flags.Add("steps", "4000", "control steps per measurement, [100, 1000000]");
  flags.Add("size", "128", "render size in pixels");
  flags.Add("render-every", "8", "render agentview every N-th control step");
  if (!flags.Parse(argc, argv)) return 0;
  const int steps = static_cast<int>(flags.GetInt("steps", 100, 1000000));
  const int size = static_cast<int>(flags.GetInt("size", 8, 2048));
  const int every = static_cast<int>(flags.GetInt("render-every", 1, 1000));
  std::printf("%-8s %-40s %12s %14s %8s\n", "suite", "task", "physics/s", "render/8 /s", "ratio");
  for (const auto& suite : AllSuites()) {
    const TaskSpec& task = suite.tasks[0];
    const double physics = SimStepsPerSecond(task, steps, 0, size);
    const double rendered = SimStepsPerSecond(task, steps, every, size);
    std::printf("%-8s %-40s %12.0f %14.0f %8.2f\n", suite.name.c_str(), task.name.c_str(), physics, rendered,
                rendered / physics);
  }
  std::string error;
  const int substeps = SimEnv::Create(AllSuites()[0].tasks[0], &error)->substeps();
  std::printf("(control steps at 20 Hz, %d physics substeps each; rendering %dx%d agentview every %d steps; "
              "targets: >= 2000/s physics, >= 1000/s with rendering)\n", substeps, size, size, every);
  return 0;
}

int BenchPolicy(int argc, char** argv) {
  FlagParser flags("evolve bench policy", "VLA policy forward latency at batch 1 and throughput at batch 32, one thread.");
  flags.Add("iterations", "300", "forward passes per measurement");
  if (!flags.Parse(argc, argv)) return 0;
  const int iters = static_cast<int>(flags.GetInt("iterations", 10, 100000));
  VlaPolicy policy;
  nn::Vec params;
  policy.Init(&params, 1);
  std::vector<uint8_t> img(64 * 64 * 3, 100);
  PolicyObservation obs;
  obs.agentview = obs.eye_in_hand = img.data();
  obs.image_size = 64;
  obs.tokens = {1, 2, 3};
  for (int batch : {1, 32}) {
    VlaPolicy::Batch b;
    VlaPolicy::ResizeBatch(batch, 64, &b);
    for (int i = 0; i < batch; ++i) policy.AddToBatch(obs, &b, i);
    VlaPolicy::Workspace ws;
    policy.Forward(params.data(), b, &ws);
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < iters; ++i) policy.Forward(params.data(), b, &ws);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("batch %2d: %.3f ms per forward, %.0f samples/s\n", batch, 1e3 * secs / iters, batch * iters / secs);
  }
  std::printf("(%d parameters; target: batch-1 forward <= 2 ms on one core)\n", policy.num_params());
  return 0;
}

}  // namespace

int Bench(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "sim") return BenchSim(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "policy") return BenchPolicy(argc - 1, argv + 1);
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::printf("usage: evolve bench sim|policy [flags]\n  sim      control steps/s of one scene per suite\n  policy   policy forward latency and throughput\n");
    return 0;
  }
  throw UsageError("evolve bench: expected a benchmark name; accepted: sim, policy");
}

}  // namespace evolve::cli
