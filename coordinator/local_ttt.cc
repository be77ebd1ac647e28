#include "coordinator/local_ttt.h"

#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>

#include "actor/goal_oracle.h"
#include "actor/init_states.h"
#include "actor/scene_renderer.h"
#include "actor/sim_env.h"
#include "learner/grpo_loss.h"
#include "learner/instruction_tokenizer.h"
#include "learner/policy_rollout.h"
#include "learner/sft_dataset.h"

namespace evolve {
namespace {

constexpr int kRenderSize = 128;
constexpr int kUpdateRows = 64;  // rows per gradient pass, bounding activation memory

struct GroupRollout {
  RolloutResult result;
  double reward = 0;
};

}  // namespace

LocalTtt::LocalTtt(const SuiteSpec& suite, const VlaPolicy& policy, nn::Vec* params, const ProgressCritic* critic,
                   const nn::Vec* critic_params, LocalTttOptions options)
    : suite_(suite),
      policy_(policy),
      params_(params),
      critic_(critic),
      critic_params_(critic_params),
      options_(options),
      adam_(policy.num_params(), {.lr = options.lr, .clip_norm = 1.0f}) {
  options_.horizon.Validate();
  if (options_.reward != "oracle") {
    ProgressOptions::FromName(options_.reward);  // validates the name
    if (!critic_ || !critic_params_) throw std::invalid_argument("reward mode " + options_.reward + " needs a critic");
  }
  if (options_.group < 2) throw std::invalid_argument("group must be >= 2, got " + std::to_string(options_.group));
  if (options_.tasks.empty())
    for (size_t t = 0; t < suite.tasks.size(); ++t) options_.tasks.push_back(static_cast<int>(t));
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
  const bool oracle = options_.reward == "oracle";
  ProgressOptions popts;
  if (!oracle) {
    popts = ProgressOptions::FromName(options_.reward);
    popts.tau = options_.tau;
    popts.frame_stride = kChunk;  // frames exist at chunk boundaries only
  }
  const int image = policy_.config().image;
  VlaPolicy::Workspace ws;
  ProgressCritic::Workspace cws;
  ProgressCritic::Batch cbatch;
  for (int it = 0; it < options_.iterations; ++it) {
    const auto start = std::chrono::steady_clock::now();
    TttIterationMetrics m{it, options_.horizon.Stage(it), 0, version_, 0, 0, 0, 0, 0, 0};
    double reward_sum = 0;
    for (int task : options_.tasks) {
      Scene& scene = scenes[task];
      const TaskSpec& spec = suite_.tasks[task];
      const int horizon = options_.horizon.Horizon(it, spec.max_steps);
      m.horizon = std::max(m.horizon, horizon);
      const auto tokens = InstructionTokenizer::Benchmark().Encode(spec.instruction);
      PolicyRollout rollout(policy_, *scene.env, *scene.renderer);
      std::vector<GroupRollout> group;
      std::optional<std::vector<double>> adv;
      for (int attempt = 0; attempt <= options_.refills && !adv; ++attempt) {
        // Test-time init states: the task's distribution, never an evaluation state.
        const uint64_t init = InitSeed(SeedUse::kTtt, (options_.seed * 100003 + static_cast<uint64_t>(it) * 1000 +
                                                       task * 10 + attempt) % kSeedRangeSize);
        group.assign(options_.group, {});
        std::vector<double> rewards;
        for (int g = 0; g < options_.group; ++g) {
          scene.env->Reset(init);
          RolloutOptions ro;
          ro.max_steps = horizon;
          ro.greedy = false;
          ro.temperature = options_.temperature;
          ro.seed = init * 31 + g + 7919 * options_.seed;
          ro.record_chunks = true;
          std::unique_ptr<ProgressEstimator> estimator;
          std::map<int, std::pair<std::vector<uint8_t>, std::vector<uint8_t>>> frames;
          bool success = false;
          if (oracle) {
            ro.on_chunk = [&](int, const uint8_t*, const uint8_t*, int) { return success = TaskSucceeded(*scene.env); };
          } else {
            estimator = std::make_unique<ProgressEstimator>(popts);
            ro.on_chunk = [&](int t, const uint8_t* a, const uint8_t* e, int S) {
              auto& f = frames[t];
              f.first.resize(image * image * 3);
              f.second.resize(image * image * 3);
              DownsampleImage(a, S, image, f.first.data());
              DownsampleImage(e, S, image, f.second.data());
              const auto q = estimator->Queries(t);
              if (q.empty()) return estimator->done();
              ProgressCritic::ResizeBatch(static_cast<int>(q.size()), critic_->config().image, &cbatch);
              for (size_t k = 0; k < q.size(); ++k) {
                const auto& fa = frames.at(q[k].first);
                const auto& fb = frames.at(q[k].second);
                critic_->SetFrame(fa.first.data(), fa.second.data(), image, &cbatch, static_cast<int>(k), 0);
                critic_->SetFrame(fb.first.data(), fb.second.data(), image, &cbatch, static_cast<int>(k), 1);
                cbatch.tokens[k] = tokens;
              }
              critic_->Forward(critic_params_->data(), cbatch, &cws);
              std::vector<double> c(q.size());
              for (size_t k = 0; k < q.size(); ++k) c[k] = cws.value(static_cast<int>(k), 0);
              return estimator->Update(t, c);
            };
          }
          group[g].result = rollout.Run(params_->data(), ro, nullptr);
          group[g].reward = oracle ? (success ? 1.0 : 0.0) : estimator->reward();
          if (estimator) m.critic_calls += estimator->critic_calls();
          rewards.push_back(group[g].reward);
          reward_sum += group[g].reward;
          ++m.rollouts;
        }
        adv = GroupAdvantages(rewards);
        if (!adv) ++m.groups_dropped;
      }
      if (!adv) continue;
      ++m.groups_used;
      // One GRPO update from every chunk of the group.
      GrpoBatch batch;
      int rows = 0;
      for (const auto& g : group) rows += g.result.chunks.size();
      nn::Vec grads = nn::Vec::Zero(policy_.num_params());
      for (size_t gi = 0; gi < group.size(); ++gi) {
        const auto& r = group[gi].result;
        for (int lo = 0; lo < r.chunks.size(); lo += kUpdateRows) {
          const int n = std::min(kUpdateRows, r.chunks.size() - lo);
          VlaPolicy::ResizeBatch(n, image, &batch.observations);
          batch.observations.images = r.chunks.images.middleRows(lo, n);
          batch.observations.proprio = r.chunks.proprio.middleRows(lo, n);
          batch.observations.tokens.assign(r.chunks.tokens.begin() + lo, r.chunks.tokens.begin() + lo + n);
          batch.tokens.assign(r.chunk_tokens.begin() + lo * kTokens, r.chunk_tokens.begin() + (lo + n) * kTokens);
          batch.logp_old.assign(r.chunk_logp.begin() + lo * kTokens, r.chunk_logp.begin() + (lo + n) * kTokens);
          batch.advantage.assign(n, (*adv)[gi]);
          nn::Vec part = nn::Vec::Zero(policy_.num_params());
          GrpoLossAndGradient(policy_, params_->data(), batch, options_.temperature, {}, &ws, part.data());
          grads += part * (static_cast<float>(n) / rows);  // the mean over all the group's tokens
        }
      }
      adam_.Step(params_, &grads);
      ++version_;
    }
    m.weight_version = version_;
    m.mean_reward = m.rollouts ? reward_sum / m.rollouts : 0.0;
    m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (report) report(m);
  }
}

}  // namespace evolve
