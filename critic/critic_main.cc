// evolve-critic: one worker of the critic pool. Thin main: parse flags, load the critic,
// serve until SIGINT/SIGTERM.
#include <cstdio>
#include <vector>

#include "coordinator/ttt_config.h"
#include "critic/critic_checkpoints.h"
#include "critic/critic_worker.h"
#include "deploy/cli/flag_parser.h"
#include "deploy/cli/process_summary.h"
#include "deploy/cli/run_main.h"
#include "deploy/cli/stop_signal.h"
#include "lcmtypes/heartbeat_publisher.h"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "learner/nn/checkpoint.h"

int main(int argc, char** argv) {
  using namespace evolve;
  FlagParser flags("evolve-critic", "A critic worker: batches the run's critic requests and answers them.");
  flags.Add("lcm-url", "", "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  flags.Add("run-id", "", "run id", true);
  flags.Add("critic", "", "critic checkpoint, or several (comma-separated): an ensemble of one architecture", true);
  flags.Add("config", "", "the run's configuration (JSON): its critic_ensemble and critic_ensemble_k apply to several critics");
  flags.Add("ensemble", "min", "with several critics, how their answers become one: min, mean or mean-std (default: the --config's, else min)");
  flags.Add("ensemble-k", "1", "the k of --ensemble mean-std (standard deviations subtracted), [0, 10] (default: the --config's, else 1)");
  flags.Add("id", "", "worker id (default critic-<host>-<pid>)");
  flags.Add("max-batch", "32", "largest batch, [1, 1024]");
  flags.Add("max-wait-ms", "0", "longest wait for a batch to fill, milliseconds (0: none; whatever is queued when the worker is free)");
  flags.Add("max-queue", "256", "requests held at most; beyond it the newest are shed (the client resends), [1, 65536]");
  flags.Add("out", "", "run directory: at exit the worker's counters and time shares go to OUT/processes/<id>.json");
  flags.Add("encoding-cache", "256", "frame encodings kept so each frame is encoded once, [0, 65536] (0: both frames of every pair)");
  flags.AddSwitch("insecure", "run without a run key ($EVOLVE_AUTH_KEY_FILE) even where the LCM URL leaves the host");
  return RunMain("evolve-critic", [&]() -> int {
    if (!flags.Parse(argc, argv)) return 0;
    ValidateRunId(flags.Get("run-id"));
    // One critic, or an ensemble of several of one architecture.
    CriticCheckpoints critics;
    const std::string load_error = LoadCriticCheckpoints(flags.Get("critic"), &critics);
    if (!load_error.empty()) throw UsageError("evolve-critic: --critic: " + load_error);
    const std::vector<EnsembleScorer::Member> members = critics.Members();
    // The ensemble rule: the run's configuration, unless the flags say otherwise.
    EnsembleRule ensemble;
    std::string rule = "min";
    double k = 1.0;
    if (!flags.Get("config").empty()) {
      try {
        const TttConfig c = TttConfig::FromFile(flags.Get("config"));
        rule = c.critic_ensemble;
        k = c.critic_ensemble_k;
      } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("evolve-critic: --config: ") + e.what());
      }
    }
    if (flags.Has("ensemble")) rule = flags.Get("ensemble");
    if (flags.Has("ensemble-k")) k = flags.GetDouble("ensemble-k", 0, 10);
    try {
      ensemble = EnsembleRule::FromName(rule, k);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("evolve-critic: --ensemble: ") + e.what());
    }
    RequireKeyOrInsecure(ResolveLcmUrl(flags.Get("lcm-url")), flags.Switch("insecure"), "evolve-critic");
    lcm::LCM lcm(ResolveLcmUrl(flags.Get("lcm-url")));
    if (!lcm.good()) throw std::runtime_error("LCM did not start on '" + ResolveLcmUrl(flags.Get("lcm-url")) + "'");
    const std::string id = flags.Get("id").empty() ? ProcessId("critic") : flags.Get("id");
    CriticWorkerOptions o;
    o.ensemble = ensemble;
    o.max_batch = static_cast<int>(flags.GetInt("max-batch", 1, 1024));
    o.max_wait_ms = flags.GetDouble("max-wait-ms", 0, 1000);
    o.encoding_cache = static_cast<int>(flags.GetInt("encoding-cache", 0, 65536));
    o.max_queue = static_cast<int>(flags.GetInt("max-queue", 1, 65536));
    if (members.size() > 1)
      std::fprintf(stderr, "evolve-critic: an ensemble of %zu critics, rule %s (k %g)\n", members.size(), o.ensemble.name().c_str(), o.ensemble.k);
    CriticWorker worker(&lcm, flags.Get("run-id"), id, members, o);
    InstallStopSignals();
    std::fprintf(stderr, "evolve-critic %s: serving run %s\n", id.c_str(), flags.Get("run-id").c_str());
    while (!StopRequested()) worker.Poll(100);
    worker.PublishHeartbeat("stopping");
    if (!flags.Get("out").empty()) WriteProcessSummary(flags.Get("out"), id, "critic", true, -1, 0, worker.Counters());
    std::fprintf(stderr, "evolve-critic %s: stopped after %ld requests in %ld batches\n", id.c_str(), worker.requests(),
                 worker.batches());
    return 0;
  });
}
