// Why does GRPO lose a task's argmax success? A diagnostic for issue 16 §4 (not part of the
// build): from the 50 evaluation init states of one task it runs, in whole chunks,
//   sft, ttt                 the argmax of each policy (what `evolve eval` measures);
//   ttt_arm+sft_grip         the TTT policy's argmax with the gripper tokens of the SFT
//   sft_arm+ttt_grip         policy's, and the other way round (is it the gripper?);
//   sft_window, ttt_window   the bin whose +-K neighbourhood holds the most probability
//                            instead of the argmax bin (is it a decoding artefact?);
//   sft_wsample, ttt_wsample samples at T from the +-K bins around the argmax
//                            (nn::Categorical::SampleWindow's distribution);
// and, along the TTT policy's own argmax trajectory, how often and how far the two argmaxes
// differ per action dimension, with the probabilities each policy gives both choices where a
// position token's argmax jumps by more than 5 bins.
//
// Build (from the repository root, after the CMake build):
//   B=build; c++ -O2 -march=x86-64-v3 -ffp-contract=fast -std=gnu++20 -I. -I$B -I/usr/include/eigen3 \
//     -I/usr/include/hdf5/serial docs/results/long_task2_alone/argmax_flips.cc $B/actor/libevolve_rollout.a \
//     $B/learner/libevolve_policy.a $B/critic/libevolve_progress.a $B/actor/sim/libevolve_sim.a \
//     $B/learner/nn/libevolve_nn.a $B/actor/sim/libevolve_tasks.a -lmujoco -lEGL -lOpenGL \
//     -L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5 -lpthread -o /tmp/argmax_flips
// Run: /tmp/argmax_flips SUITE TASK SFT.ckpt TTT.ckpt [TRIALS] [MODES], MODES a string of
// the mode numbers above in order (0..7; default 0123); K=3 and T=0.3 from the environment.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "actor/policy_rollout.h"
#include "actor/sim/goal_oracle.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "actor/sim/suites.h"
#include "learner/nn/checkpoint.h"
#include "learner/vla_policy.h"

using namespace evolve;

namespace {

struct Loaded {
  std::unique_ptr<VlaPolicy> policy;
  nn::Checkpoint ckpt;
};

Loaded Load(const std::string& path) {
  Loaded r;
  std::string error;
  if (!nn::LoadCheckpoint(path, "", &r.ckpt, &error)) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), error.c_str());
    std::exit(1);
  }
  r.policy = std::make_unique<VlaPolicy>(VlaPolicy::ConfigFromArchitecture(r.ckpt.architecture));
  return r;
}

double Env(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : fallback;
}

// Logits that make the argmax take `pick[i]` for every token i.
nn::Mat OneHot(const std::vector<int>& pick, int bins) {
  nn::Mat w = nn::Mat::Constant(1, static_cast<long>(pick.size()) * bins, -1e9f);
  for (size_t i = 0; i < pick.size(); ++i) w(0, i * bins + pick[i]) = 0;
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: argmax_flips SUITE TASK SFT.ckpt TTT.ckpt [TRIALS] [MODES]\n");
    return 2;
  }
  const std::string suite = argv[1];
  const int task = std::atoi(argv[2]);
  const Loaded sft = Load(argv[3]), ttt = Load(argv[4]);
  const int trials = argc > 5 ? std::atoi(argv[5]) : kEvalInitStates;
  const std::string modes = argc > 6 ? argv[6] : "0123";
  const int K = static_cast<int>(Env("K", 3));
  const float T = static_cast<float>(Env("T", 0.3));
  const TaskSpec& spec = FindTask(suite, task);
  std::string error;
  auto env = SimEnv::Create(spec, &error, 128);
  auto renderer = env ? SceneRenderer::Create(env->model(), 128, &error) : nullptr;
  if (!renderer) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  const char* names[8] = {"sft", "ttt", "ttt_arm+sft_grip", "sft_arm+ttt_grip",
                          "sft_window", "ttt_window", "sft_wsample", "ttt_wsample"};
  const int bins = ttt.policy->head().bins(), tokens = ttt.policy->head().tokens();
  std::mt19937_64 rng(123);
  long differ[kActionDims] = {0}, seen[kActionDims] = {0}, jumps = 0, grip_flips = 0, grip_seen = 0;
  double bin_gap[kActionDims] = {0}, p_sft_own = 0, p_sft_other = 0, p_ttt_own = 0, p_ttt_other = 0;
  for (const char m : modes) {
    const int mode = m - '0';
    int successes = 0;
    for (int k = 0; k < trials; ++k) {
      env->Reset(InitSeed(SeedUse::kEval, k));
      PolicyRollout rollout(*ttt.policy, *env, *renderer);
      RolloutOptions o;
      o.max_steps = spec.max_steps;
      o.greedy = true;
      bool success = false;
      const std::function<bool(const SimEnv&)> stop = [&](const SimEnv& e) { return success = TaskSucceeded(e); };
      rollout.Begin(o, &stop);
      VlaPolicy::Batch bs, bt;
      VlaPolicy::ResizeBatch(1, sft.policy->config().image, &bs);
      VlaPolicy::ResizeBatch(1, ttt.policy->config().image, &bt);
      VlaPolicy::Workspace ws, wt;
      while (!rollout.over()) {
        if (rollout.at_horizon()) {
          rollout.Finish(false);
          break;
        }
        rollout.Render();
        rollout.AddTo(&bs, 0);
        rollout.AddTo(&bt, 0);
        sft.policy->Forward(sft.ckpt.params.data(), bs, &ws);
        ttt.policy->Forward(ttt.ckpt.params.data(), bt, &wt);
        const bool own_sft = mode == 0 || mode == 3 || mode == 4 || mode == 6;
        nn::Mat logits = own_sft ? ws.logits : wt.logits;
        if (mode == 2 || mode == 3) {
          const nn::Mat& grip = mode == 2 ? ws.logits : wt.logits;
          for (int i = kActionDims - 1; i < tokens; i += kActionDims)
            logits.block(0, i * bins, 1, bins) = grip.block(0, i * bins, 1, bins);
        } else if (mode == 4 || mode == 5) {
          std::vector<int> pick(tokens);
          for (int i = 0; i < tokens; ++i) {
            const float top = logits.block(0, i * bins, 1, bins).maxCoeff();
            double best = -1;
            for (int b = 0; b < bins; ++b) {
              double mass = 0;
              for (int q = std::max(0, b - K); q <= std::min(bins - 1, b + K); ++q) mass += std::exp(logits(0, i * bins + q) - top);
              if (mass > best) best = mass, pick[i] = b;
            }
          }
          logits = OneHot(pick, bins);
        } else if (mode == 6 || mode == 7) {
          logits = OneHot(ttt.policy->head().SampleWindow(logits, T, K, rng), bins);
        }
        if (mode == 1) {
          const std::vector<int> as = sft.policy->head().Argmax(ws.logits), at = ttt.policy->head().Argmax(wt.logits);
          const std::vector<double> xs = VlaPolicy::TokensToActions(as.data()), xt = VlaPolicy::TokensToActions(at.data());
          auto prob = [&](const nn::Mat& l, int i, int b) {
            const float top = l.block(0, i * bins, 1, bins).maxCoeff();
            double z = 0;
            for (int q = 0; q < bins; ++q) z += std::exp(l(0, i * bins + q) - top);
            return std::exp(l(0, i * bins + b) - top) / z;
          };
          for (int i = 0; i < tokens; ++i) {
            const int d = i % kActionDims;
            ++seen[d];
            differ[d] += as[i] != at[i];
            bin_gap[d] += std::abs(as[i] - at[i]);
            if (d < 3 && std::abs(as[i] - at[i]) > 5) {
              ++jumps;
              p_sft_own += prob(ws.logits, i, as[i]), p_sft_other += prob(ws.logits, i, at[i]);
              p_ttt_own += prob(wt.logits, i, at[i]), p_ttt_other += prob(wt.logits, i, as[i]);
            }
            if (d == kActionDims - 1) ++grip_seen, grip_flips += (xs[i] > 0) != (xt[i] > 0);
          }
        }
        rollout.Act(bt, logits, 0);
      }
      successes += success;
    }
    std::printf("%s task %d %-18s %d/%d\n", suite.c_str(), task, names[mode], successes, trials);
    std::fflush(stdout);
  }
  if (modes.find('1') == std::string::npos) return 0;
  std::printf("argmax of SFT against TTT along TTT's argmax trajectory, per dimension: share differing / mean |bin gap|\n");
  for (int d = 0; d < kActionDims; ++d)
    std::printf("  dim %d: %.3f / %.2f\n", d, double(differ[d]) / seen[d], bin_gap[d] / seen[d]);
  std::printf("  gripper open/close flips: %.3f of %ld tokens\n", double(grip_flips) / grip_seen, grip_seen);
  if (jumps > 0)
    std::printf("  position tokens whose argmax jumps > 5 bins: %ld; SFT gives its argmax %.3f and TTT's %.3f; TTT gives "
                "its own %.3f and SFT's %.3f\n",
                jumps, p_sft_own / jumps, p_sft_other / jumps, p_ttt_own / jumps, p_ttt_other / jumps);
}
