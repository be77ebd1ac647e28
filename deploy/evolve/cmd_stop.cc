// evolve stop: the emergency stop of a run (issue 18 §3). Publishes a stop (or, with
// --resume, the resume) on EVOLVE_<RUN>_ESTOP, authenticated with the run key, ten times a
// second until every live actor, learner and coordinator of the run (learned from their
// heartbeats) has acknowledged it, and prints who halted when. An actor acknowledges a
// stop only once its motion has halted, so "halted" is the time from the first publish
// to that acknowledgement, on the actor's clock (one host: exact; several hosts: plus
// their clock offset, so the local round trip is shown too). With --run-dir the command is
// also signed with the operator's key (keys/operator.sign.key): processes of a run with
// role keys obey a resume only when it is, so a process that holds only the run key can
// stop the run but never restart it.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "deploy/cli/flag_parser.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "evolve/ack_t.hpp"
#include "evolve/estop_t.hpp"
#include "evolve/heartbeat_t.hpp"
#include "learner/nn/atomic_file.h"
#include "lcmtypes/heartbeat_publisher.h"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct Process {
  std::string role, host, state;
  bool acked = false;
  double halted_ms = 0;      // first publish to the process's acknowledgement, its clock
  double round_trip_ms = 0;  // first publish to the acknowledgement's arrival here
};

}  // namespace

int Stop(int argc, char** argv) {
  const std::string prog = "evolve stop";
  FlagParser flags(prog,
                   "Emergency stop of a run: every actor stops commanding motion within a control step, abandons its "
                   "rollout (never trained on; the job runs again after the resume) and takes no job; the coordinator "
                   "and the learner pause. Repeated until every live process has acknowledged. --resume goes on from "
                   "where the run stood. Exit 0 when every process acknowledged, 1 when one did not.");
  flags.Add("run-id", "", "the run to stop (required)");
  flags.AddSwitch("resume", "lift the stop instead");
  flags.Add("reason", "", "a line every process logs with the stop");
  flags.Add("lcm-url", "", "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  flags.Add("run-dir", "", "the run's directory: its run.key authenticates the stop (when $EVOLVE_AUTH_KEY_FILE is not set) and keys/operator.sign.key signs it (a resume must be signed)");
  flags.AddSwitch("insecure", "send without a run key even where the LCM URL leaves the host (a run with a key drops it)");
  flags.Add("discover", "1.5", "seconds to listen for the run's processes (their heartbeats) before finishing, [0.1, 60]");
  flags.Add("timeout", "10", "seconds to keep repeating before giving up on a silent process, [0.5, 600]");
  flags.Add("json", "", "write who acknowledged and when to this file");
  if (!flags.Parse(argc, argv)) return 0;
  const std::string run_id = flags.Get("run-id");
  if (run_id.empty()) throw UsageError(prog + ": --run-id is required (the run's id, as `evolve monitor` shows it)");
  try {
    ValidateRunId(run_id);
  } catch (const std::invalid_argument& e) {
    throw UsageError(prog + ": --run-id: " + e.what());
  }
  const double discover = flags.GetDouble("discover", 0.1, 60);
  const double timeout = flags.GetDouble("timeout", 0.5, 600);
  const std::string json_path = flags.Get("json");
  if (!json_path.empty()) CheckOutputPath(json_path, ".json", prog);
  const std::string run_dir = flags.Get("run-dir");
  if (!run_dir.empty() && !std::getenv("EVOLVE_AUTH_KEY_FILE")) {
    const std::string key = run_dir + "/run.key";
    const std::string why = MessageAuth::CheckKeyFile(key);
    if (!why.empty()) throw UsageError(prog + ": --run-dir: " + why);
    setenv("EVOLVE_AUTH_KEY_FILE", key.c_str(), 1);
  }
  const std::string operator_key = run_dir.empty() ? "" : run_dir + "/keys/operator.sign.key";
  if (!operator_key.empty() && access(operator_key.c_str(), F_OK) == 0 && !std::getenv("EVOLVE_SIGN_KEY_FILE"))
    setenv("EVOLVE_SIGN_KEY_FILE", operator_key.c_str(), 1);
  else if (flags.Switch("resume") && !std::getenv("EVOLVE_SIGN_KEY_FILE"))
    std::fprintf(stderr, "%s: warning: no operator key (RUN_DIR/keys/operator.sign.key; give --run-dir): a run with role "
                 "keys ignores an unsigned resume\n", prog.c_str());
  const std::string url = ResolveLcmUrl(flags.Get("lcm-url"));
  RequireKeyOrInsecure(url, flags.Switch("insecure"), prog);
  lcm::LCM lcm(url);
  if (!lcm.good()) throw std::runtime_error("LCM did not start on '" + url + "'");

  const bool stop = !flags.Switch("resume");
  estop_t cmd{};
  cmd.utime = NowMicros();
  cmd.run_id = run_id;
  cmd.sender = ProcessId("stop");
  cmd.seq = cmd.utime;  // unique per command
  cmd.stop = stop;
  cmd.reason = flags.Get("reason");
  std::map<std::string, Process> procs;
  long malformed = 0;
  TypedSubscription<heartbeat_t> beats(
      &lcm, RunChannel(run_id, "HEARTBEAT"),
      [&](const heartbeat_t& h) {
        if (h.role != "actor" && h.role != "learner" && h.role != "coordinator") return;  // critics command nothing
        if (h.state == "stopping") return;  // leaving the run
        Process& p = procs[h.sender];
        p.role = h.role;
        p.host = h.host;
        p.state = h.state;
      },
      &malformed, RunScope{run_id});
  const auto start = Clock::now();
  TypedSubscription<ack_t> acks(
      &lcm, RunChannel(run_id, "ESTOP_ACK"),
      [&](const ack_t& a) {
        if (a.target != cmd.sender || a.seq != cmd.seq) return;
        Process& p = procs[a.sender];
        if (p.acked) return;
        p.acked = true;
        p.halted_ms = (a.utime - cmd.utime) / 1e3;
        p.round_trip_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      },
      &malformed, RunScope{run_id});
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  auto all_acked = [&] {
    for (const auto& [id, p] : procs)
      if (!p.acked && !p.role.empty()) return false;
    return true;
  };
  auto next = start;
  while (elapsed() < timeout) {
    if (Clock::now() >= next) {
      PublishSigned(&lcm, RunChannel(run_id, "ESTOP"), cmd);
      next = Clock::now() + std::chrono::milliseconds(100);
    }
    lcm.handleTimeout(10);
    if (elapsed() >= discover && !procs.empty() && all_acked()) break;
  }
  // One line per process; then the halt latencies of the actors.
  std::printf("%-40s %-12s %-10s %12s %14s\n", "process", "role", "acked", stop ? "halted_ms" : "resumed_ms",
              "round_trip_ms");
  nlohmann::json out = {{"run_id", run_id}, {"command", stop ? "stop" : "resume"}, {"processes", nlohmann::json::array()}};
  std::vector<double> actor_ms;
  std::vector<std::string> silent;
  for (const auto& [id, p] : procs) {
    if (p.role.empty()) continue;  // an acknowledgement from a process never heard beating
    if (p.acked) {
      std::printf("%-40s %-12s %-10s %12.1f %14.1f\n", id.c_str(), p.role.c_str(), "yes", p.halted_ms, p.round_trip_ms);
      if (p.role == "actor") actor_ms.push_back(p.halted_ms);
    } else {
      std::printf("%-40s %-12s %-10s %12s %14s\n", id.c_str(), p.role.c_str(), "NO", "-", "-");
      silent.push_back(id);
    }
    out["processes"].push_back({{"id", id}, {"role", p.role}, {"host", p.host}, {"acked", p.acked},
                                {"halted_ms", p.halted_ms}, {"round_trip_ms", p.round_trip_ms}});
  }
  out["actors"] = actor_ms.size();
  out["halted_ms_p50"] = Percentile(actor_ms, 0.5);
  out["halted_ms_max"] = actor_ms.empty() ? 0.0 : *std::max_element(actor_ms.begin(), actor_ms.end());
  out["unacknowledged"] = silent;
  if (procs.empty()) {
    std::fprintf(stderr, "%s: no process of run %s was heard on %s within %.1f s (a wrong run id, URL or key?)\n",
                 prog.c_str(), run_id.c_str(), url.c_str(), timeout);
  } else if (!actor_ms.empty()) {
    std::printf("%s %zu actors: %s p50 %.1f ms, max %.1f ms\n", stop ? "stopped" : "resumed", actor_ms.size(),
                stop ? "halted" : "resumed", out["halted_ms_p50"].get<double>(), out["halted_ms_max"].get<double>());
  }
  for (const std::string& id : silent)
    std::fprintf(stderr, "%s: %s did not acknowledge within %.1f s\n", prog.c_str(), id.c_str(), timeout);
  if (!json_path.empty()) {
    std::string error;
    if (!nn::AtomicWriteFile(json_path, out.dump(2) + "\n", &error)) throw std::runtime_error(prog + ": --json: " + error);
  }
  return procs.empty() || !silent.empty() ? 1 : 0;
}

}  // namespace evolve::cli
