#include "coordinator/local_ttt.h"

#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>

#include "actor/scored_rollout.h"
#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "critic/pair_scorer.h"
#include "learner/grpo_update.h"

namespace evolve {
namespace {

constexpr int kRenderSize = 128;
}  // namespace

LocalTttOptions LocalTttOptions::FromConfig(const TttConfig& c) {
  LocalTttOptions o;
  o.iterations = c.iterations;
  o.group = c.group;
  o.temperature = c.temperature;
  o.reward = c.reward;
  o.tau = c.tau;
  o.done_checks = c.done_checks;
  o.critic_ensemble = c.critic_ensemble;
  o.critic_ensemble_k = c.critic_ensemble_k;
  o.commit_final = c.commit_final;
  o.reward_peak = c.reward_peak;
  o.peak_truncate = c.peak_truncate;
  o.critic_image = c.critic_image;
  o.greedy_members = c.greedy_members;
  o.sample_window = c.sample_window;
  o.execution = c.ExecutionPerTask();
  o.horizon = c.horizon;
  o.lr = c.lr;
  o.epochs = c.epochs;
  o.lr_warmup_steps = c.lr_warmup_steps;
  o.advantage_std_floor = c.advantage_std_floor;
  o.advantage_positive_only = c.advantage_positive_only;
  o.kl_beta = c.kl_beta;
  o.trust_region_kl = c.trust_region_kl;
  o.freeze_encoder = c.freeze_encoder;
  o.update_threads = c.update_threads;
  o.synchronous = c.synchronous;
  o.groups_per_step = c.groups_per_step;
  o.gradient_surgery = c.gradient_surgery;
  o.refills = c.refills;
  o.seed = c.seed;
  o.tasks = c.tasks;
  o.max_horizon = c.max_horizon;
  return o;
}

LocalTtt::LocalTtt(const SuiteSpec& suite, const VlaPolicy& policy, nn::Vec* params, const ProgressCritic* critic,
                   const nn::Vec* critic_params, LocalTttOptions options)
    : LocalTtt(suite, policy, params,
               critic && critic_params ? std::vector<EnsembleScorer::Member>{{critic, critic_params}}
                                       : std::vector<EnsembleScorer::Member>{},
               std::move(options)) {}

LocalTtt::LocalTtt(const SuiteSpec& suite, const VlaPolicy& policy, nn::Vec* params,
                   std::vector<EnsembleScorer::Member> critics, LocalTttOptions options)
    : suite_(suite),
      policy_(policy),
      params_(params),
      critics_(std::move(critics)),
      options_(options),
      adam_(policy.num_params(), {.lr = options.lr, .clip_norm = 1.0f, .warmup_steps = options.lr_warmup_steps}) {
  options_.horizon.Validate();
  if (options_.reward != "oracle") {
    ProgressOptions::FromName(options_.reward);  // validates the name
    if (critics_.empty()) throw std::invalid_argument("reward mode " + options_.reward + " needs a critic");
  }
  if (options_.group < 2) throw std::invalid_argument("group must be >= 2, got " + std::to_string(options_.group));
  if (options_.greedy_members < 0 || options_.greedy_members >= options_.group)
    throw std::invalid_argument("greedy_members must be in [0, group), got " + std::to_string(options_.greedy_members) +
                                " with group " + std::to_string(options_.group));
  if (options_.tasks.empty())
    for (size_t t = 0; t < suite.tasks.size(); ++t) options_.tasks.push_back(static_cast<int>(t));
  if (options_.kl_beta > 0) ref_params_ = *params_;  // the SFT start, the KL penalty's reference
}

void LocalTtt::Run(const std::function<void(const TttIterationMetrics&)>& report) {
  struct Scene {
    std::unique_ptr<SimEnv> env;
    std::unique_ptr<SceneRenderer> renderer;
  };
  std::map<int, Scene> scenes;
  for (int t : options_.tasks) {
    std::string error;
    Scene s;
    s.env = SimEnv::Create(suite_.tasks.at(t), &error, kRenderSize);
    if (!s.env) throw std::runtime_error(error);
    s.renderer = SceneRenderer::Create(s.env->model(), kRenderSize, &error);
    if (!s.renderer) throw std::runtime_error(error);
    scenes[t] = std::move(s);
  }
  VlaPolicy::Workspace ws;
  // Each frame encoded once, as in the critic pool (Forward's values to float rounding).
  std::unique_ptr<EnsembleScorer> scorer;
  if (!critics_.empty())
    scorer = std::make_unique<EnsembleScorer>(
        critics_, EnsembleRule::FromName(options_.critic_ensemble, options_.critic_ensemble_k), 256);
  for (int it = 0; it < options_.iterations; ++it) {
    const auto start = std::chrono::steady_clock::now();
    TttIterationMetrics m{it, options_.horizon.Stage(it), 0, version_, 0, 0, 0, 0, 0, 0};
    double reward_sum = 0;
    // Synchronous: the iteration's used groups, sampled with the weights it started with,
    // applied together after its last task (as the distributed learner does).
    std::vector<std::pair<std::vector<ScoredRollout>, std::vector<double>>> held;
    for (int task : options_.tasks) {
      Scene& scene = scenes[task];
      const TaskSpec& spec = suite_.tasks[task];
      const int max_steps = options_.max_horizon > 0 ? std::min(spec.max_steps, options_.max_horizon) : spec.max_steps;
      const int horizon = options_.horizon.Horizon(it, max_steps);
      m.horizon = std::max(m.horizon, horizon);
      CriticFn critic;
      if (scorer) {
        critic = [&](const std::vector<std::pair<const uint8_t*, const uint8_t*>>& pairs, int s) {
          std::vector<PairScorer::Pair> p;
          for (const auto& [a, b] : pairs) p.push_back({a, b, &spec.instruction});
          std::vector<float> v;
          scorer->Score(p, &v, s);
          return std::vector<double>(v.begin(), v.end());
        };
      }
      std::vector<ScoredRollout> group;
      std::optional<std::vector<double>> adv;
      for (int attempt = 0; attempt <= options_.refills && !adv; ++attempt) {
        const uint64_t init = TttInitSeed(options_.seed, it, task, attempt);
        group.clear();
        std::vector<double> rewards;
        for (int g = 0; g < options_.group; ++g) {
          scene.env->Reset(init);
          ScoredRolloutOptions ro;
          ro.horizon = horizon;
          ro.temperature = options_.temperature;
          ro.seed = TttRolloutSeed(options_.seed, init, g);
          ro.reward = options_.reward;
          ro.tau = options_.tau;
          ro.done_checks = options_.done_checks;
          ro.commit_final = options_.commit_final;
          ro.reward_peak = options_.reward_peak;
          ro.peak_truncate = options_.peak_truncate;
          ro.critic_image = options_.critic_image;
          ro.greedy = g < options_.greedy_members;
          ro.sample_window = options_.sample_window;
          if (task < static_cast<int>(options_.execution.size())) ro.execution = options_.execution[task];
          group.push_back(RunScoredRollout(policy_, params_->data(), *scene.env, *scene.renderer, ro, critic));
          m.critic_calls += group.back().critic_calls;
          rewards.push_back(group.back().reward);
          reward_sum += group.back().reward;
          ++m.rollouts;
        }
        adv = GroupAdvantages(rewards, {.std_floor = options_.advantage_std_floor,
                                        .positive_only = options_.advantage_positive_only});
        if (!adv) ++m.groups_dropped;
      }
      if (!adv) continue;
      ++m.groups_used;
      if (options_.synchronous) {
        held.emplace_back(std::move(group), *adv);
        continue;
      }
      std::vector<GroupMember> members;
      for (size_t gi = 0; gi < group.size(); ++gi) members.push_back({&group[gi].result, (*adv)[gi]});
      GrpoUpdate(policy_, params_, &adam_, members, options_.temperature, options_.epochs, &ws, UpdateOptions(),
                 ref_params_.data(), nullptr, nullptr, anchor_.get());
      ++version_;
    }
    const size_t per = options_.groups_per_step > 0 ? static_cast<size_t>(options_.groups_per_step) : held.size();
    std::vector<GroupMember> guard;  // the trust region's rollouts: every group of the iteration
    for (const auto& [group, adv] : held)
      for (size_t gi = 0; gi < group.size(); ++gi) guard.push_back({&group[gi].result, adv[gi]});
    for (size_t first = 0; first < held.size(); first += per) {
      std::vector<GroupMember> members;
      for (size_t h = first; h < std::min(held.size(), first + per); ++h)
        for (size_t gi = 0; gi < held[h].first.size(); ++gi)
          members.push_back({&held[h].first[gi].result, held[h].second[gi], static_cast<int>(h)});
      GrpoUpdate(policy_, params_, &adam_, members, options_.temperature, options_.epochs, &ws, UpdateOptions(),
                 ref_params_.data(), &guard, nullptr, anchor_.get());
      ++version_;
    }
    m.weight_version = version_;
    m.mean_reward = m.rollouts ? reward_sum / m.rollouts : 0.0;
    m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (report) report(m);
  }
}

}  // namespace evolve
