// evolve netcheck: LCM between two hosts, measured (issue 18 §5). `echo` answers a peer's
// pings and counts the chunks of its bursts; `probe` sends pings (latency p50/p99, loss),
// then one weight-sized burst of chunks paced as the learner paces its weights (bandwidth,
// chunks lost), and prints one line (and JSON). deploy/slurm/smoke.sbatch runs it between
// every pair of nodes. Authenticated like a run when $EVOLVE_AUTH_KEY_FILE is set.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "deploy/cli/flag_parser.h"
#include "deploy/cli/stop_signal.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "evolve/chunk_t.hpp"
#include "evolve/netcheck_t.hpp"
#include "learner/nn/atomic_file.h"
#include "lcmtypes/chunking.h"
#include "lcmtypes/heartbeat_publisher.h"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve::cli {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

netcheck_t Message(const std::string& run, const std::string& sender, const std::string& target, const std::string& kind,
                   int64_t seq) {
  netcheck_t m{};
  m.utime = NowMicros();
  m.run_id = run;
  m.sender = sender;
  m.target = target;
  m.kind = kind;
  m.seq = seq;
  return m;
}

struct Burst {
  std::set<int> indices;
  int count = 0;
  int64_t bytes = 0, first_us = 0, last_us = 0;
};

int Echo(lcm::LCM* lcm, const std::string& run, const std::string& id, double duration) {
  const std::string request = RunChannel(run, "NETCHECK"), reply = RunChannel(run, "NETCHECK_REPLY");
  std::map<std::pair<std::string, int64_t>, Burst> bursts;
  long pings = 0;
  TypedSubscription<chunk_t> chunks(
      lcm, RunChannel(run, "BURST"),
      [&](const chunk_t& c) {
        if (c.kind != "burst") return;
        Burst& b = bursts[{c.sender, c.object_id}];
        const int64_t now = NowMicros();
        if (b.indices.insert(c.index).second) b.bytes += c.size;
        b.count = c.count;
        if (b.first_us == 0) b.first_us = now;
        b.last_us = now;
      },
      nullptr, RunScope{run});
  TypedSubscription<netcheck_t> in(
      lcm, request,
      [&](const netcheck_t& m) {
        if (m.target != id) return;
        if (m.kind == "ping") {
          ++pings;
          netcheck_t p = Message(run, id, m.sender, "pong", m.seq);
          PublishSigned(lcm, reply, p);
        } else if (m.kind == "report_request") {
          netcheck_t r = Message(run, id, m.sender, "report", m.seq);
          const Burst& b = bursts[{m.sender, m.seq}];
          r.chunks = static_cast<int32_t>(b.indices.size());
          r.chunks_sent = b.count;
          r.span_us = b.last_us - b.first_us;
          r.bytes = b.bytes;
          PublishSigned(lcm, reply, r);
        }
      },
      nullptr, RunScope{run});
  InstallStopSignals();
  std::fprintf(stderr, "evolve netcheck: echo %s listening\n", id.c_str());
  const auto start = Clock::now();
  while (!StopRequested() && (duration <= 0 || Seconds(start) < duration)) lcm->handleTimeout(50);
  std::fprintf(stderr, "evolve netcheck: echo %s answered %ld pings\n", id.c_str(), pings);
  return 0;
}

int Probe(lcm::LCM* lcm, const std::string& run, const std::string& id, const std::string& peer, int pings,
          double burst_mb, double pace_mb_per_s, const std::string& json_path, const std::string& prog) {
  const std::string request = RunChannel(run, "NETCHECK"), reply = RunChannel(run, "NETCHECK_REPLY");
  std::map<int64_t, Clock::time_point> sent;
  std::vector<double> rtt_ms;
  netcheck_t report{};
  bool have_report = false;
  const int64_t burst_id = NowMicros();
  TypedSubscription<netcheck_t> in(
      lcm, reply,
      [&](const netcheck_t& m) {
        if (m.target != id || m.sender != peer) return;
        if (m.kind == "pong") {
          auto it = sent.find(m.seq);
          if (it == sent.end()) return;
          rtt_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - it->second).count());
          sent.erase(it);
        } else if (m.kind == "report" && m.seq == burst_id) {
          report = m;
          have_report = true;
        }
      },
      nullptr, RunScope{run});
  // The peer may start a moment later: wait (at most 10 s) until a first ping is answered.
  const auto start = Clock::now();
  bool reached = false;
  for (int64_t seq = -1; !reached && Seconds(start) < 10; --seq) {
    sent[seq] = Clock::now();
    PublishSigned(lcm, request, Message(run, id, peer, "ping", seq));
    const auto until = Clock::now() + std::chrono::milliseconds(200);
    while (Clock::now() < until && rtt_ms.empty()) lcm->handleTimeout(10);
    reached = !rtt_ms.empty();
  }
  if (!reached) throw std::runtime_error(prog + ": peer " + peer + " never answered on run " + run + " (is its echo running, on the same URL and key?)");
  rtt_ms.clear();
  sent.clear();
  // Pings, 5 ms apart, each answered or lost.
  for (int i = 0; i < pings; ++i) {
    sent[i] = Clock::now();
    PublishSigned(lcm, request, Message(run, id, peer, "ping", i));
    const auto until = Clock::now() + std::chrono::milliseconds(5);
    while (Clock::now() < until) lcm->handleTimeout(1);
  }
  const auto drain = Clock::now();
  while (!sent.empty() && Seconds(drain) < 1.0) lcm->handleTimeout(10);
  const size_t lost = sent.size();
  // One weight-sized burst, paced like the learner's weights.
  const std::vector<uint8_t> payload(static_cast<size_t>(burst_mb * 1e6), 0x5a);
  const std::vector<chunk_t> chunks = SplitIntoChunks({run, id, 1, "burst", burst_id}, payload, 60000);
  const auto burst_start = Clock::now();
  PublishChunks(lcm, RunChannel(run, "BURST"), chunks, {}, pace_mb_per_s * 1e6);
  const double send_s = Seconds(burst_start);
  const auto ask = Clock::now();
  while (!have_report && Seconds(ask) < 5) {
    PublishSigned(lcm, request, Message(run, id, peer, "report_request", burst_id));
    const auto until = Clock::now() + std::chrono::milliseconds(300);
    while (Clock::now() < until && !have_report) lcm->handleTimeout(10);
  }
  const double span_s = have_report ? std::max(report.span_us, int64_t{1}) * 1e-6 : 0;
  nlohmann::json out = {{"probe", id},
                        {"peer", peer},
                        {"pings", pings},
                        {"ping_loss", pings ? double(lost) / pings : 0.0},
                        {"rtt_ms_p50", Percentile(rtt_ms, 0.5)},
                        {"rtt_ms_p99", Percentile(rtt_ms, 0.99)},
                        {"burst_mb", burst_mb},
                        {"burst_chunks", chunks.size()},
                        {"burst_chunks_received", have_report ? report.chunks : 0},
                        {"burst_loss", have_report ? 1.0 - double(report.chunks) / chunks.size() : 1.0},
                        {"burst_mb_per_s", have_report ? report.bytes / 1e6 / span_s : 0.0},
                        {"burst_send_s", send_s}};
  std::printf("%s -> %s: ping loss %.1f%%, rtt p50 %.2f ms p99 %.2f ms; %.1f MB burst: %d/%zu chunks, %.0f MB/s%s\n",
              id.c_str(), peer.c_str(), 100 * out["ping_loss"].get<double>(), out["rtt_ms_p50"].get<double>(),
              out["rtt_ms_p99"].get<double>(), burst_mb, out["burst_chunks_received"].get<int>(), chunks.size(),
              out["burst_mb_per_s"].get<double>(), have_report ? "" : " (no report from the peer)");
  if (!json_path.empty()) {
    std::string error;
    if (!nn::AtomicWriteFile(json_path, out.dump(2) + "\n", &error)) throw std::runtime_error(prog + ": --json: " + error);
  }
  // What a run would suffer: lost pings are lost jobs and acks (retransmitted), a burst that
  // loses a quarter of its chunks is weights fetched again and again.
  const bool bad = !have_report || out["ping_loss"].get<double>() > 0.05 || out["burst_loss"].get<double>() > 0.25;
  if (bad)
    std::printf("FAIL: too much lost; raise net.core.rmem_max and the URL's recv_buf_size (evolve doctor), lower "
                "pace_mb_per_s, or check the multicast route between these hosts\n");
  return bad ? 1 : 0;
}

}  // namespace

int Netcheck(int argc, char** argv) {
  const std::string prog = "evolve netcheck";
  FlagParser flags(prog,
                   "LCM between two hosts, measured: `evolve netcheck --mode echo --id B` on one, `evolve netcheck "
                   "--mode probe --id A --peer B` on the other: ping loss and round-trip latency (p50, p99), then a "
                   "weight-sized burst of chunks paced like the learner's weights (chunks lost, MB/s). The check "
                   "deploy/slurm/smoke.sbatch runs between every pair of nodes.");
  flags.Add("mode", "", "echo or probe (required)");
  flags.Add("id", "", "this end's name (required)");
  flags.Add("peer", "", "probe: the echo's --id");
  flags.Add("run-id", "netcheck", "channel scope, as a run id");
  flags.Add("lcm-url", "", "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  flags.Add("pings", "200", "probe: pings to send, 5 ms apart, [1, 100000]");
  flags.Add("burst-mb", "7.5", "probe: burst size in MB (a weight set is 7.5), [0.06, 1000]");
  flags.Add("pace-mb-per-s", "100", "probe: pace of the burst, as TttConfig::pace_mb_per_s, [0.1, 10000]");
  flags.Add("duration", "0", "echo: seconds to serve (0: until SIGINT/SIGTERM)");
  flags.Add("json", "", "probe: write the measurements to this file");
  flags.AddSwitch("insecure", "run without a run key even where the LCM URL leaves the host");
  if (!flags.Parse(argc, argv)) return 0;
  const std::string mode = flags.Get("mode"), id = flags.Get("id"), run = flags.Get("run-id");
  if (mode != "echo" && mode != "probe") throw UsageError(prog + ": --mode must be echo or probe, got '" + mode + "'");
  if (id.empty()) throw UsageError(prog + ": --id is required (a name for this end)");
  try {
    ValidateRunId(run);
  } catch (const std::invalid_argument& e) {
    throw UsageError(prog + ": --run-id: " + e.what());
  }
  const std::string json_path = flags.Get("json");
  if (!json_path.empty()) CheckOutputPath(json_path, ".json", prog);
  const std::string url = ResolveLcmUrl(flags.Get("lcm-url"));
  RequireKeyOrInsecure(url, flags.Switch("insecure"), prog);
  lcm::LCM lcm(url);
  if (!lcm.good()) throw std::runtime_error("LCM did not start on '" + url + "'");
  if (mode == "echo") return Echo(&lcm, run, id, flags.GetDouble("duration", 0, 1e7));
  if (flags.Get("peer").empty()) throw UsageError(prog + ": --peer is required with --mode probe (the echo's --id)");
  return Probe(&lcm, run, id, flags.Get("peer"), static_cast<int>(flags.GetInt("pings", 1, 100000)),
               flags.GetDouble("burst-mb", 0.06, 1000), flags.GetDouble("pace-mb-per-s", 0.1, 10000), json_path, prog);
}

}  // namespace evolve::cli
