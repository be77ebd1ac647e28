// evolve monitor: a live terminal dashboard of a run, from its LCM traffic alone.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>

#include "deploy/cli/stop_signal.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "learner/nn/atomic_file.h"
#include "deploy/evolve/dashboard_server.h"
#include "deploy/evolve/run_monitor.h"
#include "lcmtypes/lcm_names.h"

namespace evolve::cli {

int Monitor(int argc, char** argv) {
  const std::string prog = "evolve monitor";
  FlagParser flags(prog,
                   "A live dashboard of a run from its LCM traffic (in the terminal; with --http also in a browser): every process (role, host, pid, state, last "
                   "heartbeat, throughput), iteration, stage, horizon, weight version, reward; silent processes "
                   "marked. Works from any machine on the network, or on a log played back with lcm-logplayer.");
  flags.Add("run-id", "", "run to watch (default: every run heard)");
  flags.Add("lcm-url", "", "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  flags.Add("silent-after", "3", "seconds without a heartbeat after which a process is marked silent");
  flags.Add("refresh", "1", "seconds between redraws, [0.1, 60]");
  flags.Add("duration", "0", "stop after this many seconds and print the last view (0: until Ctrl-C)");
  flags.Add("json", "", "write the view as JSON to this file every refresh period (atomically) and when stopping");
  flags.Add("http", "", "also serve the dashboard in a browser on this port (http://BIND:PORT/)");
  flags.Add("bind", "127.0.0.1", "address the --http server listens on (0.0.0.0: every interface)");
  if (!flags.Parse(argc, argv)) return 0;
  const std::string run_id = flags.Get("run-id");
  if (!run_id.empty()) {
    try {
      ValidateRunId(run_id);
    } catch (const std::invalid_argument& e) {
      throw UsageError(prog + ": --run-id: " + e.what());
    }
  }
  const double refresh = flags.GetDouble("refresh", 0.1, 60);
  const double duration = flags.GetDouble("duration", 0, 1e7);
  const std::string json_path = flags.Get("json");
  if (!json_path.empty()) CheckOutputPath(json_path, ".json", prog);
  const std::string url = ResolveLcmUrl(flags.Get("lcm-url"));
  lcm::LCM lcm(url);
  if (!lcm.good()) throw std::runtime_error("LCM did not start on '" + url + "'");
  RunMonitor monitor(&lcm, run_id, flags.GetDouble("silent-after", 0.1, 3600));
  DashboardServer dashboard(&monitor);
  if (flags.Has("http")) {
    const int port = static_cast<int>(flags.GetInt("http", 1, 65535));
    const std::string error = dashboard.Start(flags.Get("bind"), port);
    if (!error.empty()) throw std::runtime_error(prog + ": --http: " + error);
    std::fprintf(stderr, "evolve monitor: dashboard on http://%s:%d/\n", flags.Get("bind").c_str(), port);
  }
  InstallStopSignals();
  // Subscribed from here on: the line a script (or a test) can wait for.
  std::fprintf(stderr, "evolve monitor: listening for %s on %s\n", run_id.empty() ? "every run" : ("run " + run_id).c_str(),
               url.c_str());
  auto write_json = [&] {
    std::string error;
    if (!nn::AtomicWriteFile(json_path, monitor.Snapshot().dump(2) + "\n", &error))
      throw std::runtime_error("evolve monitor: --json: " + error);
  };
  const bool tty = isatty(1);
  const auto start = std::chrono::steady_clock::now();
  auto last_draw = start, last_json = start;
  while (!StopRequested()) {
    lcm.handleTimeout(50);
    const auto now = std::chrono::steady_clock::now();
    if (duration > 0 && std::chrono::duration<double>(now - start).count() >= duration) break;
    if (tty && std::chrono::duration<double>(now - last_draw).count() >= refresh) {
      std::printf("\033[H\033[2J%s", monitor.Render().c_str());
      std::fflush(stdout);
      last_draw = now;
    }
    // The snapshot, every refresh period (atomically: a reader never sees half a file).
    if (!json_path.empty() && std::chrono::duration<double>(now - last_json).count() >= refresh) {
      write_json();
      last_json = now;
    }
  }
  std::printf("%s", monitor.Render().c_str());
  if (!json_path.empty()) write_json();
  return 0;
}

}  // namespace evolve::cli
