// evolve bench: measured throughput figures.
#include <chrono>
#include <cstdio>
#include <random>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "actor/sim/expert_recorder.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/scripted_expert.h"
#include "actor/sim/suites.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "deploy/cli/flag_parser.h"
#include "learner/vla_policy.h"
#include "critic/critic_client.h"
#include "critic/pair_scorer.h"
#include "critic/progress_critic.h"
#include "learner/instruction_tokenizer.h"
#include "learner/nn/checkpoint.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <thread>

namespace evolve::cli {

double SimStepsPerSecond(const TaskSpec& task, int steps, int render_every, int size, const PhysicsOptions& physics) {
  std::string error;
  auto env = SimEnv::Create(task, &error, size, physics);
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


namespace {


// MuJoCo's timers read this clock (mjcb_time): seconds since the first call.
mjtNum SecondsClock() {
  static const auto start = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The scripted experts under `physics`: `episodes` episodes of `suite`, spread over its tasks
// (episode e: task e mod the task count, the e-th demonstration init state and expert seed),
// with the share of mj_step's time in collision detection and in the constraint solver.
struct ExpertRun {
  int successes = 0, unstable = 0, episodes = 0;
  double collision_share = 0, solver_share = 0;
};
ExpertRun RunExperts(const SuiteSpec& suite, int episodes, const PhysicsOptions& physics) {
  ExpertRun out;
  double step = 0, collision = 0, solver = 0;
  mjcb_time = SecondsClock;
  for (size_t t = 0; t < suite.tasks.size(); ++t) {
    std::string error;
    auto env = SimEnv::Create(suite.tasks[t], &error, 64, physics);
    if (!env) throw std::runtime_error(error);
    for (int e = static_cast<int>(t); e < episodes; e += static_cast<int>(suite.tasks.size())) {
      const EpisodeOutcome o = RecordExpertEpisode(*env, nullptr, InitSeed(SeedUse::kDemo, e), e, nullptr);
      out.successes += o.success;
      out.unstable += o.unstable;
      ++out.episodes;
    }
    const mjData* d = env->data();
    step += d->timer[mjTIMER_STEP].duration;
    collision += d->timer[mjTIMER_POS_COLLISION].duration;
    solver += d->timer[mjTIMER_CONSTRAINT].duration;
  }
  mjcb_time = nullptr;
  if (step > 0) {
    out.collision_share = collision / step;
    out.solver_share = solver / step;
  }
  return out;
}

int BenchSim(int argc, char** argv) {
  FlagParser flags("evolve bench sim", "Control steps per second, one core: physics only, and with agentview rendering.");
  flags.Add("steps", "4000", "control steps per measurement, [100, 1000000]");
  flags.Add("size", "128", "render size in pixels");
  flags.Add("render-every", "8", "render agentview every N-th control step");
  flags.Add("physics", "",
            "solver settings to compare, ';'-separated, each 'key=value,...' over the published ones ('default'), e.g. "
            "\"default;iterations=10;solver=CG\": then, per suite and setting, physics steps/s, the shares of mj_step in "
            "collision detection and in the constraint solver, and the scripted experts' success (keys: timestep, "
            "iterations, tolerance, solver, jacobian, cone, noslip_iterations, integrator)");
  flags.Add("episodes", "40", "with --physics: expert episodes per suite and setting, spread over its tasks, [1, 100000]");
  if (!flags.Parse(argc, argv)) return 0;
  const int steps = static_cast<int>(flags.GetInt("steps", 100, 1000000));
  const int size = static_cast<int>(flags.GetInt("size", 8, 2048));
  const int every = static_cast<int>(flags.GetInt("render-every", 1, 1000));
  if (flags.Has("physics")) {
    std::vector<PhysicsOptions> settings;
    std::stringstream list(flags.Get("physics"));
    for (std::string item; std::getline(list, item, ';');) settings.push_back(PhysicsFlag(item, "evolve bench sim"));
    if (settings.empty()) throw UsageError("evolve bench sim: --physics: no setting in '" + flags.Get("physics") + "'");
    const int episodes = static_cast<int>(flags.GetInt("episodes", 1, 100000));
    std::printf("%-8s %-44s %10s %10s %8s %14s\n", "suite", "physics", "steps/s", "collision", "solver",
                "experts");
    for (const auto& suite : AllSuites())
      for (const PhysicsOptions& p : settings) {
        const double rate = SimStepsPerSecond(suite.tasks[0], steps, 0, size, p);
        const ExpertRun r = RunExperts(suite, episodes, p);
        std::printf("%-8s %-44s %10.0f %9.0f%% %7.0f%% %7d/%-6d%s\n", suite.name.c_str(), p.Name().c_str(), rate,
                    100 * r.collision_share, 100 * r.solver_share, r.successes, r.episodes,
                    r.unstable ? (" (" + std::to_string(r.unstable) + " unstable)").c_str() : "");
        std::fflush(stdout);
      }
    std::printf("(steps/s: task 0 of each suite, control steps at 20 Hz, physics only; experts: the scripted expert's "
                "successes over episodes spread over every task, demonstration init states)\n");
    return 0;
  }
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
  FlagParser flags("evolve bench policy",
                   "VLA policy forward latency at batch 1 and the cost per row at batches 2 to 32 (one thread), and "
                   "whether a batched forward gives each row the bits a batch-1 forward gives it (what an actor "
                   "stepping several environments with one forward would need for results that do not depend on "
                   "its environment count).");
  flags.Add("iterations", "300", "forward passes per measurement at batch 1 (fewer at larger batches, the same rows)");
  flags.Add("batches", "1,2,4,8,32", "batch sizes to measure, comma-separated, each in [1, 32] (batch 1 is always measured first: the reference of the ratios)");
  AddPolicyShapeFlags(&flags);
  if (!flags.Parse(argc, argv)) return 0;
  std::vector<int> batches = {1};
  {
    std::stringstream list(flags.Get("batches"));
    for (std::string item; std::getline(list, item, ',');) {
      char* end = nullptr;
      const long v = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end != '\0' || v < 1 || v > 32)
        throw UsageError("evolve bench policy: --batches takes batch sizes in [1, 32], comma-separated; got '" +
                         flags.Get("batches") + "' ('" + item + "')");
      if (v != 1) batches.push_back(static_cast<int>(v));
    }
  }
  const int iters = static_cast<int>(flags.GetInt("iterations", 10, 100000));
  const VlaPolicyConfig config = ReadPolicyShapeFlags(flags);
  VlaPolicy policy(config);
  nn::Vec params;
  policy.Init(&params, 1);
  // 32 different observations (random frames and proprioception), the rows of every batch.
  constexpr int kRows = 32;
  const int s = config.image;  // the observations at the network's own input size
  std::mt19937 rng(7);
  std::vector<std::vector<uint8_t>> agent(kRows, std::vector<uint8_t>(static_cast<size_t>(s) * s * 3)), eye = agent;
  std::vector<PolicyObservation> obs(kRows);
  for (int i = 0; i < kRows; ++i) {
    for (auto& x : agent[i]) x = static_cast<uint8_t>(rng());
    for (auto& x : eye[i]) x = static_cast<uint8_t>(rng());
    obs[i].agentview = agent[i].data();
    obs[i].eye_in_hand = eye[i].data();
    obs[i].image_size = s;
    obs[i].tokens = {1, 2, 3};
    for (auto& v : obs[i].proprio) v = std::uniform_real_distribution<float>(-1, 1)(rng);
  }
  // Each row's logits from a batch-1 forward: the reference.
  std::vector<nn::Mat> alone(kRows);
  {
    VlaPolicy::Batch b;
    VlaPolicy::Workspace ws;
    VlaPolicy::ResizeBatch(1, s, &b);
    for (int i = 0; i < kRows; ++i) {
      policy.AddToBatch(obs[i], &b, 0);
      policy.Forward(params.data(), b, &ws);
      alone[i] = ws.logits;
    }
  }
  double per_row_1 = 0, cpu_row_1 = 0;
  // Each batch twice: as training rounds (one product per layer) and with every row as alone
  // (VlaPolicy::Rows::kAsAlone, what a batched actor would use).
  for (int batch : batches) {
    for (VlaPolicy::Rows mode : {VlaPolicy::Rows::kBatched, VlaPolicy::Rows::kAsAlone}) {
      if (batch == 1 && mode == VlaPolicy::Rows::kAsAlone) continue;  // the same computation
      VlaPolicy::Batch b;
      VlaPolicy::ResizeBatch(batch, s, &b);
      for (int i = 0; i < batch; ++i) policy.AddToBatch(obs[i], &b, i);
      VlaPolicy::Workspace ws;
      policy.Forward(params.data(), b, &ws, mode);
      int same = 0;
      for (int i = 0; i < batch; ++i)
        same += std::memcmp(ws.logits.row(i).data(), alone[i].data(), sizeof(float) * alone[i].size()) == 0;
      const int reps = std::max(5, iters / batch);
      double cpu = 0;
      const double secs = MedianSeconds(5, [&] {
        for (int i = 0; i < reps; ++i) policy.Forward(params.data(), b, &ws, mode);
      }, &cpu) / reps;
      cpu /= reps;
      if (batch == 1) per_row_1 = secs, cpu_row_1 = cpu;
      std::printf("batch %2d%s: %.3f ms per forward, %.3f ms per row (%.2fx batch 1's), %.0f samples/s; CPU %.3f ms per "
                  "row (%.2fx); rows bit for bit as at batch 1: %d of %d\n",
                  batch, batch == 1 ? "" : mode == VlaPolicy::Rows::kAsAlone ? ", rows as alone" : ", batched      ",
                  1e3 * secs, 1e3 * secs / batch, secs / batch / per_row_1, batch / secs, 1e3 * cpu / batch,
                  cpu / batch / cpu_row_1, same, batch);
    }
  }
  std::printf("(hidden %d, %d view(s), %d parameters; targets: batch-1 forward <= 0.25 ms, issue 15)\n", config.hidden,
              config.views, policy.num_params());
  return 0;
}

int BenchCritic(int argc, char** argv) {
  FlagParser flags("evolve bench critic",
                   "Critic throughput per sample at batch 32 vs batch 1 (one thread), and request-to-answer latency "
                   "through an evolve-critic worker on loopback under the load of 4 actors.");
  flags.Add("iterations", "60", "forward passes per batch size");
  flags.Add("requests", "200", "requests per simulated actor");
  flags.Add("interval-ms", "10", "each actor sends one request every this many milliseconds");
  flags.Add("lcm-url", "udpm://239.255.76.92:7792?ttl=0&recv_buf_size=8388608", "LCM URL of the benchmark");
  flags.Add("max-wait-ms", "0", "the worker's batching wait, milliseconds (0, the worker's default: none)");
  if (!flags.Parse(argc, argv)) return 0;
  const int iters = static_cast<int>(flags.GetInt("iterations", 5, 100000));
  ProgressCritic critic;
  nn::Vec params;
  critic.Init(&params, 1);
  std::vector<uint8_t> frame(64 * 64 * 6, 90);
  double per_sample[2] = {0, 0};
  const int sizes[2] = {1, 32};
  for (int k = 0; k < 2; ++k) {
    ProgressCritic::Batch b;
    ProgressCritic::Workspace ws;
    ProgressCritic::ResizeBatch(sizes[k], 64, &b);
    for (int i = 0; i < sizes[k]; ++i) {
      critic.SetFrame(frame.data(), frame.data() + 64 * 64 * 3, 64, &b, i, 0);
      critic.SetFrame(frame.data(), frame.data() + 64 * 64 * 3, 64, &b, i, 1);
      b.tokens[i] = {1, 2, 3};
    }
    critic.Forward(params.data(), b, &ws);
    // The median of five rounds: a machine shared with other work slows some rounds.
    const int per_round = std::max(1, iters / 5);
    const double secs = MedianSeconds(5, [&] {
      for (int i = 0; i < per_round; ++i) critic.Forward(params.data(), b, &ws);
    }) / per_round;
    per_sample[k] = sizes[k] / secs;
    std::printf("critic forward, batch %2d: %.0f pairs/s (%.3f ms per batch)\n", sizes[k], per_sample[k], 1e3 * secs);
  }
  std::printf("throughput ratio batch 32 / batch 1: %.2fx (target >= 5x)\n", per_sample[1] / per_sample[0]);
  {
    // How much batching could give at most: the batch-1 pass against this core's rate on
    // one large GEMM (Eigen, one thread), the best a batched pass could reach.
    const int n = 384;
    nn::Mat x = nn::Mat::Random(n, n), y = nn::Mat::Random(n, n), z(n, n);
    z.noalias() = x * y;
    const int reps = 20;
    const double secs = MedianSeconds(5, [&] {
      for (int i = 0; i < reps; ++i) z.noalias() = x * y;
    });
    const double peak = 2.0 * n * n * n * reps / secs / 1e9;
    const double at_one = per_sample[0] * critic.flops_per_pair() / 1e9;
    const double at_32 = per_sample[1] * critic.flops_per_pair() / 1e9;
    std::printf("critic: %.1f MFLOP per pair; batch 1 runs at %.1f GFLOP/s, %.0f%% of this core's large-GEMM rate "
                "(%.1f GFLOP/s): batching can raise per-pair throughput %.1fx at most\n",
                critic.flops_per_pair() / 1e6, at_one, 100 * at_one / peak, peak, peak / at_one);
    std::printf("critic at batch 32: %.1f GFLOP/s, %.0f%% of the large-GEMM rate (target >= 50%%, issue 15)\n", at_32,
                100 * at_32 / peak);
  }

  {
    // Encoding each frame once (issue 15 section 4): the checks of 8 interval-mode rollouts
    // (every 16 steps the newest frame against the latest milestone, milestones every 64),
    // one check of each rollout per batch as 8 actors would send them, scored with the
    // pool's encoding cache and without it (two encodings per pair, as before).
    const int rollouts = 8, checks = 16, plane = 64 * 64 * 3;
    std::mt19937_64 rng(7);
    std::vector<std::vector<std::vector<uint8_t>>> frames(rollouts, std::vector<std::vector<uint8_t>>(checks + 1));
    for (auto& r : frames)
      for (auto& f : r) {
        f.resize(2 * plane);
        for (auto& b : f) b = static_cast<uint8_t>(rng());
      }
    const std::string instruction = "put the bowl on the plate";
    double rate[2] = {0, 0};
    long encoded[2] = {0, 0};
    for (int cached = 0; cached < 2; ++cached) {
      const auto start = std::chrono::steady_clock::now();
      long pairs_scored = 0;
      int reps = 0;
      do {
        PairScorer scorer(critic, params, cached ? 256 : 0);  // a fresh pool worker for each pass
        std::vector<float> values;
        for (int c = 1; c <= checks; ++c) {
          const int milestone = 4 * ((c - 1) / 4);  // checks every 16 steps, milestones every 64
          std::vector<PairScorer::Pair> batch;
          for (int r = 0; r < rollouts; ++r) batch.push_back({frames[r][milestone].data(), frames[r][c].data(), &instruction});
          scorer.Score(batch, &values);
        }
        pairs_scored += scorer.pairs_scored();
        encoded[cached] += scorer.frames_encoded();
        ++reps;
      } while (std::chrono::steady_clock::now() - start < std::chrono::seconds(2) || reps < 2);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      rate[cached] = pairs_scored / secs;
      encoded[cached] = encoded[cached] * 1000 / pairs_scored;  // per 1000 pairs
    }
    std::printf("interval-mode checks of 8 rollouts, batch 8: %.0f pairs/s encoding both frames of every pair "
                "(%.2f encodings per pair), %.0f pairs/s encoding each frame once (%.2f per pair): %.2fx\n",
                rate[0], encoded[0] / 1000.0, rate[1], encoded[1] / 1000.0, rate[1] / rate[0]);
  }

  // Latency through a real worker process.
  const std::string ckpt = (std::filesystem::temp_directory_path() / ("bench_critic_" + std::to_string(getpid()) + ".ckpt")).string();
  std::string error;
  if (!nn::SaveCheckpoint(ckpt, {critic.architecture(), params, {}, "{}"}, &error)) throw std::runtime_error(error);
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string worker_bin = (std::filesystem::path(self).parent_path() / "evolve-critic").string();
  if (access(worker_bin.c_str(), X_OK) != 0) {
    std::filesystem::remove(ckpt);
    throw std::runtime_error("evolve bench critic: the latency part runs the worker " + worker_bin +
                             ", which is not there (or not executable): run the evolve of a build folder, beside its "
                             "evolve-critic");
  }
  const std::string url = flags.Get("lcm-url");
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // the worker dies with the benchmark, even a killed one
    if (getppid() != parent) _exit(1);  // it died before the line above
    execl(worker_bin.c_str(), worker_bin.c_str(), "--lcm-url", url.c_str(), "--run-id", "bench", "--critic", ckpt.c_str(),
          "--id", "critic-bench", "--max-wait-ms", flags.Get("max-wait-ms").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const int requests = static_cast<int>(flags.GetInt("requests", 20, 100000));
  const double interval = flags.GetDouble("interval-ms", 0, 10000);
  std::vector<std::vector<double>> rtts(4);
  std::vector<std::string> failures(4);  // what stopped an actor (a worker that never answered), reported after the join
  std::vector<std::thread> actors;
  for (int a = 0; a < 4; ++a) {
    actors.emplace_back([&, a] {
      try {
        lcm::LCM lcm(url);
        CriticClient client(&lcm, "bench", "actor-bench-" + std::to_string(a));
        // An interval-mode stream: each request pairs a new frame with the latest milestone
        // (a new one every 4 requests), all of one actor's requests to one worker.
        auto frame_of = [&](int i) {
          std::vector<uint8_t> f(64 * 64 * 6);
          std::fill(f.begin(), f.begin() + f.size() / 2, static_cast<uint8_t>(i));
          std::fill(f.begin() + f.size() / 2, f.end(), static_cast<uint8_t>((i >> 8) | (a << 4)));
          return f;
        };
        for (int i = 0; i < requests; ++i) {
          const auto milestone = frame_of(4 * (i / 4)), now = frame_of(i + 1);
          const auto t0 = std::chrono::steady_clock::now();
          client.Score({{milestone.data(), now.data()}}, 64, "turn on the stove", a);
          const auto t1 = std::chrono::steady_clock::now();
          if (i >= 10) rtts[a].push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());  // after warm-up
          std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                 std::chrono::duration<double, std::milli>(interval)));
        }
      } catch (const std::exception& e) {
        failures[a] = e.what();
      }
    });
  }
  for (auto& t : actors) t.join();
  kill(pid, SIGTERM);
  waitpid(pid, nullptr, 0);
  std::filesystem::remove(ckpt);
  for (const std::string& f : failures)
    if (!f.empty()) throw std::runtime_error("evolve bench critic: the latency part failed: " + f);
  std::vector<double> all;
  for (auto& v : rtts) all.insert(all.end(), v.begin(), v.end());
  std::sort(all.begin(), all.end());
  auto pct = [&](double q) { return all[std::min(all.size() - 1, static_cast<size_t>(q * (all.size() - 1)))]; };
  std::printf("request-to-answer latency, 4 actors x %d requests every %.0f ms (the first 10 each are warm-up), 1 worker on loopback: p50 %.2f ms, "
              "p99 %.2f ms, max %.2f ms (target p99 <= 10 ms)\n", requests, interval, pct(0.5), pct(0.99), all.back());
  return 0;
}

}  // namespace

int Bench(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "sim") return BenchSim(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "policy") return BenchPolicy(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "critic") return BenchCritic(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "ttt") return BenchTtt(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "auth") return BenchAuth(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "learner") return BenchLearner(argc - 1, argv + 1);
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::printf("usage: evolve bench sim|policy|critic|ttt|auth|learner [flags]\n  sim      control steps/s of one scene per suite\n  policy   policy forward latency and throughput\n  critic   critic batching gain and pool latency\n  ttt      distributed TTT throughput against one process, and peak memory\n  auth     cost of the MAC and the role signatures per message and per weight set\n  learner  the learner's cost per rollout, the bytes a run moves, the actors one learner serves\n");
    return 0;
  }
  throw UsageError("evolve bench: expected a benchmark name; accepted: sim, policy, critic, ttt, auth, learner");
}

}  // namespace evolve::cli
