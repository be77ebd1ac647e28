#include "deploy/evolve/ttt_launch.h"
#include "deploy/evolve/cli_common.h"
#include "learner/sft_dataset.h"

#include "learner/nn/atomic_file.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/role_keys.h"

#include <sys/stat.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "deploy/cli/flag_parser.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/cli/stop_signal.h"
#include "evolve/learner_status_t.hpp"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve::cli {
namespace {

struct StatusWatch {
  long long accepted = 0;
  int64_t version = 0;
  void On(const learner_status_t& m) {
    accepted = std::max<long long>(accepted, m.rollouts_accepted);
    version = std::max(version, m.weight_version);
  }
};

std::vector<nlohmann::json> ReadMetrics(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
      break;  // a line being written
    }
  }
  return out;
}

// The coordinator's run_state.json in `out`; an empty object when there is none.
nlohmann::json RunState(const std::string& out) {
  std::ifstream f(out + "/run_state.json");
  const nlohmann::json j = f ? nlohmann::json::parse(f, nullptr, false) : nlohmann::json();
  return j.is_object() ? j : nlohmann::json::object();
}

// The coordinator's run_state.json says the run is over (its processes may exit first).
bool RunStateDone(const std::string& out) {
  try {
    return RunState(out).value("done", false);
  } catch (const nlohmann::json::exception&) {  // "done" not a boolean
    return false;
  }
}

std::string LcmLoggerPath() {
  for (const char* p : {"/usr/bin/lcm-logger", "/usr/local/bin/lcm-logger"})
    if (access(p, X_OK) == 0) return p;
  throw std::runtime_error("--log needs lcm-logger (Debian package liblcm-bin)");
}


// Keys of the run configuration that a resumed run may change: how many iterations (a
// finished run continues to more; the plan, the learning rate and the horizon's stages do not
// depend on the total), which of them are kept, and how the processes talk and watch each
// other (synchronous runs are a function of their seeds whatever those are). Any other key
// decides what the run learns and must stay as the run began.
const std::set<std::string> kResumeMayChange = {
    "iterations",         "checkpoint_every", "actor_timeout_s",  "deadman_s",     "heartbeat_period_s",
    "job_timeout_s",      "status_period_s",  "retransmit_first_s", "retransmit_max_s", "pace_mb_per_s",
    "chunk_bytes",        "frames_hz",        "envs_per_actor",   "jobs_per_actor"};

// A resume must go on with the configuration the run began with, except kResumeMayChange;
// `iterations` may not go below what the run has done. A finished run continued to more
// iterations: its end's evaluation becomes that kept point's (the same weights) or is dropped,
// so that the new end is evaluated.
void CheckResumedConfig(const TttLaunch& l, const std::string& program) {
  const std::string path = l.out + "/config.json";
  if (access(path.c_str(), R_OK) != 0) return;  // cut off before it was written
  TttConfig stored_config;
  try {
    stored_config = TttConfig::FromFile(path);
  } catch (const std::invalid_argument& e) {
    throw UsageError(program + ": --resume: " + path + ": " + e.what());
  }
  const nlohmann::json stored = nlohmann::json::parse(stored_config.ToJson()), now = nlohmann::json::parse(l.config.ToJson());
  std::vector<std::string> changed;
  for (const auto& [key, value] : now.items()) {
    if (kResumeMayChange.count(key)) continue;
    const nlohmann::json before = stored.contains(key) ? stored[key] : nlohmann::json();
    if (before != value) changed.push_back(key + " " + before.dump() + " -> " + value.dump());
  }
  if (!changed.empty()) {
    std::string list;
    for (const std::string& c : changed) list += (list.empty() ? "" : ", ") + c;
    throw UsageError(program + ": --resume: the run in " + l.out + " began with another configuration (" + list +
                     "); a resumed run may change only the iterations, checkpoint_every and the transport's timings; "
                     "start a new run for the rest");
  }
  nlohmann::json state = RunState(l.out);
  const int done = state.value("iterations_done", 0);
  if (l.config.iterations < done)
    throw UsageError(program + ": --resume: the run in " + l.out + " has done " + std::to_string(done) +
                     " iterations; iterations " + std::to_string(l.config.iterations) + " would undo them");
  if (l.config.iterations > stored_config.iterations) {
    const std::string why = RetireEndEvaluation(l.out, stored_config.iterations, l.config.checkpoint_every);
    if (!why.empty()) throw UsageError(program + ": --resume: " + why);
    std::printf("continuing the run from %d to %d iterations\n", stored_config.iterations, l.config.iterations);
  }
  // Not finished any more (the launcher and the coordinator read this to know the run is over).
  if (state.value("done", false) && l.config.iterations > done) {
    state["done"] = false;
    std::string error;
    if (!nn::AtomicWriteFile(l.out + "/run_state.json", state.dump(2) + "\n", &error))
      throw UsageError(program + ": --resume: " + error);
  }
}
}  // namespace

std::string StoredRunId(const std::string& out) {
  for (const char* file : {"/run.json", "/coordinator_state.json"}) {
    std::ifstream f(out + file);
    if (!f) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(f);
      if (j.contains("run_id")) return j["run_id"].get<std::string>();
    } catch (const nlohmann::json::exception&) {
    }
  }
  return "";
}

DemoFrames AnchorFrames(const TttConfig& config, int image, const std::string& program) {
  SftDataset data;
  try {
    data.Load({config.demo_data}, config.demo_per_task, image);
  } catch (const std::exception& e) {
    throw UsageError(program + ": config key 'demo_data': " + e.what());
  }
  if (data.frames().empty())
    throw UsageError(program + ": config key 'demo_data': " + config.demo_data + " holds no demonstration frames");
  return DemoFrames::FromDataset(data, config.demo_frames);
}

void AttachDemoAnchor(const TttConfig& config, const VlaPolicy& policy, LocalTtt* ttt, const std::string& program) {
  if (config.demo_loss <= 0) return;
  ttt->SetDemoAnchor(std::make_unique<DemoAnchor>(policy, AnchorFrames(config, policy.config().image, program),
                                                  config.demo_loss, config.demo_batch, config.seed));
}

void PrepareRunDirectory(const TttLaunch& l, const std::string& program) {
  // What a run leaves in its directory; any of them means the directory holds a run.
  std::string found;
  for (const char* file : {"run.json", "coordinator_state.json", "run_state.json", "metrics.jsonl", "rollouts.jsonl", "policy_latest.ckpt"})
    if (found.empty() && access((l.out + "/" + file).c_str(), F_OK) == 0) found = file;
  if (!found.empty() && !l.resume) {
    throw UsageError(program + ": --out: " + l.out + " holds a previous run (" + found +
                     "); give --resume to continue it, or choose another directory");
  }
  if (l.resume) {
    if (found.empty()) throw UsageError(program + ": --resume: " + l.out + " holds no run to continue");
    const std::string stored = StoredRunId(l.out);
    if (!stored.empty() && stored != l.run_id)
      throw UsageError(program + ": --resume: " + l.out + " holds run '" + stored + "', not '" + l.run_id + "'");
    CheckResumedConfig(l, program);
  }
  mkdir(l.out.c_str(), 0755);
  mkdir((l.out + "/logs").c_str(), 0755);
  struct stat st {};
  if (stat(l.out.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || access(l.out.c_str(), W_OK) != 0)
    throw UsageError(program + ": --out: cannot write the run directory " + l.out);
  // A fresh random key for every run (kept on resume), handed to every process through the
  // environment, unless the user gave one or asked for none.
  // The learner's and the coordinator's signing key pairs (keys/) are made for every run
  // that is not --insecure; each secret key goes to its own process only (--sign-key).
  const char* given = std::getenv("EVOLVE_AUTH_KEY_FILE");
  if (!l.insecure) {
    const bool make_key = !(given && *given) && !std::getenv("EVOLVE_AUTH_KEY");
    if (const std::string why = MakeRunKeys(l.out, make_key); !why.empty()) throw UsageError(program + ": " + why);
    if (make_key) setenv("EVOLVE_AUTH_KEY_FILE", (l.out + "/run.key").c_str(), 1);
    setenv("EVOLVE_ROLE_KEYS_DIR", (l.out + "/keys").c_str(), 1);
  }
  std::string error;
  if (!nn::AtomicWriteFile(l.out + "/config.json", l.config.ToJson() + "\n", &error) ||
      !nn::AtomicWriteFile(l.out + "/run.json", nlohmann::json({{"run_id", l.run_id}}).dump() + "\n", &error))
    throw UsageError(program + ": --out: " + error);
  // The anchor's frames, for the learner (which reads no HDF5); the same on every resume.
  if (l.config.demo_loss > 0) {
    const LoadedPolicy p = LoadPolicyFlag(l.policy, program, "policy");
    const DemoFrames frames = AnchorFrames(l.config, p.policy->config().image, program);
    if (!frames.Save(l.out + "/demo_anchor.bin", &error)) throw UsageError(program + ": --out: " + error);
  }
}

TttRunResult RunDistributed(const TttLaunch& l, bool verbose) {
  TttRunResult result;
  const std::string bin = ExecutableDir();
  std::vector<std::string> common = {"--lcm-url", l.lcm_url, "--run-id", l.run_id};
  if (l.insecure) common.push_back("--insecure");
  auto args = [&](const std::string& exe, std::vector<std::string> extra) {
    std::vector<std::string> a = {bin + "/" + exe};
    a.insert(a.end(), common.begin(), common.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const std::string config = l.out + "/config.json";
  // The learner and the coordinator sign with their own keys (made by PrepareRunDirectory).
  auto signing = [&](const std::string& role, std::vector<std::string> a) {
    if (!l.insecure) {
      a.push_back("--sign-key");
      a.push_back(l.out + "/keys/" + role + ".sign.key");
    }
    return a;
  };
  if (!l.resume) std::remove((l.out + "/metrics.jsonl").c_str());
  ProcessGroup g;
  std::vector<size_t> critics, actors;
  if (l.log || l.log_all) {
    std::string run = l.run_id;
    for (auto& ch : run) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    const std::string channels = l.log_all ? "EVOLVE_" + run + "_.*"
                                           : "EVOLVE_" + run + "_(HEARTBEAT|STAGE|STATUS|JOB|ACK|RESEND|CRITIC_REP|ESTOP|ESTOP_ACK|FRAME)";
    g.Spawn("lcm-logger", {LcmLoggerPath(), "-q", "-f", "--lcm-url=" + l.lcm_url, "--channel=" + channels, l.out + "/lcm.log"},
            l.out + "/logs/lcm-logger.log");
  }
  for (int i = 0; i < l.critics; ++i)
    critics.push_back(g.Spawn("critic-" + std::to_string(i), args("evolve-critic", {"--critic", l.critic, "--config", config, "--out", l.out}),
                              l.out + "/logs/critic-" + std::to_string(i) + ".log"));
  const size_t learner =
      g.Spawn("learner", args("evolve-learner", signing("learner", {"--config", config, "--out", l.out, "--policy", l.policy})),
              l.out + "/logs/learner.log");
  for (int i = 0; i < l.actors; ++i)
    actors.push_back(g.Spawn("actor-" + std::to_string(i), args("evolve-actor", {"--config", config, "--out", l.out}),
                             l.out + "/logs/actor-" + std::to_string(i) + ".log"));
  const size_t coordinator =
      g.Spawn("coordinator", args("evolve-coordinator", signing("coordinator", {"--config", config, "--out", l.out})),
              l.out + "/logs/coordinator.log");

  lcm::LCM lcm(l.lcm_url);
  StatusWatch watch;
  long malformed = 0;
  std::unique_ptr<TypedSubscription<learner_status_t>> status;
  if (lcm.good())
    status = std::make_unique<TypedSubscription<learner_status_t>>(
        &lcm, RunChannel(l.run_id, "STATUS"), [&](const learner_status_t& m) { watch.On(m); },
        &malformed, RunScope{l.run_id, nullptr}, "learner");
  // A resumed run's iterations done before: on the bar, not in its rate.
  size_t shown = l.resume ? ReadMetrics(l.out + "/metrics.jsonl").size() : 0;
  std::unique_ptr<ProgressBar> bar;
  if (verbose)
    bar = std::make_unique<ProgressBar>("ttt " + l.config.suite, l.config.iterations, static_cast<long>(shown));
  const auto start = std::chrono::steady_clock::now();
  auto fail = [&](const std::string& why) {
    result.error = why;
    g.StopAll();
    result.processes = g.processes();
    return result;
  };
  while (true) {
    if (lcm.good()) lcm.handleTimeout(100);
    else std::this_thread::sleep_for(std::chrono::milliseconds(100));
    g.Reap();
    if (StopRequested()) return fail("interrupted (Ctrl-C): every process was stopped");
    const auto metrics = ReadMetrics(l.out + "/metrics.jsonl");
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (bar) {
      std::ostringstream note;
      if (!metrics.empty()) {
        const auto& m = metrics.back();
        note << "stage " << m["stage"].get<int>() << " horizon " << m["horizon"].get<int>() << " reward "
             << std::fixed;
        note.precision(3);
        note << m["mean_reward"].get<double>() << " ";
      }
      note.precision(2);
      note << "version " << watch.version << " rollouts " << watch.accepted << " ("
           << watch.accepted / std::max(1.0, elapsed) << "/s)";
      bar->Add(static_cast<long>(metrics.size() - shown), note.str());
      shown = metrics.size();
    }
    const auto& ps = g.processes();
    if (!ps[coordinator].running || RunStateDone(l.out)) break;
    if (!ps[learner].running) return fail("the learner exited (" + ProcessGroup::Describe(ps[learner]) + ")");
    bool any_actor = false;
    for (size_t a : actors) any_actor |= ps[a].running;
    if (!any_actor) return fail("every actor exited");
  }
  if (bar) bar->Finish();
  g.Wait(coordinator, 30);
  const auto& cp = g.processes()[coordinator];
  if (!WIFEXITED(cp.status) || WEXITSTATUS(cp.status) != 0)
    return fail("the coordinator failed (" + ProcessGroup::Describe(cp) + ")");
  // The learner and the actors finish by themselves once they see the run's end.
  g.Wait(learner, 30);
  for (size_t a : actors) g.Wait(a, 20);
  for (size_t c : critics) g.Signal(c, SIGTERM);
  for (size_t c : critics) g.Wait(c, 5);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the logger records the last heartbeats
  g.StopAll();
  result.processes = g.processes();
  for (const auto& m : ReadMetrics(l.out + "/metrics.jsonl")) {
    result.rollouts += m["rollouts"].get<long long>();
    result.seconds = m.value("elapsed_s", result.seconds + m["seconds"].get<double>());
    result.weight_version = m["weight_version"].get<int64_t>();
  }
  nlohmann::json procs = nlohmann::json::array();
  for (const auto& p : result.processes)
    procs.push_back({{"name", p.name}, {"pid", p.pid}, {"exit", ProcessGroup::Describe(p)},
                     {"peak_rss_mb", p.peak_rss_kb / 1024.0}, {"log", p.log}});
  std::ofstream(l.out + "/processes.json", std::ios::trunc) << procs.dump(2) << "\n";
  const auto& lp = g.processes()[learner];
  if (!WIFEXITED(lp.status) || WEXITSTATUS(lp.status) != 0)
    return fail("the learner did not finish cleanly (" + ProcessGroup::Describe(lp) + ")");
  result.finished = true;
  return result;
}

std::string RetireEndEvaluation(const std::string& run_dir, int iterations, int checkpoint_every) {
  const std::string after = run_dir + "/eval_after.json";
  if (access(after.c_str(), F_OK) != 0) return "";
  const std::string kept_eval = IterationEvalPath(run_dir, iterations);
  const bool kept = checkpoint_every > 0 && iterations % checkpoint_every == 0 && access(kept_eval.c_str(), F_OK) != 0;
  if (kept ? std::rename(after.c_str(), kept_eval.c_str()) != 0 : std::remove(after.c_str()) != 0)
    return "cannot move " + after + " aside: " + std::strerror(errno);
  return "";
}

std::string IterationEvalPath(const std::string& run_dir, int iterations) {
  char name[40];
  std::snprintf(name, sizeof name, "/eval_iter_%04d.json", iterations);
  return run_dir + name;
}

}  // namespace evolve::cli
