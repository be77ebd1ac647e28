// evolve bench learner: how far one learner scales (issue 15 §6). It measures, in one
// process and one thread, what the learner spends per rollout of a synchronous run
// (decoding the rollout, its share of the group's GRPO update, of the weight set's encoding
// and of the checkpoint written each iteration) and the bytes of a rollout, of its critic
// requests and of a weight set on the wire; from them and a per-actor rollout rate it
// prints the number of actors at which the learner saturates and the network traffic of a
// run at 8, 64 and 512 actors against 1 GbE and 10 GbE. The model's inputs are all printed;
// only the per-actor rate is taken from a flag (measured by `evolve bench ttt`).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "deploy/cli/flag_parser.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "evolve/critic_reply_t.hpp"
#include "evolve/critic_request_t.hpp"
#include "evolve/rollout_t.hpp"
#include "learner/grpo_update.h"
#include "learner/instruction_tokenizer.h"
#include "learner/nn/adam.h"
#include "learner/nn/checkpoint.h"
#include "learner/rollout_codec.h"
#include "learner/vla_policy.h"
#include "learner/weights_payload.h"

namespace evolve::cli {
namespace {

// A rollout as an actor records it: `chunks` rows of network input, the tokens the policy
// samples at temperature 1.0 and their log-probabilities.
RolloutResult SampledRollout(const VlaPolicy& policy, const nn::Vec& params, int chunks, std::mt19937_64& rng) {
  RolloutResult r;
  const int image = policy.config().image;
  VlaPolicy::ResizeBatch(chunks, image, &r.chunks);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (int i = 0; i < r.chunks.images.size(); ++i) r.chunks.images.data()[i] = std::round(u(rng) * 255) / 255;
  r.chunks.proprio.setZero();
  for (auto& t : r.chunks.tokens) t = InstructionTokenizer::Benchmark().Encode("put the bowl on the plate");
  VlaPolicy::Workspace ws;
  policy.Forward(params.data(), r.chunks, &ws);
  r.chunk_tokens = policy.head().Sample(ws.logits, 1.0f, rng);
  const nn::Mat lp = policy.head().LogProb(ws.logits, r.chunk_tokens, 1.0f);
  r.chunk_logp.assign(lp.data(), lp.data() + lp.size());
  r.steps = chunks * kChunk;
  return r;
}

}  // namespace

int BenchLearner(int argc, char** argv) {
  FlagParser flags("evolve bench learner",
                   "The learner's cost per rollout and the bytes a run moves, and from them the number of actors "
                   "at which one learner saturates and the traffic at 8, 64 and 512 actors.");
  flags.Add("policy", "", "policy checkpoint (default: the default policy, randomly initialised)");
  flags.Add("steps", "170", "control steps per rollout (the oneshot runs' means: object 169, spatial 165, goal 216, long 378), [8, 4096]");
  flags.Add("critic-calls", "10.3", "critic calls per rollout (oneshot means: object 10.3, spatial 9.7, goal 13.1, long 23.4), [0, 1000]");
  flags.Add("group", "8", "rollouts per group, [2, 64]");
  flags.Add("tasks", "10", "groups per iteration (one per task), [1, 100]");
  flags.Add("actor-rollouts-per-s", "3.7",
            "rollouts per second one actor produces on one core (measured: `evolve bench ttt`, object, 7.33 rollouts/s "
            "on this machine's two cores), (0, 1000]");
  flags.Add("threads", "1", "threads of the GRPO update (TttConfig::update_threads), [1, 64]");
  flags.Add("reps", "5", "repetitions of each timing (the median is used), [1, 1000]");
  if (!flags.Parse(argc, argv)) return 0;
  const int steps = static_cast<int>(flags.GetInt("steps", 8, 4096));
  const double calls = flags.GetDouble("critic-calls", 0, 1000);
  const int G = static_cast<int>(flags.GetInt("group", 2, 64));
  const int T = static_cast<int>(flags.GetInt("tasks", 1, 100));
  const double actor_rate = flags.GetDouble("actor-rollouts-per-s", 1e-6, 1000);
  const int reps = static_cast<int>(flags.GetInt("reps", 1, 1000));
  const int threads = static_cast<int>(flags.GetInt("threads", 1, 64));
  const std::string prog = "evolve bench learner";

  std::unique_ptr<VlaPolicy> policy;
  nn::Vec params;
  std::string architecture;
  if (flags.Get("policy").empty()) {
    policy = std::make_unique<VlaPolicy>();
    policy->Init(&params, 1);
    architecture = policy->architecture();
  } else {
    LoadedPolicy loaded = LoadPolicyFlag(flags.Get("policy"), prog, "policy");
    policy = std::move(loaded.policy);
    params = loaded.checkpoint.params;
    architecture = loaded.checkpoint.architecture;
  }
  const int chunks = (steps + kChunk - 1) / kChunk;
  const int image = policy->config().image;
  std::mt19937_64 rng(7);
  std::vector<RolloutResult> group;
  for (int i = 0; i < G; ++i) group.push_back(SampledRollout(*policy, params, chunks, rng));

  // On the wire: a rollout, a critic request (two frames), a weight set.
  rollout_t wire{};
  EncodeRolloutChunks(group[0], image, 128, &wire);
  wire.run_id = "bench";
  const double rollout_bytes = wire.getEncodedSize();
  critic_request_t req{};
  req.run_id = "bench";
  req.frame_size = image * image * 6;
  req.frame_a.assign(req.frame_size, 0);
  req.frame_b.assign(req.frame_size, 0);
  req.instruction = "put the bowl on the plate";
  critic_reply_t reply{};
  reply.run_id = "bench";
  reply.worker = "critic-host-12345";
  reply.target = "actor-host-12345";
  const double critic_bytes = req.getEncodedSize() + reply.getEncodedSize();  // a request and its answer
  const std::vector<uint8_t> weights = EncodeWeights(architecture, params);
  const double weight_bytes = weights.size();

  // The learner's work, one thread.
  RolloutResult decoded;
  std::string error;
  const double decode_s = MedianSeconds(reps, [&] {
    if (!DecodeRolloutChunks(wire, image, &decoded, &error)) throw std::runtime_error("decode: " + error);
  });
  std::vector<GroupMember> members;
  for (int i = 0; i < G; ++i) members.push_back({&group[i], (i % 2 ? 1.0 : -1.0)});
  nn::Adam adam(params.size(), {.lr = 3e-5f});
  VlaPolicy::Workspace ws;
  nn::Vec trained = params;
  const double update_s = MedianSeconds(reps, [&] { GrpoUpdate(*policy, &trained, &adam, members, 1.0f, 1, &ws, {.threads = threads}); });
  const double encode_s = MedianSeconds(reps, [&] { (void)EncodeWeights(architecture, trained); });
  const std::string ckpt =
      (std::filesystem::temp_directory_path() / ("evolve_bench_learner_" + std::to_string(getpid()) + ".ckpt")).string();
  const double checkpoint_s = MedianSeconds(reps, [&] {
    if (!nn::SaveCheckpoint(ckpt, {architecture, trained, {}, "{}"}, &error)) throw std::runtime_error(error);
  });
  std::filesystem::remove(ckpt);

  const double per_rollout_s = decode_s + update_s / G + (encode_s + checkpoint_s) / (static_cast<double>(T) * G);
  const double capacity = 1.0 / per_rollout_s;  // rollouts/s one learner thread absorbs
  const double saturation = capacity / actor_rate;
  std::printf("inputs (medians of %d; the GRPO update on %d thread(s), the rest on one):\n", reps, threads);
  std::printf("  rollout: %d steps, %d chunks, %.1f KB on the wire; critic traffic %.1f calls x %.1f KB\n", steps,
              chunks, rollout_bytes / 1e3, calls, critic_bytes / 1e3);
  std::printf("  weight set: %.2f MB (%d parameters), one multicast per iteration of %d groups x %d rollouts\n",
              weight_bytes / 1e6, policy->num_params(), T, G);
  std::printf("  learner: decode %.2f ms per rollout, GRPO update %.1f ms per group (%.1f ms per rollout), "
              "weight encoding %.1f ms and checkpoint %.1f ms per iteration\n",
              decode_s * 1e3, update_s * 1e3, update_s * 1e3 / G, encode_s * 1e3, checkpoint_s * 1e3);
  std::printf("  actor: %.2f rollouts/s per core (flag --actor-rollouts-per-s)\n", actor_rate);
  std::printf("one learner absorbs %.1f rollouts/s: it saturates at %.0f actors\n\n", capacity, saturation);
  std::printf("traffic when every actor runs at its rate (the learner side keeping up: %s):\n",
              "beyond the saturation point that takes more learner threads or processes");
  std::printf("%8s %12s %14s %12s %13s %8s %8s %9s\n", "actors", "rollouts/s", "rollouts MB/s", "critic MB/s",
              "weights MB/s", "1 GbE", "10 GbE", "learners");
  for (int n : {8, 64, 512}) {
    const double rate = n * actor_rate;
    const double in = rate * rollout_bytes / 1e6, crit = rate * calls * critic_bytes / 1e6;
    const double w = rate / (static_cast<double>(T) * G) * weight_bytes / 1e6;
    const double total = in + crit + w;
    std::printf("%8d %12.1f %14.1f %12.1f %13.2f %7.0f%% %7.0f%% %9.0f\n", n, rate, in, crit, w, 100 * total / 125.0,
                100 * total / 1250.0, std::ceil(rate / capacity));
  }
  std::printf("(a link's share when all three streams share one segment (125 / 1250 MB/s); rollouts converge on the "
              "learner's link, critic traffic on the critic workers', the weights are one multicast per iteration; "
              "learners: threads at this one's rate)\n");
  return 0;
}

}  // namespace evolve::cli
