// The distributed system end to end (DESIGN.md sections 2 and 3): `evolve ttt` starts a
// coordinator, a learner, critic workers and actors as separate processes over udpm:// on
// a port of the test's own, and the tests check what the run left: every iteration's
// metrics, no job or group lost, every actor on the learner's final weights (same version
// and checksum), the oracle never consulted. Then the same with an actor killed with
// SIGKILL mid-iteration, and with 10% of the datagrams dropped inside a network
// namespace (iptables' statistic match; skipped where the test cannot create one).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <nlohmann/json.hpp>
#include <queue>
#include <set>
#include <atomic>
#include <random>
#include <regex>
#include <thread>

#include "critic/progress_critic.h"
#include "evolve/job_t.hpp"
#include "evolve/learner_status_t.hpp"
#include "evolve/rollout_t.hpp"
#include "lcmtypes/chunking.h"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/typed_subscription.h"
#include "evolve/heartbeat_t.hpp"
#include "lcmtypes/role_keys.h"
#include "deploy/cli/process_group.h"
#include "learner/demo_frames.h"
#include "learner/nn/checkpoint.h"
#include "learner/vla_policy.h"
#include "lcmtypes/heartbeat_publisher.h"
#include "evolve/critic_reply_t.hpp"
#include "learner/weights_payload.h"

namespace evolve {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

bool Sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()) == 0; }

class DistributedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("evolve_dist_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::string error;
    VlaPolicy policy;
    nn::Vec p(policy.num_params());
    policy.Init(&p, 3);
    ASSERT_TRUE(nn::SaveCheckpoint(dir_ / "policy.ckpt", {policy.architecture(), p, {}, "{}"}, &error)) << error;
    ProgressCritic critic;
    nn::Vec c(critic.num_params());
    critic.Init(&c, 5);
    // The output bias (the last parameter) made positive: an untrained critic that sees some
    // progress in every pair, varying with the frames, so groups get unequal rewards and
    // the learner updates.
    c[c.size() - 1] = 0.3f;
    ASSERT_TRUE(nn::SaveCheckpoint(dir_ / "critic.ckpt", {critic.architecture(), c, {}, "{}"}, &error)) << error;
    // A port per test process and test, so ctest's parallel runs never meet.
    port_ = 7800 + (getpid() % 150) * 2 + (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name())
                                                   .size() % 2);
    run_id_ = "dist" + std::to_string(getpid());
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  void WriteConfig(const json& config) { std::ofstream(dir_ / "config.json") << config.dump(); }

  // The command line of one role of this test's run: the program in the build, the LCM URL
  // (default: Url()), the run id, then `extra`.
  std::vector<std::string> RoleArgs(const std::string& exe, std::vector<std::string> extra,
                                    const std::string& url = "") const {
    std::vector<std::string> a = {std::string(EVOLVE_BIN_DIR) + "/" + exe, "--lcm-url", url.empty() ? Url() : url,
                                  "--run-id", run_id_};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }

  std::string Url() const { return "udpm://239.255.76.97:" + std::to_string(port_) + "?ttl=0&recv_buf_size=8388608"; }

  std::vector<std::string> TttArgs(int actors, int critics, const std::string& run_id = "",
                                   const std::string& out = "run") const {
    return {EVOLVE_BIN_DIR "/evolve", "ttt", "--policy", dir_ / "policy.ckpt", "--critic", dir_ / "critic.ckpt",
            "--config", dir_ / "config.json", "--out", dir_ / out, "--no-eval", "--actors", std::to_string(actors),
            "--critics", std::to_string(critics), "--run-id", run_id.empty() ? run_id_ : run_id, "--lcm-url", Url()};
  }

  // `evolve ttt` on one actor and one critic worker into dir_ / "run" (continuing the run
  // there with `resume`), its output in dir_ / log: how it ended ("exit 0"), or "did not
  // finish in N s".
  std::string RunTttOnOneActor(bool resume, const std::string& log, int timeout_s = 240) {
    std::vector<std::string> args = TttArgs(1, 1, run_id_, "run");
    if (resume) args.push_back("--resume");
    ProcessGroup g;
    const size_t t = g.Spawn("ttt", args, dir_ / log);
    if (!g.Wait(t, timeout_s)) return "did not finish in " + std::to_string(timeout_s) + " s";
    return ProcessGroup::Describe(g.processes()[t]);
  }

  static json Read(const fs::path& p) {
    std::ifstream f(p);
    EXPECT_TRUE(f) << p;
    return f ? json::parse(f) : json();
  }

  // Everything a finished run must show; `actors` that finished must hold the final weights.
  // Waits until `file` (a process's log) holds `text`: a readiness line, instead of a
  // fixed sleep. False after `timeout_s`.
  static bool WaitForText(const fs::path& file, const std::string& text, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      std::ifstream f(file);
      const std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      if (all.find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  // processes.json for a run whose processes this test started itself: each process's real
  // exit, so that CheckRun sees them; the ones the test killed on purpose are marked.
  static void RecordExits(const ProcessGroup& g, const fs::path& run, const std::set<size_t>& killed = {}) {
    json procs = json::array();
    for (size_t i = 0; i < g.processes().size(); ++i) {
      const auto& p = g.processes()[i];
      procs.push_back({{"name", p.name}, {"exit", ProcessGroup::Describe(p)}, {"killed_by_test", killed.count(i) > 0}});
    }
    std::ofstream(run / "processes.json") << procs.dump(2);
  }
  // Every process's final counters of the run, summed per role: "actor.jobs_refused" etc.
  std::map<std::string, double> SummedCounters(const std::string& out = "run") {
    std::map<std::string, double> sum;
    for (const auto& e : fs::directory_iterator(dir_ / out / "processes")) {
      const json s = Read(e.path());
      for (const auto& [k, v] : s["counters"].items()) sum[s["role"].get<std::string>() + "." + k] += v.get<double>();
    }
    return sum;
  }
  void CheckRun(int iterations, int tasks, int min_finished_actors, const std::string& out = "run") {
    const fs::path run = dir_ / out;
    std::ifstream metrics(run / "metrics.jsonl");
    int lines = 0;
    for (std::string line; std::getline(metrics, line);) {
      const json m = json::parse(line);
      EXPECT_EQ(m["iteration"].get<int>(), lines);
      EXPECT_GE(m["rollouts"].get<int>(), tasks * 8);  // every group of the iteration, refills included
      ++lines;
    }
    EXPECT_EQ(lines, iterations);
    const json state = Read(run / "run_state.json");
    EXPECT_TRUE(state["done"].get<bool>());
    EXPECT_EQ(state["iterations_done"].get<int>(), iterations);
    EXPECT_EQ(state["groups_unfinished"].get<int>(), 0) << state.dump();  // no group lost
    const int64_t version = state["weight_version"].get<int64_t>();
    EXPECT_EQ(version, state["groups_used"].get<int64_t>());  // one update per used group, none twice
    EXPECT_GT(version, 0) << "no group was used: the weights never changed";
    json learner;
    std::vector<json> actors;
    for (const auto& e : fs::directory_iterator(run / "processes")) {
      const json s = Read(e.path());
      if (s["role"] == "learner") learner = s;
      if (s["role"] == "actor") actors.push_back(s);
    }
    ASSERT_FALSE(learner.is_null());
    EXPECT_EQ(learner["weight_version"].get<int64_t>(), version);
    int finished = 0;
    for (const json& a : actors) {
      EXPECT_EQ(a["counters"]["oracle_calls"].get<double>(), 0) << a.dump();  // no oracle in a TTT reward
      if (!a["finished"].get<bool>()) continue;
      ++finished;
      EXPECT_EQ(a["weight_version"], learner["weight_version"]) << a.dump();
      EXPECT_EQ(a["weight_checksum"], learner["weight_checksum"]) << a.dump();
    }
    EXPECT_GE(finished, min_finished_actors);
    const json procs = Read(run / "processes.json");
    EXPECT_FALSE(procs.empty()) << "processes.json lists no process";
    for (const auto& p : procs)
      if (!p.value("killed_by_test", false)) {
        EXPECT_EQ(p["exit"], "exit 0") << p.dump();
      }
  }

  // `evolve ttt` of `config` (two iterations) with one actor and one critic worker into
  // dir_ / "run": it finishes cleanly and ends on the weights of `evolve ttt-local`.
  void RunOnOneActorAndMatchTttLocal(const json& config) {
    WriteConfig(config);
    ASSERT_EQ(RunTttOnOneActor(false, "ttt.log"), "exit 0") << "see " << dir_ / "ttt.log";
    CheckRun(2, 2, 1);
    ExpectTheWeightsOfTttLocal("run");
  }

  // How many parameters of the run in dir_ / "run" differ from where `evolve ttt-local` ends
  // on `config` without `key` (a lever's run against the same run without the lever).
  long ParamsDifferingFromLocalWithout(const json& config, const std::string& key) {
    json without = config;
    without.erase(key);
    const fs::path path = dir_ / ("config_without_" + key + ".json");
    std::ofstream(path) << without.dump();
    const nn::Vec with = RunWeights("run"), other = TttLocalWeights(path, "without_" + key);
    EXPECT_EQ(with.size(), other.size());
    long differ = 0;
    for (Eigen::Index i = 0; i < with.size() && i < other.size(); ++i) differ += with[i] != other[i];
    return differ;
  }

  // Retransmissions, weight fetches and critic resends summed over every process.
  double Recoveries() const {
    double total = 0;
    for (const auto& e : fs::directory_iterator(dir_ / "run" / "processes")) {
      const json s = Read(e.path());
      for (const char* k : {"retransmissions", "weight_fetches", "critic_resends", "resends_served"})
        if (s["counters"].contains(k)) total += s["counters"][k].get<double>();
    }
    return total;
  }

  // The weights `evolve ttt-local` (one process) ends on for `config` and this test's
  // checkpoints, run into dir_ / out.
  nn::Vec TttLocalWeights(const fs::path& config, const std::string& out, const std::string& critics = "") {
    ProcessGroup local;
    const size_t l = local.Spawn("ttt-local",
                                 {EVOLVE_BIN_DIR "/evolve", "ttt-local", "--suite", "object", "--policy", dir_ / "policy.ckpt",
                                  "--critic", critics.empty() ? (dir_ / "critic.ckpt").string() : critics, "--config", config,
                                  "--out", dir_ / out},
                                 dir_ / (out + ".log"));
    EXPECT_TRUE(local.Wait(l, 300));
    EXPECT_EQ(ProcessGroup::Describe(local.processes()[l]), "exit 0") << "see " << dir_ / (out + ".log");
    return RunWeights(out);
  }
  // The final weights of the run in dir_ / out.
  nn::Vec RunWeights(const std::string& out) {
    nn::Checkpoint c;
    std::string error;
    EXPECT_TRUE(nn::LoadCheckpoint(dir_ / out / "policy_latest.ckpt", "", &c, &error)) << error;
    return c.params;
  }

  // `evolve ttt-local` on this test's config and checkpoints must end on the weights of the
  // run in `out`, parameter for parameter.
  void ExpectTheWeightsOfTttLocal(const std::string& out) {
    const nn::Vec local = TttLocalWeights(dir_ / "config.json", "local"), run = RunWeights(out);
    ASSERT_EQ(run.size(), local.size());
    long differ = 0;
    for (Eigen::Index i = 0; i < run.size(); ++i) differ += run[i] != local[i];
    EXPECT_EQ(differ, 0) << "of " << run.size() << " parameters, the run in " << out << " against one process";
  }

  void RunWithLoss(double probability);

  fs::path dir_;
  int port_ = 0;
  std::string run_id_;
};

// A relay between two LCM networks that delivers every message twice and out of order
// (each copy after its own random delay of 0-30 ms), in both directions; weight chunks go
// once (reordered): doubling 7.5 MB bursts through one relay thread on two loaded cores
// overruns the receivers' buffers, which tests loss (done elsewhere), not duplication. It
// remembers what it published so that it never relays its own copies back.
class DuplicatingRelay {
 public:
  DuplicatingRelay(const std::string& url_a, const std::string& url_b) : a_(url_a), b_(url_b) {
    a_.subscribe(".*", &DuplicatingRelay::FromA, this);
    b_.subscribe(".*", &DuplicatingRelay::FromB, this);
    thread_ = std::thread([this] { Loop(); });
  }
  ~DuplicatingRelay() {
    stop_ = true;
    thread_.join();
  }
  long relayed() const { return relayed_; }

 private:
  struct Pending {
    std::chrono::steady_clock::time_point due;
    bool to_b;
    std::string channel;
    std::vector<uint8_t> data;
    bool operator>(const Pending& o) const { return due > o.due; }
  };
  void Take(bool to_b, const lcm::ReceiveBuffer* rb, const std::string& channel) {
    const uint64_t h = Fnv1a64(static_cast<const uint8_t*>(rb->data), rb->data_size) ^ std::hash<std::string>()(channel);
    auto& mine = to_b ? sent_a_ : sent_b_;  // what this relay put on the network it came from
    if (auto it = mine.find(h); it != mine.end()) {
      mine.erase(it);  // the echo of one copy this relay published
      return;
    }
    const auto* p = static_cast<const uint8_t*>(rb->data);
    const int copies = channel.size() > 8 && channel.compare(channel.size() - 8, 8, "_WEIGHTS") == 0 ? 1 : 2;
    for (int copy = 0; copy < copies; ++copy)
      queue_.push({std::chrono::steady_clock::now() + std::chrono::milliseconds(rng_() % 30), to_b, channel,
                   std::vector<uint8_t>(p, p + rb->data_size)});
  }
  void FromA(const lcm::ReceiveBuffer* rb, const std::string& channel) { Take(true, rb, channel); }
  void FromB(const lcm::ReceiveBuffer* rb, const std::string& channel) { Take(false, rb, channel); }
  void Loop() {
    while (!stop_) {
      // Drain both networks, then release what is due.
      int got = 0;
      while (a_.handleTimeout(0) > 0) ++got;
      while (b_.handleTimeout(0) > 0) ++got;
      if (!got && queue_.empty()) b_.handleTimeout(1);
      while (!queue_.empty() && queue_.top().due <= std::chrono::steady_clock::now()) {
        const Pending m = queue_.top();
        queue_.pop();
        const uint64_t h = Fnv1a64(m.data.data(), m.data.size()) ^ std::hash<std::string>()(m.channel);
        (m.to_b ? sent_b_ : sent_a_).insert(h);  // every copy echoes back once; one entry absorbs it
        (m.to_b ? b_ : a_).publish(m.channel, m.data.data(), static_cast<unsigned>(m.data.size()));
        ++relayed_;
      }
    }
  }
  lcm::LCM a_, b_;
  std::priority_queue<Pending, std::vector<Pending>, std::greater<Pending>> queue_;
  std::multiset<uint64_t> sent_a_, sent_b_;
  std::mt19937 rng_{5};
  std::atomic<bool> stop_{false};
  std::atomic<long> relayed_{0};
  std::thread thread_;
};

// The whole file as text ("" when it cannot be read).
std::string TextOf(const fs::path& p) {
  std::ifstream f(p);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// The pids of this run's processes whose command line names `program` ("evolve-actor";
// "evolve-" for every role), from /proc.
std::vector<pid_t> PidsOf(const std::string& program, const std::string& run_id) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = TextOf(e.path() / "cmdline");
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    if (cmd.find(program) != std::string::npos && cmd.find(" " + run_id + " ") != std::string::npos)
      out.push_back(std::stoi(name));
  }
  return out;
}

std::vector<pid_t> ActorPids(const std::string& run_id) { return PidsOf("evolve-actor", run_id); }

int LinesOf(const fs::path& p) {
  std::ifstream f(p);
  int n = 0;
  for (std::string line; std::getline(f, line);) ++n;
  return n;
}

// Waits, at most `limit_s` seconds, for the first line of the run's metrics while process
// `watched` of `g` keeps running; false when it ended first.
bool FirstIterationEnds(ProcessGroup& g, size_t watched, const fs::path& metrics, int limit_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(limit_s);
  while (LinesOf(metrics) < 1 && std::chrono::steady_clock::now() < deadline) {
    if (g.Wait(watched, 0.05)) return false;
  }
  return true;
}

// Waits, in place of a fixed sleep, until a run is inside its second iteration: the first
// iteration has ended (metrics.jsonl has a line) and a rollout of the next one has reached
// the learner (rollouts.jsonl grew past its length at that moment). False when `watched`
// exits first or after limit_s.
bool SecondIterationUnderway(ProcessGroup& g, size_t watched, const fs::path& run, int limit_s) {
  if (!FirstIterationEnds(g, watched, run / "metrics.jsonl", limit_s)) return false;
  const int first = LinesOf(run / "rollouts.jsonl");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(limit_s);
  while (LinesOf(run / "rollouts.jsonl") <= first) {
    if (std::chrono::steady_clock::now() >= deadline || g.Wait(watched, 0.02)) return false;
  }
  return true;
}

// Polls `ready` every 50 ms for up to limit_s (a readiness signal in place of a fixed sleep).
bool WaitUntil(const std::function<bool()>& ready, double limit_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  while (!ready()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

TEST_F(DistributedTest, ThreeActorsTwoCriticsOverUdpmFinishWithNoJobLostAndOneWeightSet) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 2}, {"max_horizon", 72},
               {"horizon_stages", false}});
  ProcessGroup g;
  const size_t ttt = g.Spawn("ttt", TttArgs(3, 2), dir_ / "ttt.log");
  ASSERT_TRUE(g.Wait(ttt, 240)) << "the run did not finish in 240 s";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  CheckRun(2, 2, 3);
  // The offline audit replays every rollout the learner accepted, from the run directory alone.
  const auto counters = SummedCounters();
  ASSERT_GT(counters.at("learner.rollouts_accepted"), 0);
  // The profile of issue 15 §2: where each role's wall time went, in processes/*.json.
  for (const char* k : {"actor.time_physics_s", "actor.time_render_s", "actor.time_policy_s", "actor.time_critic_s",
                        "actor.time_wall_s", "critic.time_score_s", "learner.time_update_s", "learner.time_receive_s"})
    EXPECT_GT(counters.count(k) ? counters.at(k) : 0.0, 0) << k;
  EXPECT_GT(counters.count("critic.requests") ? counters.at("critic.requests") : 0.0, 0)
      << "the critic workers write their summaries too";
  if (counters.count("actor.time_wall_s")) {
    EXPECT_LT(counters.at("actor.time_physics_s") + counters.at("actor.time_render_s") + counters.at("actor.time_policy_s"),
              counters.at("actor.time_wall_s"));
  }
  EXPECT_EQ(counters.at("learner.rollouts_logged"), counters.at("learner.rollouts_accepted"));
  EXPECT_EQ(counters.at("learner.rollout_log_failures"), 0);
  ProcessGroup audit;
  const size_t a = audit.Spawn("audit", {EVOLVE_BIN_DIR "/evolve", "audit", "--run", (dir_ / "run").string()},
                               dir_ / "audit.log");
  ASSERT_TRUE(audit.Wait(a, 120));
  ASSERT_EQ(ProcessGroup::Describe(audit.processes()[a]), "exit 0") << "see " << dir_ / "audit.log";
  const json report = Read(dir_ / "run" / "audit.json");
  EXPECT_EQ(report["rollouts"].get<double>(), counters.at("learner.rollouts_accepted"));
  EXPECT_EQ(report["unstable_mismatch"].get<int>(), 0);
  EXPECT_EQ(report["torn_lines"].get<int>(), 0);
  const json& rows = report["iterations"];
  ASSERT_GE(rows.size(), 3u) << "at least two sampling versions and the whole run";
  EXPECT_EQ(rows.back()["iteration"].get<int>(), -1);
  EXPECT_EQ(rows.back()["rollouts"].get<double>(), counters.at("learner.rollouts_accepted"));
  // The within-group ranking: every row says how many pairs it ranked, and the accuracy is a
  // share where there were some, null where there were none.
  for (const auto& row : rows) {
    ASSERT_TRUE(row.contains("ranked_pairs") && row.contains("pair_accuracy") && row.contains("hacked_progress")) << row;
    if (row["ranked_pairs"].get<int>() > 0)
      EXPECT_TRUE(row["pair_accuracy"].get<double>() >= 0 && row["pair_accuracy"].get<double>() <= 1) << row;
    else
      EXPECT_TRUE(row["pair_accuracy"].is_null()) << row;
    // The mean reward of the oracle's successes and of its failures: a reward where the row
    // had that outcome, null where it had none.
    ASSERT_TRUE(row.contains("reward_of_successes") && row.contains("reward_of_failures")) << row;
    for (const char* k : {"reward_of_successes", "reward_of_failures"})
      EXPECT_TRUE(row[k].is_null() || (row[k].get<double>() >= 0 && row[k].get<double>() <= 1)) << k << " " << row;
  }
  // Per task: each task's rows sum to the run's rollouts, and each ends with its whole run.
  double by_task = 0;
  for (const auto& row : report["by_task"])
    if (row["iteration"].get<int>() == -1) by_task += row["rollouts"].get<double>();
  EXPECT_EQ(by_task, counters.at("learner.rollouts_accepted"));
  EXPECT_TRUE(fs::file_size(dir_ / "run" / "audit.png") > 1000) << "the plot is drawn";
  EXPECT_TRUE(fs::file_size(dir_ / "run" / "audit_tasks.png") > 1000) << "the per-task plot is drawn";
  for (const char* left : {"audit.png.gp", "audit.png.dat", "audit_tasks.png.gp", "audit_tasks.png.dat"})
    EXPECT_FALSE(fs::exists(dir_ / "run" / left)) << left << ": only the plot is left beside it";
  // One replay thread instead of the default two (and three), every rollout replayed again
  // (--no-replays): the same table, byte for byte. Then from the file of replays the first
  // audit left (every rollout taken from it, nothing replayed), and from that file cut off
  // in the middle of a line as a killed audit leaves it (the rest replayed): the same table.
  const std::string first = TextOf(dir_ / "run" / "audit.json");
  auto audit_again = [&](const std::string& name, std::vector<std::string> extra) {
    const std::string json_path = (dir_ / (name + ".json")).string();
    std::vector<std::string> args = {EVOLVE_BIN_DIR "/evolve", "audit", "--run", (dir_ / "run").string(), "--json",
                                     json_path, "--plot", (dir_ / "a.png").string(), "--task-plot",
                                     (dir_ / "b.png").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    ProcessGroup again;
    const size_t w = again.Spawn("audit", args, dir_ / (name + ".log"));
    EXPECT_TRUE(again.Wait(w, 120));
    EXPECT_EQ(ProcessGroup::Describe(again.processes()[w]), "exit 0") << "see " << dir_ / (name + ".log");
    EXPECT_EQ(TextOf(json_path), first) << name << " against the first audit";
    return TextOf(dir_ / (name + ".log"));
  };
  for (const char* workers : {"1", "3"}) audit_again("audit_w" + std::string(workers), {"--workers", workers, "--no-replays"});
  const std::string replays = (dir_ / "run" / "audit_replays.jsonl").string();
  const long n = static_cast<long>(report["rollouts"].get<double>());
  const std::string all = std::to_string(n) + " of " + std::to_string(n) + " rollouts replayed before";
  EXPECT_NE(audit_again("audit_cached", {}).find(all), std::string::npos) << TextOf(dir_ / "audit_cached.log");
  fs::resize_file(replays, fs::file_size(replays) / 2);
  const std::string cut = audit_again("audit_cut", {});
  EXPECT_EQ(cut.find(all), std::string::npos) << "half the file gave every rollout: " << cut;
  EXPECT_NE(cut.find(" to replay"), std::string::npos) << cut;
}

// Synchronous GRPO (the default): a run is a function of its seeds alone. The same run on
// one actor and one critic worker, then on three actors and two workers beside two
// processes that keep both cores busy, must end on the same weights bit for bit, from the
// same rollouts with the same rewards; and so must `evolve ttt-local`, the single-process
// loop, on the same config. (The asynchronous pipeline is timing-dependent:
// which weights sample a job and the order updates land in change with the load.)
TEST_F(DistributedTest, ASynchronousRunEndsOnTheSameWeightsWhateverTheLoadOrTheProcessesAsInOneProcess) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 3}, {"max_horizon", 64},
               {"horizon_stages", false}, {"synchronous", true}});
  ProcessGroup quiet;
  const size_t a = quiet.Spawn("ttt", TttArgs(1, 1, run_id_ + "a", "run_a"), dir_ / "ttt_a.log");
  ASSERT_TRUE(quiet.Wait(a, 240)) << "the run did not finish in 240 s";
  ASSERT_EQ(ProcessGroup::Describe(quiet.processes()[a]), "exit 0") << "see " << dir_ / "ttt_a.log";
  ProcessGroup loaded;
  for (int i = 0; i < 2; ++i) loaded.Spawn("burn", {"/bin/sh", "-c", "while :; do :; done"}, dir_ / "burn.log");
  const size_t b = loaded.Spawn("ttt", TttArgs(3, 2, run_id_ + "b", "run_b"), dir_ / "ttt_b.log");
  ASSERT_TRUE(loaded.Wait(b, 400)) << "the run did not finish in 400 s";
  ASSERT_EQ(ProcessGroup::Describe(loaded.processes()[b]), "exit 0") << "see " << dir_ / "ttt_b.log";
  loaded.StopAll();
  CheckRun(3, 2, 1, "run_a");
  CheckRun(3, 2, 3, "run_b");
  auto learner = [&](const std::string& out) {
    for (const auto& e : fs::directory_iterator(dir_ / out / "processes")) {
      const json s = Read(e.path());
      if (s["role"] == "learner") return s;
    }
    return json();
  };
  const json la = learner("run_a"), lb = learner("run_b");
  EXPECT_EQ(la["weight_version"], lb["weight_version"]);
  EXPECT_EQ(la["weight_checksum"], lb["weight_checksum"]) << "the same seeds, other weights";
  // The learner applied steps while later groups of their iteration were still rolled out
  // (one actor: the second task's group is sampled after the first's is complete), and
  // still ended on the same weights.
  EXPECT_GT(la["counters"]["steps_overlapped"].get<double>(), 0) << la.dump();
  // The same rollouts, rewards to the bit (job and group ids may differ: refills are
  // numbered in the order drops are reported).
  auto rollouts = [&](const std::string& out) {
    std::vector<std::string> rows;
    std::ifstream f(dir_ / out / "rollouts.jsonl");
    for (std::string line; std::getline(f, line);) {
      const json r = json::parse(line);
      std::ostringstream row;
      row << r["task"] << " " << r["init_seed"] << " " << r["member"] << " " << r["weight_version"] << " "
          << std::hexfloat << r["reward"].get<double>() << " " << r["steps"];
      rows.push_back(row.str());
    }
    std::sort(rows.begin(), rows.end());
    return rows;
  };
  const auto ra = rollouts("run_a"), rb = rollouts("run_b");
  EXPECT_GE(ra.size(), 3u * 2 * 8);
  EXPECT_EQ(ra, rb);
  // And the single-process loop on the same config: the same weights, with no LCM, no
  // pool, no wire in between.
  ExpectTheWeightsOfTttLocal("run_a");
}

// The KL penalty to the SFT start (kl_beta): the learner process applies it as the
// single-process loop does (the same weights, parameter for parameter), against the SFT
// weights it was started from; and it is applied at all: the same config without it ends on
// other weights.
// The KL penalty, the frozen encoder, positive-only advantages, greedy group members, the
// sampling window (levers of issue 16 §4) and a two-thread update in the learner process and
// the actors, one run for all six: the same weights as ttt-local, the encoder's to the bit
// those of the SFT start, and other weights than without the penalty, without positive-only
// advantages, without greedy members, without the window or with a one-thread update.
TEST_F(DistributedTest, TheLearnerAppliesTheKlPenaltyTheFrozenEncoderPositiveAdvantagesAndItsThreadsAsOneProcessDoes) {
  const json config = {{"suite", "object"},      {"tasks", {0, 1}},         {"iterations", 2},
                       {"max_horizon", 64},      {"horizon_stages", false}, {"kl_beta", 0.5},
                       {"freeze_encoder", true}, {"update_threads", 2},     {"advantage_positive_only", true},
                       {"greedy_members", 2},    {"sample_window", 3}};
  ASSERT_NO_FATAL_FAILURE(RunOnOneActorAndMatchTttLocal(config));
  EXPECT_GT(ParamsDifferingFromLocalWithout(config, "sample_window"), 0)
      << "sample_window 3 left every weight where the run without it ends";
  EXPECT_GT(ParamsDifferingFromLocalWithout(config, "greedy_members"), 0)
      << "greedy_members 2 left every weight where the run without it ends";
  EXPECT_GT(ParamsDifferingFromLocalWithout(config, "kl_beta"), 0)
      << "kl_beta 0.5 left every weight where the run without it ends";
  EXPECT_GT(ParamsDifferingFromLocalWithout(config, "advantage_positive_only"), 0)
      << "advantage_positive_only left every weight where the run without it ends";
  const nn::Vec with_kl = RunWeights("run");
  nn::Checkpoint start;
  std::string error;
  ASSERT_TRUE(nn::LoadCheckpoint(dir_ / "policy.ckpt", "", &start, &error)) << error;
  const int enc = VlaPolicy(VlaPolicy::ConfigFromArchitecture(start.architecture)).encoder_params();
  ASSERT_EQ(start.params.size(), with_kl.size());
  long encoder_moved = 0, head_moved = 0;
  for (Eigen::Index i = 0; i < with_kl.size(); ++i) (i < enc ? encoder_moved : head_moved) += with_kl[i] != start.params[i];
  EXPECT_EQ(encoder_moved, 0) << "freeze_encoder: an encoder weight moved";
  EXPECT_GT(head_moved, 0) << "the head did not train";
  json one_thread = config;
  one_thread.erase("update_threads");
  std::ofstream(dir_ / "config_1thread.json") << one_thread.dump();
  const nn::Vec single = TttLocalWeights(dir_ / "config_1thread.json", "one_thread");
  long associated = 0;
  for (Eigen::Index i = 0; i < with_kl.size(); ++i) associated += with_kl[i] != single[i];
  EXPECT_GT(associated, 0) << "update_threads 2 gave the one-thread weights to the bit: the threads never ran";
}

// Gradient surgery (gradient_surgery, issue 16 §4) over one Adam step per iteration
// (groups_per_step 0): the learner process projects the three tasks' group gradients off
// each other as the single-process loop does (the same weights, parameter for parameter),
// counts the pairs it compared and the conflicts among them, and ends on other weights than
// the same step without the projection.
TEST_F(DistributedTest, TheLearnerProjectsConflictingTaskGradientsAsOneProcessDoes) {
  const json config = {{"suite", "object"},  {"tasks", {0, 1, 2}},       {"iterations", 2},
                       {"max_horizon", 64}, {"horizon_stages", false},  {"groups_per_step", 0},
                       {"gradient_surgery", true}};
  WriteConfig(config);
  ProcessGroup g;
  const size_t t = g.Spawn("ttt", TttArgs(1, 1, run_id_, "run"), dir_ / "ttt.log");
  ASSERT_TRUE(g.Wait(t, 240)) << "the run did not finish in 240 s";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[t]), "exit 0") << "see " << dir_ / "ttt.log";
  const json state = Read(dir_ / "run" / "run_state.json");
  EXPECT_EQ(state["weight_version"].get<int64_t>(), 2) << "one step per iteration: " << state.dump();
  json learner;
  for (const auto& e : fs::directory_iterator(dir_ / "run" / "processes"))
    if (Read(e.path())["role"] == "learner") learner = Read(e.path());
  ASSERT_FALSE(learner.is_null());
  const double pairs = learner["counters"]["surgery_pairs"].get<double>();
  const double conflicts = learner["counters"]["surgery_conflicts"].get<double>();
  EXPECT_GT(pairs, 0) << learner.dump();
  EXPECT_LE(pairs, 2 * 3 * 2) << "at most every ordered pair of three groups, two steps";
  const double abs_cos = learner["counters"]["surgery_abs_cos_mean"].get<double>();
  EXPECT_GT(abs_cos, 0) << learner.dump();
  EXPECT_LE(abs_cos, 1.0) << learner.dump();
  EXPECT_LE(std::abs(learner["counters"]["surgery_cos_mean"].get<double>()), abs_cos) << learner.dump();
  ExpectTheWeightsOfTttLocal("run");
  ASSERT_GT(conflicts, 0) << "no two tasks' gradients conflicted: the projection was never exercised";
  EXPECT_GT(ParamsDifferingFromLocalWithout(config, "gradient_surgery"), 0)
      << "gradient surgery with " << conflicts << " conflicts left every weight where the plain mean ends";
}

// Weights kept part way (checkpoint_every): after every second iteration of three the learner
// keeps policy_iter_0002.ckpt (and no other), the single-process loop keeps the same weights
// at the same point, and they are not the final ones.
TEST_F(DistributedTest, TheLearnerKeepsTheWeightsOfEveryNthIterationAsOneProcessDoes) {
  const json config = {{"suite", "object"},  {"tasks", {0, 1}},         {"iterations", 3},
                       {"max_horizon", 64}, {"horizon_stages", false}, {"checkpoint_every", 2}};
  WriteConfig(config);
  ASSERT_EQ(RunTttOnOneActor(false, "ttt.log"), "exit 0") << "see " << dir_ / "ttt.log";
  EXPECT_FALSE(fs::exists(dir_ / "run" / "policy_iter_0001.ckpt"));
  EXPECT_FALSE(fs::exists(dir_ / "run" / "policy_iter_0003.ckpt")) << "3 is not a multiple of checkpoint_every 2";
  auto load = [&](const fs::path& p) {
    nn::Checkpoint c;
    std::string error;
    EXPECT_TRUE(nn::LoadCheckpoint(p, "", &c, &error)) << error;
    return c;
  };
  const nn::Checkpoint kept = load(dir_ / "run" / nn::IterationCheckpointName(2));
  EXPECT_EQ(json::parse(kept.metadata)["ttt_iterations"].get<int>(), 2) << kept.metadata;
  const nn::Vec final_weights = TttLocalWeights(dir_ / "config.json", "local");
  EXPECT_TRUE(RunWeights("run") == final_weights) << "the run against one process at the end";
  const nn::Vec local_kept = load(dir_ / "local" / nn::IterationCheckpointName(2)).params;
  ASSERT_EQ(kept.params.size(), local_kept.size());
  EXPECT_TRUE(kept.params == local_kept) << "the weights after 2 iterations, the learner against one process";
  EXPECT_FALSE(kept.params == final_weights) << "the third iteration changed no weight: the kept file tells nothing";
  // A learner cut off between an iteration's checkpoint and its kept copy writes the copy
  // when it resumes. Here: the finished run resumed with every 3 iterations kept, so the
  // checkpoint it resumes from (iteration 3) is one to keep and has no copy yet.
  WriteConfig({{"suite", "object"},       {"tasks", {0, 1}},       {"iterations", 3}, {"max_horizon", 64},
               {"horizon_stages", false}, {"checkpoint_every", 3}});
  ASSERT_EQ(RunTttOnOneActor(true, "ttt_resume.log"), "exit 0") << "see " << dir_ / "ttt_resume.log";
  ASSERT_TRUE(fs::exists(dir_ / "run" / nn::IterationCheckpointName(3))) << "the resumed learner kept no copy";
  EXPECT_TRUE(load(dir_ / "run" / nn::IterationCheckpointName(3)).params == final_weights);
  EXPECT_TRUE(RunWeights("run") == final_weights) << "resuming a finished run moved its weights";
}

// A finished run continued to more iterations (`--resume` with a larger "iterations", issue
// 16's longer runs without running the first part again) ends on the weights of a run given
// that many from the start; its metrics go on from where they stopped, and the old end's
// evaluation becomes its kept point's (the same weights: policy_iter_0002.ckpt).
TEST_F(DistributedTest, AFinishedRunContinuedToMoreIterationsEndsWhereALongerRunEnds) {
  json config = {{"suite", "object"},        {"tasks", {0, 1}},    {"iterations", 2}, {"max_horizon", 64},
                 {"horizon_stages", false},  {"lr", 1e-3},         {"checkpoint_every", 2}};
  WriteConfig(config);
  ASSERT_EQ(RunTttOnOneActor(false, "ttt.log"), "exit 0") << "see " << dir_ / "ttt.log";
  const nn::Vec after_two = RunWeights("run");
  std::ofstream(dir_ / "run" / "eval_after.json") << R"({"success_rate": 0.5})";  // as evolve ttt leaves it
  config["iterations"] = 3;
  WriteConfig(config);
  ASSERT_EQ(RunTttOnOneActor(true, "ttt_resume.log"), "exit 0") << "see " << dir_ / "ttt_resume.log";
  EXPECT_FALSE(RunWeights("run") == after_two) << "the third iteration changed no weight";
  ExpectTheWeightsOfTttLocal("run");
  std::ifstream metrics(dir_ / "run" / "metrics.jsonl");
  std::vector<int> iterations;
  for (std::string line; std::getline(metrics, line);) iterations.push_back(json::parse(line)["iteration"].get<int>());
  EXPECT_EQ(iterations, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(Read(dir_ / "run" / "run_state.json")["iterations_done"], 3);
  EXPECT_FALSE(fs::exists(dir_ / "run" / "eval_after.json")) << "the old end's evaluation left as the new end's";
  EXPECT_EQ(Read(dir_ / "run" / "eval_iter_0002.json")["success_rate"], 0.5);
  // A change that decides what the run learns is refused, and the run is left as it was.
  config["lr"] = 2e-3;
  config["iterations"] = 4;
  WriteConfig(config);
  EXPECT_EQ(RunTttOnOneActor(true, "ttt_refused.log", 60), "exit 2") << "see " << dir_ / "ttt_refused.log";
  EXPECT_NE(TextOf(dir_ / "ttt_refused.log").find("began with another configuration (lr"), std::string::npos)
      << TextOf(dir_ / "ttt_refused.log");
  EXPECT_EQ(Read(dir_ / "run" / "config.json")["iterations"], 3);
}

// The demonstration anchor (demo_loss, issue 16 §4): evolve ttt writes the demonstrations'
// frames into the run directory, the learner process (which reads no HDF5) adds their
// behaviour cloning to every step as the single-process loop does (the same weights,
// parameter for parameter), and the run ends on other weights than without it.
TEST_F(DistributedTest, TheLearnerAnchorsEveryStepToTheDemonstrationsAsOneProcessDoes) {
  ProcessGroup demos;
  const size_t d = demos.Spawn("demos",
                               {EVOLVE_BIN_DIR "/evolve", "demos", "--suite", "object", "--tasks", "0,1", "--per-task", "1",
                                "--size", "64", "--out", (dir_ / "demos.hdf5").string()},
                               dir_ / "demos.log");
  ASSERT_TRUE(demos.Wait(d, 120));
  ASSERT_EQ(ProcessGroup::Describe(demos.processes()[d]), "exit 0") << "see " << dir_ / "demos.log";
  const json config = {{"suite", "object"},       {"tasks", {0, 1}},     {"iterations", 2},
                       {"max_horizon", 64},       {"horizon_stages", false}, {"lr", 1e-3},
                       {"demo_loss", 1.0},        {"demo_data", (dir_ / "demos.hdf5").string()},
                       {"demo_frames", 50}};
  ASSERT_NO_FATAL_FAILURE(RunOnOneActorAndMatchTttLocal(config));
  DemoFrames frames;
  std::string error;
  ASSERT_TRUE(DemoFrames::Load((dir_ / "run" / "demo_anchor.bin").string(), &frames, &error)) << error;
  EXPECT_EQ(frames.frames.size(), 50u) << "demo_frames 50 of two demonstrations' frames (91)";
  const auto c = SummedCounters();
  ASSERT_TRUE(c.count("learner.demo_anchor_steps")) << "the learner reports no anchor";
  EXPECT_EQ(c.at("learner.demo_anchor_steps"), c.at("learner.updates")) << "one anchor batch per Adam step";
  EXPECT_GT(c.at("learner.demo_anchor_loss"), 0);
  EXPECT_GT(ParamsDifferingFromLocalWithout(config, "demo_loss"), 0) << "the anchor changed no weight";
}

// The trust region (trust_region_kl, issue 16 §4): the learner process holds every step to
// the bound measured on the iteration's every group, as the single-process loop does (the
// same weights, parameter for parameter); the bound binds (steps halved back or undone,
// counted) and ends on other weights than the same run without it.
TEST_F(DistributedTest, TheLearnerHoldsItsStepsToTheTrustRegionAsOneProcessDoes) {
  const json config = {{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 2}, {"max_horizon", 64},
                       {"horizon_stages", false}, {"lr", 1e-3}, {"trust_region_kl", 1e-6}};
  ASSERT_NO_FATAL_FAILURE(RunOnOneActorAndMatchTttLocal(config));
  const auto c = SummedCounters();
  ASSERT_TRUE(c.count("learner.trust_region_steps")) << "the learner reports no trust region";
  EXPECT_GT(c.at("learner.trust_region_steps"), 0);
  EXPECT_GT(c.at("learner.trust_region_backtracked") + c.at("learner.trust_region_undone"), 0)
      << "a bound of 1e-6 never bound (largest step KL " << c.at("learner.trust_region_step_kl_max") << ")";
  EXPECT_GT(ParamsDifferingFromLocalWithout(config, "trust_region_kl"), 0) << "the trust region changed no weight";
}

// Batched actors (envs_per_actor, issue 15 §3): an actor that steps four environments in
// lockstep (one batched policy forward, one critic request set per chunk boundary) ends
// the synchronous run on the weights of one process that runs its rollouts one by one;
// and it did step several together.
TEST_F(DistributedTest, AnActorSteppingFourEnvironmentsInLockstepEndsOnTheWeightsOfOneAtATime) {
  const json config = {{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 2}, {"max_horizon", 64},
                       {"horizon_stages", false}, {"envs_per_actor", 4}};
  ASSERT_NO_FATAL_FAILURE(RunOnOneActorAndMatchTttLocal(config));
  const auto c = SummedCounters();
  ASSERT_TRUE(c.count("actor.lockstep_max")) << "the actor reports no lockstep batches";
  EXPECT_EQ(c.at("actor.lockstep_max"), 4) << "the actor never stepped four environments together";
  EXPECT_LT(c.at("actor.lockstep_batches"), c.at("actor.jobs_done") / 2);
}

// TttConfig::execution: each task acting as named (task 0 ensembled at D = 0.5, planning at
// every step; task 1 in half chunks; the rest whole chunks), one plan per 8 steps recorded:
// the synchronous run ends on the weights of one process given the same configuration, and
// not on those of the run without it (the execution was used).
TEST_F(DistributedTest, APerTaskExecutionEndsOnTheWeightsOfTheSameExecutionInOneProcess) {
  const json config = {{"suite", "object"},         {"tasks", {0, 1}},           {"iterations", 2},
                       {"max_horizon", 64},         {"horizon_stages", false},
                       {"execution", {"0.5", "off/4", "off", "off", "off", "off", "off", "off", "off", "off"}}};
  ASSERT_NO_FATAL_FAILURE(RunOnOneActorAndMatchTttLocal(config));
  EXPECT_GT(ParamsDifferingFromLocalWithout(config, "execution"), 0) << "the execution changed nothing";
  // The audit replays every plan; the run recorded one per 8 steps: it says so, and stops.
  ProcessGroup audit;
  const size_t a = audit.Spawn("audit", {EVOLVE_BIN_DIR "/evolve", "audit", "--run", (dir_ / "run").string()},
                               dir_ / "audit.log");
  ASSERT_TRUE(audit.Wait(a, 60));
  EXPECT_NE(ProcessGroup::Describe(audit.processes()[a]), "exit 0");
  std::ifstream log(dir_ / "audit.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("not in whole chunks"), std::string::npos) << text;
}

// A critic ensemble (issue 16 §3): critic workers given two checkpoints answer with the
// rule of the run's config, and one process with the same two ends on the same weights; the
// second critic changed them (the ensemble was used, not its first member alone).
TEST_F(DistributedTest, ACriticEnsembleEndsOnTheWeightsOfTheSameEnsembleInOneProcess) {
  nn::Checkpoint first;
  std::string error;
  ASSERT_TRUE(nn::LoadCheckpoint(dir_ / "critic.ckpt", "", &first, &error)) << error;
  nn::Vec second = first.params;
  ProgressCritic(ProgressCritic::ConfigFromArchitecture(first.architecture)).Init(&second, 6);
  second[second.size() - 1] = 0.2f;
  ASSERT_TRUE(nn::SaveCheckpoint(dir_ / "critic2.ckpt", {first.architecture, second, {}, "{}"}, &error)) << error;
  const std::string both = (dir_ / "critic.ckpt").string() + "," + (dir_ / "critic2.ckpt").string();
  const json config = {{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 2}, {"max_horizon", 64},
                       {"horizon_stages", false}, {"critic_ensemble", "mean-std"}, {"critic_ensemble_k", 0.5}};
  WriteConfig(config);
  std::vector<std::string> args = TttArgs(1, 1, run_id_, "run");
  *(std::find(args.begin(), args.end(), "--critic") + 1) = both;
  ProcessGroup g;
  const size_t t = g.Spawn("ttt", args, dir_ / "ttt.log");
  ASSERT_TRUE(g.Wait(t, 240)) << "the run did not finish in 240 s";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[t]), "exit 0") << "see " << dir_ / "ttt.log";
  CheckRun(2, 2, 1);
  EXPECT_EQ(SummedCounters()["critic.ensemble_members"], 2);
  const nn::Vec run = RunWeights("run"), local = TttLocalWeights(dir_ / "config.json", "local", both),
                alone = TttLocalWeights(dir_ / "config.json", "alone");
  ASSERT_EQ(run.size(), local.size());
  long differ = 0, from_alone = 0;
  for (Eigen::Index i = 0; i < run.size(); ++i) {
    differ += run[i] != local[i];
    from_alone += run[i] != alone[i];
  }
  EXPECT_EQ(differ, 0) << "of " << run.size() << " parameters, the ensemble run against one process";
  EXPECT_GT(from_alone, 0) << "the second critic changed nothing: the ensemble was not used";
}

TEST_F(DistributedTest, AnActorKilledMidIterationLosesNoGroup) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1, 2}}, {"iterations", 4}, {"max_horizon", 64},
               {"horizon_stages", false}, {"actor_timeout_s", 1.5}});
  ProcessGroup g;
  const size_t ttt = g.Spawn("ttt", TttArgs(3, 2), dir_ / "ttt.log");
  // Wait for the first iteration to end, then kill an actor while the second runs.
  ASSERT_TRUE(FirstIterationEnds(g, ttt, dir_ / "run" / "metrics.jsonl", 180))
      << "the run ended early, see " << dir_ / "ttt.log";
  const auto pids = ActorPids(run_id_);
  ASSERT_EQ(pids.size(), 3u);
  ASSERT_EQ(kill(pids[1], SIGKILL), 0);
  ASSERT_TRUE(g.Wait(ttt, 240)) << "the run did not finish in 240 s";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  const json state = Read(dir_ / "run" / "run_state.json");
  EXPECT_GE(state["actors_lost"].get<int>(), 1);
  EXPECT_GE(state["jobs_reissued"].get<int>(), 1);  // the killed actor's jobs went to others
  // The killed actor left no summary and processes.json lists it as killed.
  const json procs = Read(dir_ / "run" / "processes.json");
  int killed = 0;
  for (const auto& p : procs) killed += p["exit"] == "signal 9";
  EXPECT_EQ(killed, 1);
  fs::path run = dir_ / "run";
  // CheckRun expects every process to exit 0 but the one this test killed.
  json marked = procs;
  for (auto& p : marked) p["killed_by_test"] = p["exit"] == "signal 9";
  std::ofstream(run / "processes.json") << marked.dump(2);
  CheckRun(4, 3, 2);
}

TEST_F(DistributedTest, ALearnerKilledAndRestartedResumesWithNoUpdateLostOrAppliedTwice) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1, 2}}, {"iterations", 4}, {"max_horizon", 72},
               {"horizon_stages", false}, {"actor_timeout_s", 2.0}, {"deadman_s", 1.0}});
  const fs::path run = dir_ / "run";
  fs::create_directories(run / "logs");
  auto args = [&](const std::string& exe, std::vector<std::string> extra) { return RoleArgs(exe, extra); };
  const std::string cfg = dir_ / "config.json";
  const std::vector<std::string> learner_args =
      args("evolve-learner", {"--config", cfg, "--out", run, "--policy", dir_ / "policy.ckpt"});
  ProcessGroup g;
  g.Spawn("critic", args("evolve-critic", {"--critic", dir_ / "critic.ckpt"}), run / "logs/critic.log");
  size_t learner = g.Spawn("learner", learner_args, run / "logs/learner.log");
  std::vector<size_t> actors;
  for (int i = 0; i < 2; ++i)
    actors.push_back(g.Spawn("actor", args("evolve-actor", {"--config", cfg, "--out", run}),
                             run / ("logs/actor" + std::to_string(i) + ".log")));
  const size_t coordinator =
      g.Spawn("coordinator", args("evolve-coordinator", {"--config", cfg, "--out", run}), run / "logs/coordinator.log");
  ASSERT_TRUE(SecondIterationUnderway(g, coordinator, run, 120)) << "the run ended early";
  g.Signal(learner, SIGKILL);
  const size_t killed_learner = learner;
  ASSERT_TRUE(g.Wait(learner, 5));
  // The actors' dead-man timer (deadman_s 1) halts them while no learner is heard.
  for (int i = 0; i < 2; ++i)
    EXPECT_TRUE(WaitForText(run / ("logs/actor" + std::to_string(i) + ".log"), "dead-man: no word from the learner", 10))
        << "actor " << i << " did not halt without its learner";
  learner = g.Spawn("learner-restarted", learner_args, run / "logs/learner_restarted.log");
  ASSERT_TRUE(g.Wait(coordinator, 240)) << "the run did not finish after the restart";
  EXPECT_EQ(ProcessGroup::Describe(g.processes()[coordinator]), "exit 0");
  ASSERT_TRUE(g.Wait(learner, 30));
  for (size_t a : actors) ASSERT_TRUE(g.Wait(a, 30));
  g.StopAll();
  const std::string text = TextOf(run / "logs/learner_restarted.log");
  EXPECT_NE(text.find("resuming at weight version"), std::string::npos) << text;
  // No group lost, every used group applied exactly once (weight version = groups used),
  // every actor on the restarted learner's final weights.
  RecordExits(g, run, {killed_learner});
  CheckRun(4, 3, 2);
  for (int i = 0; i < 2; ++i)
    EXPECT_NE(TextOf(run / ("logs/actor" + std::to_string(i) + ".log")).find("heard again; going on"), std::string::npos);
  // The small state file (written on every drop instead of the whole checkpoint) goes with
  // the final weights.
  const json side = Read(run / "learner_state.json");
  EXPECT_EQ(side["weight_version"], Read(run / "run_state.json")["weight_version"]);
  EXPECT_EQ(side["run_id"], run_id_);
}

TEST_F(DistributedTest, ActorsKilledEveryFewSecondsAndReplacedLoseNothing) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1, 2}}, {"iterations", 4}, {"max_horizon", 72},
               {"horizon_stages", false}, {"actor_timeout_s", 1.5}});
  const fs::path run = dir_ / "run";
  fs::create_directories(run / "logs");
  const std::string cfg = dir_ / "config.json";
  auto args = [&](const std::string& exe, std::vector<std::string> extra) { return RoleArgs(exe, extra); };
  ProcessGroup g;
  g.Spawn("critic", args("evolve-critic", {"--critic", dir_ / "critic.ckpt"}), run / "logs/critic.log");
  const size_t learner =
      g.Spawn("learner", args("evolve-learner", {"--config", cfg, "--out", run, "--policy", dir_ / "policy.ckpt"}),
              run / "logs/learner.log");
  std::vector<size_t> actors;
  int started = 0;
  auto start_actor = [&] {
    actors.push_back(g.Spawn("actor", args("evolve-actor", {"--config", cfg, "--out", run}),
                             run / ("logs/actor" + std::to_string(started++) + ".log")));
  };
  for (int i = 0; i < 3; ++i) start_actor();
  const size_t coordinator =
      g.Spawn("coordinator", args("evolve-coordinator", {"--config", cfg, "--out", run}), run / "logs/coordinator.log");
  std::mt19937 rng(11);
  int killed = 0;
  std::set<size_t> killed_ids;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (!g.Wait(coordinator, 2.5) && std::chrono::steady_clock::now() < deadline) {
    // A random live actor dies without a word; a fresh one joins.
    std::vector<size_t> live;
    for (size_t a : actors)
      if (g.processes()[a].running) live.push_back(a);
    if (live.empty()) break;  // they finished: the run is ending
    const size_t victim = live[rng() % live.size()];
    g.Signal(victim, SIGKILL);
    killed_ids.insert(victim);
    ++killed;
    start_actor();
  }
  ASSERT_TRUE(g.Wait(coordinator, 30)) << "the run did not finish";
  EXPECT_EQ(ProcessGroup::Describe(g.processes()[coordinator]), "exit 0");
  EXPECT_GE(killed, 2);
  ASSERT_TRUE(g.Wait(learner, 30));
  g.StopAll();
  const json state = Read(run / "run_state.json");
  EXPECT_GE(state["actors_lost"].get<int>(), 1);
  std::printf("%d actors killed, %d jobs reissued\n", killed, state["jobs_reissued"].get<int>());
  RecordExits(g, run, killed_ids);
  CheckRun(4, 3, 1);
}

// The run's processes' latest heartbeat states, heard on the run's network by this test.
class StateWatch {
 public:
  StateWatch(const std::string& url, const std::string& run_id)
      : lcm_(url),
        sub_(&lcm_, RunChannel(run_id, "HEARTBEAT"),
             [this](const heartbeat_t& h) {
               roles_[h.sender] = h.role;
               beats_[h.sender] = h.state == beats_state_ ? beats_[h.sender] + 1 : 0;
             },
             nullptr, RunScope{run_id}) {}
  // Waits until `n` processes of `role` have each sent `beats` heartbeats in a row in
  // `state` from now on: a window measured in the processes' own beats, not in seconds.
  bool WaitForBeats(const std::string& role, const std::string& state, size_t n, int beats, double timeout_s) {
    while (lcm_.handleTimeout(0) > 0) {
    }
    roles_.clear();
    beats_.clear();
    beats_state_ = state;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      lcm_.handleTimeout(20);
      size_t k = 0;
      for (const auto& [id, r] : roles_) k += r == role && beats_[id] >= beats;
      if (k >= n) return true;
    }
    return false;
  }
  // Waits until at least `n` processes of `role` report `state` in heartbeats sent from
  // now on (what queued before is read and forgotten); false after `timeout_s`.
  bool WaitFor(const std::string& role, const std::string& state, size_t n, double timeout_s) {
    return WaitForBeats(role, state, n, 1, timeout_s);  // a latest beat in `state` is one in a row
  }

 private:
  lcm::LCM lcm_;
  std::map<std::string, std::string> roles_;  // sender -> role
  std::map<std::string, int> beats_;  // sender -> heartbeats in a row in beats_state_
  std::string beats_state_;
  TypedSubscription<heartbeat_t> sub_;
};

// Issue 18 §3: `evolve stop` halts every actor mid-rollout (the rollout abandoned, never
// sent), pauses the coordinator and the learner, and after `--resume` the run finishes with
// no group lost, on the very weights the single-process loop reaches on the same config:
// an abandoned rollout runs again from its start and comes out the same. A stop without
// the run key, and a resume with it but without the operator's signature, are dropped by
// every process and obeyed by none.
TEST_F(DistributedTest, AnEmergencyStopHaltsEveryActorMidRolloutAndTheResumedRunLosesNothing) {
  // Six iterations leave room for the retried stops below; heartbeats every 50 ms keep a
  // "busy" heard fresh.
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1, 2}}, {"iterations", 6}, {"max_horizon", 160},
               {"horizon_stages", false}, {"heartbeat_period_s", 0.05}});
  StateWatch watch(Url(), run_id_);
  ProcessGroup g;
  const size_t ttt = g.Spawn("ttt", TttArgs(3, 2), dir_ / "ttt.log");
  const fs::path run = dir_ / "run";
  ASSERT_TRUE(FirstIterationEnds(g, ttt, run / "metrics.jsonl", 180)) << "the run ended early, see " << dir_ / "ttt.log";
  auto stop = [&](const std::vector<std::string>& extra, const std::string& log) {
    std::vector<std::string> a = {EVOLVE_BIN_DIR "/evolve", "stop", "--run-id", run_id_, "--lcm-url", Url()};
    a.insert(a.end(), extra.begin(), extra.end());
    ProcessGroup s;
    const size_t k = s.Spawn("stop", a, dir_ / log);
    EXPECT_TRUE(s.Wait(k, 60));
    return ProcessGroup::Describe(s.processes()[k]);
  };
  // Without the key: heard by nobody (every process drops it), so nobody acknowledges.
  ASSERT_TRUE(watch.WaitFor("actor", "busy", 2, 60)) << "no actor got busy";
  EXPECT_EQ(stop({"--insecure", "--timeout", "1.5", "--discover", "1", "--json", dir_ / "forged.json"}, "forged.log"),
            "exit 1");
  EXPECT_EQ(Read(dir_ / "forged.json")["unacknowledged"].size(), 5u) << TextOf(dir_ / "forged.log");
  // With the run's key, while actors are mid-rollout. "Busy" also covers a job's set-up and
  // the rollout's transfer, where nothing is stepped; a stop that lands there halts no
  // rollout (about half the time once the policy got faster), so the stop is resumed and
  // sent again, up to 6 times, until one finds an actor mid-rollout.
  auto abandoned = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(run / "logs"))
      if (e.path().filename().string().rfind("actor", 0) == 0) n += TextOf(e.path()).find("abandoned at step") != std::string::npos;
    return n;
  };
  int cycles = 0;
  for (;;) {
    ASSERT_TRUE(watch.WaitFor("actor", "busy", 2, 60)) << "no actor got busy";
    ++cycles;
    ASSERT_EQ(stop({"--run-dir", run.string(), "--reason", "test", "--json", dir_ / "stop.json"}, "stop.log"), "exit 0")
        << TextOf(dir_ / "stop.log");
    ASSERT_TRUE(watch.WaitFor("actor", "estop", 3, 5));
    if (abandoned() > 0 || cycles == 6) break;
    ASSERT_EQ(stop({"--resume", "--run-dir", run.string()}, "resume_retry.log"), "exit 0") << TextOf(dir_ / "resume_retry.log");
  }
  std::fprintf(stderr, "stop: %d stop(s) until one found an actor mid-rollout\n", cycles);
  const json st = Read(dir_ / "stop.json");
  EXPECT_EQ(st["actors"].get<int>(), 3) << st.dump();
  EXPECT_TRUE(st["unacknowledged"].empty()) << st.dump();
  // A timed bound far above the benchmark's (a halt is checked before every simulator step):
  // an actor that finished its rollout first would take a whole rollout.
  EXPECT_LT(st["halted_ms_max"].get<double>(), 1000) << st.dump();
  std::fprintf(stderr, "stop: actors halted p50 %.1f ms, max %.1f ms\n", st["halted_ms_p50"].get<double>(),
               st["halted_ms_max"].get<double>());
  EXPECT_TRUE(watch.WaitFor("actor", "estop", 3, 5));
  EXPECT_TRUE(watch.WaitFor("learner", "paused", 1, 5));
  EXPECT_TRUE(watch.WaitFor("coordinator", "paused", 1, 5));
  // Nothing moves while stopped: no rollout reaches the learner. The window is counted in
  // the actors' own heartbeats (every 50 ms here), each of them still stopped: 10 to let a
  // rollout already on the wire land, then 30 more that must bring none.
  ASSERT_TRUE(watch.WaitForBeats("actor", "estop", 3, 10, 30)) << "an actor left the stop, or fell silent";
  const int before = LinesOf(run / "rollouts.jsonl");
  ASSERT_TRUE(watch.WaitForBeats("actor", "estop", 3, 30, 60)) << "an actor left the stop, or fell silent";
  EXPECT_EQ(LinesOf(run / "rollouts.jsonl"), before) << "a rollout arrived during the stop";
  // A resume sealed with the run key but not signed with the operator's key (what a
  // compromised actor could send): acknowledged by nobody, obeyed by nobody.
  setenv("EVOLVE_AUTH_KEY_FILE", (run / "run.key").c_str(), 1);
  const std::string forged_resume =
      stop({"--resume", "--timeout", "1.5", "--discover", "1", "--json", dir_ / "forged_resume.json"}, "forged_resume.log");
  unsetenv("EVOLVE_AUTH_KEY_FILE");
  EXPECT_EQ(forged_resume, "exit 1") << TextOf(dir_ / "forged_resume.log");
  EXPECT_EQ(Read(dir_ / "forged_resume.json")["unacknowledged"].size(), 5u) << TextOf(dir_ / "forged_resume.log");
  EXPECT_NE(TextOf(dir_ / "forged_resume.log").find("no operator key"), std::string::npos);
  EXPECT_TRUE(watch.WaitFor("actor", "estop", 3, 2)) << "an unsigned resume restarted an actor";
  EXPECT_EQ(LinesOf(run / "rollouts.jsonl"), before) << "a rollout arrived after the unsigned resume";
  ASSERT_EQ(stop({"--resume", "--run-dir", run.string(), "--json", dir_ / "resume.json"}, "resume.log"), "exit 0")
      << TextOf(dir_ / "resume.log");
  ASSERT_TRUE(g.Wait(ttt, 300)) << "the run did not finish after the resume";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  CheckRun(6, 3, 3);
  const auto c = SummedCounters();
  EXPECT_GE(c.at("actor.rollouts_halted"), 1) << "no actor was mid-rollout at the stop";
  EXPECT_EQ(c.at("actor.estop_changes"), 3 * 2 * cycles) << "each actor obeyed every stop and resume, not the forged ones";
  EXPECT_GE(c.at("actor.dropped_unauthenticated"), 3) << "the forged stop was dropped";
  EXPECT_GE(c.at("actor.dropped_forged_role"), 3) << "the unsigned resume was dropped";
  for (const auto& e : fs::directory_iterator(run / "logs")) {
    if (e.path().filename().string().rfind("actor", 0) == 0) {
      EXPECT_NE(TextOf(e.path()).find("EMERGENCY STOP by stop-"), std::string::npos) << e.path();
    }
  }
  // The same weights as the single-process loop: the abandoned rollouts ran again, the same.
  ExpectTheWeightsOfTttLocal("run");
}

TEST_F(DistributedTest, ACoordinatorKilledAndRestartedResumesWithNoGroupLostOrCountedTwice) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1, 2}}, {"iterations", 4}, {"max_horizon", 72},
               {"horizon_stages", false}});
  const fs::path run = dir_ / "run";
  fs::create_directories(run / "logs");
  const std::string cfg = dir_ / "config.json";
  auto args = [&](const std::string& exe, std::vector<std::string> extra) { return RoleArgs(exe, extra); };
  ProcessGroup g;
  g.Spawn("critic", args("evolve-critic", {"--critic", dir_ / "critic.ckpt"}), run / "logs/critic.log");
  const size_t learner =
      g.Spawn("learner", args("evolve-learner", {"--config", cfg, "--out", run, "--policy", dir_ / "policy.ckpt"}),
              run / "logs/learner.log");
  std::vector<size_t> actors;
  for (int i = 0; i < 2; ++i)
    actors.push_back(g.Spawn("actor", args("evolve-actor", {"--config", cfg, "--out", run}),
                             run / ("logs/actor" + std::to_string(i) + ".log")));
  const std::vector<std::string> coordinator_args = args("evolve-coordinator", {"--config", cfg, "--out", run});
  size_t coordinator = g.Spawn("coordinator", coordinator_args, run / "logs/coordinator.log");
  ASSERT_TRUE(SecondIterationUnderway(g, coordinator, run, 120)) << "the run ended early";
  g.Signal(coordinator, SIGKILL);
  const size_t killed_coordinator = coordinator;
  ASSERT_TRUE(g.Wait(coordinator, 5));
  coordinator = g.Spawn("coordinator-restarted", coordinator_args, run / "logs/coordinator_restarted.log");
  ASSERT_TRUE(g.Wait(coordinator, 240)) << "the run did not finish after the restart";
  EXPECT_EQ(ProcessGroup::Describe(g.processes()[coordinator]), "exit 0");
  ASSERT_TRUE(g.Wait(learner, 30));
  for (size_t a : actors) ASSERT_TRUE(g.Wait(a, 30));
  g.StopAll();
  const std::string text = TextOf(run / "logs/coordinator_restarted.log");
  EXPECT_NE(text.find("resuming the run"), std::string::npos) << text;
  RecordExits(g, run, {killed_coordinator});
  CheckRun(4, 3, 2);  // every iteration's line once, in order; version = groups used
}

TEST_F(DistributedTest, DuplicatedAndReorderedMessagesAreCountedOnce) {
  // The learner, coordinator and critic on one network; the actors on another; every
  // message between them delivered twice, out of order, by a relay.
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 3}, {"max_horizon", 72},
               {"horizon_stages", false}});
  const std::string url_b = "udpm://239.255.76.95:" + std::to_string(port_) + "?ttl=0&recv_buf_size=16777216";
  // The relay's own end of network A, with a 16 MB buffer.
  DuplicatingRelay relay("udpm://239.255.76.97:" + std::to_string(port_) + "?ttl=0&recv_buf_size=16777216", url_b);
  const fs::path run = dir_ / "run";
  fs::create_directories(run / "logs");
  const std::string cfg = dir_ / "config.json";
  auto args = [&](const std::string& url, const std::string& exe, std::vector<std::string> extra) {
    return RoleArgs(exe, extra, url);
  };
  ProcessGroup g;
  g.Spawn("critic", args(Url(), "evolve-critic", {"--critic", dir_ / "critic.ckpt"}), run / "logs/critic.log");
  const size_t learner = g.Spawn(
      "learner", args(Url(), "evolve-learner", {"--config", cfg, "--out", run, "--policy", dir_ / "policy.ckpt"}),
      run / "logs/learner.log");
  std::vector<size_t> actors;
  for (int i = 0; i < 2; ++i)
    actors.push_back(g.Spawn("actor", args(url_b, "evolve-actor", {"--config", cfg, "--out", run}),
                             run / ("logs/actor" + std::to_string(i) + ".log")));
  const size_t coordinator = g.Spawn("coordinator", args(Url(), "evolve-coordinator", {"--config", cfg, "--out", run}),
                                     run / "logs/coordinator.log");
  ASSERT_TRUE(g.Wait(coordinator, 240)) << "the run did not finish through the relay";
  EXPECT_EQ(ProcessGroup::Describe(g.processes()[coordinator]), "exit 0");
  ASSERT_TRUE(g.Wait(learner, 30));
  for (size_t a : actors) ASSERT_TRUE(g.Wait(a, 30));
  g.StopAll();
  RecordExits(g, run);
  CheckRun(3, 2, 2);  // version = groups used: no rollout counted twice, no update applied twice
  double duplicates = 0;
  for (const auto& e : fs::directory_iterator(run / "processes")) {
    const json s = Read(e.path());
    for (const char* k : {"rollouts_duplicate", "jobs_duplicate"})
      if (s["counters"].contains(k)) duplicates += s["counters"][k].get<double>();
  }
  EXPECT_GT(duplicates, 0) << "the relay's second copies were seen and ignored";
  EXPECT_GT(relay.relayed(), 0);
}

// A real single-node Slurm from Debian's packages, its state in the test's folder: munged,
// slurmctld and slurmd started here, the batch script submitted, its results checked,
// every daemon stopped by its process id.
// A real single-node Slurm from Debian's packages, its state in the test's folder: munged,
// slurmctld and slurmd started into `daemons`, SLURM_CONF set. True once the node is idle.
bool StartSlurm(const fs::path& dir, ProcessGroup& daemons) {
  const fs::path s = dir / "slurm";
  for (const char* d : {"munge", "state", "spool", "log"}) fs::create_directories(s / d);
  fs::permissions(s / "munge", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                   fs::perms::others_read | fs::perms::others_exec);
  if (!Sh("dd if=/dev/urandom of=" + (s / "munge.key").string() + " bs=1 count=1024 && chmod 400 " +
                 (s / "munge.key").string()))
    return false;
  char host[256] = "";
  gethostname(host, sizeof(host) - 1);
  std::string shorthost = host;
  shorthost = shorthost.substr(0, shorthost.find('.'));
  const int port = 16800 + (getpid() % 500) * 2;
  {
    std::ofstream c(s / "slurm.conf");
    c << "ClusterName=evolvetest\nSlurmctldHost=" << shorthost << "\nSlurmctldPort=" << port
      << "\nSlurmdPort=" << port + 1 << "\nAuthType=auth/munge\nAuthInfo=socket=" << (s / "munge/munge.socket").string()
      << "\nCredType=cred/munge\nSlurmUser=root\nSlurmdUser=root\nStateSaveLocation=" << (s / "state").string()
      << "\nSlurmdSpoolDir=" << (s / "spool").string() << "\nSlurmctldPidFile=" << (s / "slurmctld.pid").string()
      << "\nSlurmdPidFile=" << (s / "slurmd.pid").string() << "\nSlurmctldLogFile=" << (s / "log/slurmctld.log").string()
      << "\nSlurmdLogFile=" << (s / "log/slurmd.log").string()
      << "\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n"
         "SelectTypeParameters=CR_CPU\nReturnToService=2\nMpiDefault=none\nJobAcctGatherType=jobacct_gather/none\n"
         "AccountingStorageType=accounting_storage/none\nNodeName="
      << shorthost << " CPUs=" << std::thread::hardware_concurrency()
      << " State=UNKNOWN\nPartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n";
  }
  setenv("SLURM_CONF", (s / "slurm.conf").c_str(), 1);
  daemons.Spawn("munged", {"/usr/sbin/munged", "-F", "--force", "--key-file=" + (s / "munge.key").string(),
                           "--socket=" + (s / "munge/munge.socket").string(),
                           "--pid-file=" + (s / "munge/munged.pid").string(),
                           "--log-file=" + (s / "log/munged.log").string(),
                           "--seed-file=" + (s / "munge/munged.seed").string()},
                s / "log/munged.out");
  // Each daemon once the one before it answers, not after a fixed sleep.
  if (!WaitUntil([&] { return fs::exists(s / "munge/munge.socket"); }, 30)) return false;
  daemons.Spawn("slurmctld", {"/usr/sbin/slurmctld", "-D", "-f", (s / "slurm.conf").string()}, s / "log/slurmctld.out");
  if (!WaitUntil([] { return Sh("scontrol ping | grep -q UP"); }, 30)) return false;
  daemons.Spawn("slurmd", {"/usr/sbin/slurmd", "-D", "-f", (s / "slurm.conf").string()}, s / "log/slurmd.out");
  bool idle = false;
  for (int i = 0; i < 60 && !idle; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    idle = Sh("sinfo -h -o %t | grep -q idle");
  }
  return idle;
}

bool SlurmAvailable() {
  return geteuid() == 0 && Sh("command -v slurmctld") && Sh("command -v slurmd") && Sh("command -v munged") &&
         Sh("command -v sbatch");
}

TEST_F(DistributedTest, TheSlurmBatchScriptRunsATttOnARealSlurm) {
  if (!SlurmAvailable()) GTEST_SKIP() << "needs root and Debian's slurmctld, slurmd, slurm-client and munge";
  ProcessGroup daemons;
  ASSERT_TRUE(StartSlurm(dir_, daemons)) << "the Slurm node never became idle; see " << dir_ / "slurm/log";
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 2}, {"max_horizon", 72},
               {"horizon_stages", false}});
  const fs::path run = dir_ / "run";
  const std::string url = "udpm://239.255.76.94:" + std::to_string(port_) + "?ttl=1&recv_buf_size=8388608";
  const std::string submit = "cd " + dir_.string() + " && LCM_URL='" + url + "' EVOLVE_BIN=" EVOLVE_BIN_DIR
                             " timeout 300 sbatch --wait --nodes=1 --output=" + (dir_ / "slurm-job.out").string() + " " +
                             EVOLVE_SOURCE_DIR "/deploy/slurm/evolve_ttt.sbatch --policy " +
                             (dir_ / "policy.ckpt").string() + " --critic " + (dir_ / "critic.ckpt").string() +
                             " --config " + (dir_ / "config.json").string() + " --out " + run.string() +
                             " --actors 2 --critics 1";
  const int rc = std::system(submit.c_str());
  if (rc != 0) Sh("scancel --full --signal=KILL --user=root");
  daemons.StopAll();  // by their process ids, slurmd and slurmctld first then munged
  unsetenv("SLURM_CONF");
  const std::string out = TextOf(dir_ / "slurm-job.out");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("coordinator exit 0"), std::string::npos) << out;
  // The batch script exits with the coordinator's and the learner's status (checked above),
  // and lists every step's exit in processes.json (CheckRun wants each to be exit 0).
  std::set<std::string> steps;
  for (const auto& p : Read(run / "processes.json")) steps.insert(p["name"].get<std::string>());
  EXPECT_EQ(steps, (std::set<std::string>{"coordinator", "learner", "actors", "critic-1"})) << TextOf(run / "processes.json");
  CheckRun(2, 2, 2);
}

// evolve experiment --slurm: one Slurm job per cell of a tiny experiment (two cells that
// share their demonstrations, policy and critic, made once under a file lock while both
// jobs run), waited for; both results are there and the report is complete.
// Issue 18 §5: deploy/slurm/smoke.sbatch on a real (single-node) Slurm with two tasks
// standing in for two nodes: evolve doctor for each, evolve netcheck both ways between
// them (no ping or chunk lost on loopback), one TTT iteration across both; one table.
TEST_F(DistributedTest, TheSmokeScriptChecksEveryNodeAndPairOnARealSlurm) {
  if (!SlurmAvailable()) GTEST_SKIP() << "needs root and Debian's slurmctld, slurmd, slurm-client and munge";
  ProcessGroup daemons;
  ASSERT_TRUE(StartSlurm(dir_, daemons)) << "the Slurm node never became idle; see " << dir_ / "slurm/log";
  const std::string url = "udpm://239.255.76.93:" + std::to_string(port_) + "?ttl=1&recv_buf_size=8388608";
  const fs::path out = dir_ / "smoke";
  const std::string submit = "cd " + dir_.string() + " && LCM_URL='" + url + "' EVOLVE_BIN=" EVOLVE_BIN_DIR
                             " timeout 400 sbatch --wait --nodes=1 --ntasks=2 --output=" + (dir_ / "smoke.out").string() +
                             " " EVOLVE_SOURCE_DIR "/deploy/slurm/smoke.sbatch --out " + out.string() + " --policy " +
                             (dir_ / "policy.ckpt").string() + " --critic " + (dir_ / "critic.ckpt").string();
  const int rc = std::system(submit.c_str());
  if (rc != 0) Sh("scancel --full --signal=KILL --user=root");
  daemons.StopAll();
  unsetenv("SLURM_CONF");
  const std::string text = TextOf(dir_ / "smoke.out");
  std::fprintf(stderr, "%s", text.c_str());
  ASSERT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("smoke: every check passed"), std::string::npos) << text;
  EXPECT_NE(text.find("doctor    task 0"), std::string::npos) << text;
  EXPECT_NE(text.find("doctor    task 1"), std::string::npos) << text;
  for (const char* pair : {"0_1", "1_0"}) {
    const json m = Read(out / "netcheck" / (std::string(pair) + ".json"));
    // Measured, not assumed: on two loaded cores a burst can lose chunks even on loopback
    // (seen: 114 of 125), so the test asks only that each was measured.
    EXPECT_LT(m["ping_loss"].get<double>(), 0.05) << pair;
    EXPECT_GT(m["burst_chunks_received"].get<int>(), 0) << pair;
    EXPECT_EQ(m["burst_chunks"].get<int>(), 125) << pair;
    EXPECT_GT(m["rtt_ms_p50"].get<double>(), 0) << pair;
    EXPECT_GT(m["burst_mb_per_s"].get<double>(), 1) << pair;
  }
  EXPECT_NE(text.find("ttt       all tasks"), std::string::npos) << text;
  EXPECT_EQ(LinesOf(out / "ttt" / "metrics.jsonl"), 1);
}

TEST_F(DistributedTest, TheExperimentRunnerRunsOneSlurmJobPerCell) {
  if (!SlurmAvailable()) GTEST_SKIP() << "needs root and Debian's slurmctld, slurmd, slurm-client and munge";
  ProcessGroup daemons;
  ASSERT_TRUE(StartSlurm(dir_, daemons)) << "the Slurm node never became idle; see " << dir_ / "slurm/log";
  std::ofstream(dir_ / "tiny.json")
      << R"({"name": "tiny", "record_per_task": 2, "sft_steps": 30, "critic_steps": 20, "critic_failures_per_task": 1,
             "trials": 1, "actors": 1, "critics": 1, "ttt": {"iterations": 1, "tasks": [0], "group": 2, "max_horizon": 48},
             "cells": [{"suite": "object", "demos_per_task": 1}], "seeds": "0,1"})";
  const std::string url = "udpm://239.255.76.94:" + std::to_string(port_) + "?ttl=0&recv_buf_size=8388608";
  const std::string run = "cd " + dir_.string() + " && LCM_DEFAULT_URL='" + url + "' timeout 400 " EVOLVE_BIN_DIR
                          "/evolve experiment run --spec tiny.json --out res --slurm > experiment.out 2>&1";
  const int rc = std::system(run.c_str());
  if (rc != 0) Sh("scancel --full --signal=KILL --user=root");
  daemons.StopAll();
  unsetenv("SLURM_CONF");
  const std::string out = TextOf(dir_ / "experiment.out");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("as Slurm job"), std::string::npos) << out;
  int sft_runs = 0;
  for (const char* cell : {"object_1demo_interval_s0", "object_1demo_interval_s1"}) {
    const fs::path result = dir_ / "res/tiny" / cell / "result.json";
    ASSERT_TRUE(fs::exists(result)) << cell << "\n" << out;
    const json r = Read(result);
    EXPECT_GE(r["ttt_success"].get<double>(), 0.0);
    for (const auto& c : r["commands"]) sft_runs += c.get<std::string>().rfind("evolve sft", 0) == 0;
    bool slurm_log = false;
    for (const auto& e : fs::directory_iterator(dir_ / "res/tiny" / cell)) slurm_log |= e.path().filename().string().rfind("slurm-", 0) == 0;
    EXPECT_TRUE(slurm_log) << cell << " ran outside Slurm";
  }
  EXPECT_EQ(sft_runs, 1) << "the shared policy was made once";
  ASSERT_TRUE(Sh("cd " + dir_.string() + " && " EVOLVE_BIN_DIR "/evolve experiment report --spec tiny.json --out res --md r/RESULTS.md --figures r/fig"));
  EXPECT_NE(TextOf(dir_ / "r/RESULTS.md").find("Cells done: 2 of 2"), std::string::npos);
}

TEST_F(DistributedTest, TwoRunsOnOneNetworkNeverSeeEachOther) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 2}, {"max_horizon", 72},
               {"horizon_stages", false}});
  ProcessGroup g;
  const size_t a = g.Spawn("ttt-a", TttArgs(2, 1, run_id_ + "a", "run_a"), dir_ / "ttt_a.log");
  const size_t b = g.Spawn("ttt-b", TttArgs(2, 1, run_id_ + "b", "run_b"), dir_ / "ttt_b.log");
  ASSERT_TRUE(g.Wait(a, 240) && g.Wait(b, 240));
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[a]), "exit 0");
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[b]), "exit 0");
  for (const std::string out : {"run_a", "run_b"}) {
    CheckRun(2, 2, 2, out);
    // The learner took exactly its own coordinator's rollouts, and nobody saw a stranger.
    long rollouts = 0;
    std::ifstream metrics(dir_ / out / "metrics.jsonl");
    for (std::string line; std::getline(metrics, line);) rollouts += json::parse(line)["rollouts"].get<long>();
    for (const auto& e : fs::directory_iterator(dir_ / out / "processes")) {
      const json s = Read(e.path());
      if (s["role"] == "learner") {
        EXPECT_EQ(s["counters"]["rollouts_accepted"].get<long>(), rollouts) << out;
      }
      for (const char* k : {"dropped_foreign_run", "dropped_foreign_sender", "dropped_malformed"})
        if (s["counters"].contains(k)) {
          EXPECT_EQ(s["counters"][k].get<double>(), 0) << out << " " << k;
        }
    }
  }
}

TEST_F(DistributedTest, OnlyTheOracleBaselineConsultsTheSimulatorsSuccess) {
  for (const std::string reward : {"vanilla", "binary", "uniform-3", "oracle"}) {
    WriteConfig({{"suite", "object"}, {"tasks", {3}}, {"iterations", 1}, {"max_horizon", 72}, {"group", 2},
                 {"horizon_stages", false}, {"reward", reward}, {"refills", 0}});
    fs::remove_all(dir_ / "run");
    std::vector<std::string> args = TttArgs(2, reward == "oracle" ? 0 : 1);
    args.push_back("--reward");
    args.push_back(reward);
    ProcessGroup g;
    const size_t ttt = g.Spawn("ttt", args, dir_ / ("ttt_" + reward + ".log"));
    ASSERT_TRUE(g.Wait(ttt, 120)) << reward;
    ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << reward << ", see " << dir_;
    double oracle = 0;
    int actors = 0;
    for (const auto& e : fs::directory_iterator(dir_ / "run" / "processes")) {
      const json s = Read(e.path());
      if (s["role"] != "actor") continue;
      ++actors;
      oracle += s["counters"]["oracle_calls"].get<double>();
    }
    EXPECT_EQ(actors, 2) << reward;
    if (reward == "oracle")
      EXPECT_GT(oracle, 0) << "the oracle baseline reads the simulator's success, and the counter sees it";
    else
      EXPECT_EQ(oracle, 0) << reward << " must never read the simulator's success";
  }
}

TEST_F(DistributedTest, CtrlCStopsEveryProcessItStarted) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 50}, {"horizon_stages", false}});
  ProcessGroup g;
  const size_t ttt = g.Spawn("ttt", TttArgs(2, 1), dir_ / "ttt.log");
  ASSERT_TRUE(FirstIterationEnds(g, ttt, dir_ / "run" / "metrics.jsonl", 60));
  ASSERT_EQ(ActorPids(run_id_).size(), 2u);
  g.Signal(ttt, SIGINT);
  ASSERT_TRUE(g.Wait(ttt, 30));
  const auto& p = g.processes()[ttt];
  ASSERT_TRUE(WIFEXITED(p.status));
  EXPECT_EQ(WEXITSTATUS(p.status), 130);
  EXPECT_EQ(PidsOf("evolve-", run_id_).size(), 0u) << "no process of the run is left";
}

TEST_F(DistributedTest, GarbageAndStrangersAreDroppedAndCountedAndNeverReachTheOptimizer) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 3}, {"max_horizon", 72},
               {"horizon_stages", false}});
  ProcessGroup g;
  // Without a key (on loopback), so that what the decoders and checks behind the MAC do is
  // what is tested here; the keyed run is the next test.
  std::vector<std::string> args = TttArgs(2, 1);
  args.push_back("--insecure");
  const size_t ttt = g.Spawn("ttt", args, dir_ / "ttt.log");
  ASSERT_TRUE(FirstIterationEnds(g, ttt, dir_ / "run" / "metrics.jsonl", 120))
      << "the run ended early, see " << dir_ / "ttt.log";
  lcm::LCM rogue(Url());
  ASSERT_TRUE(rogue.good());
  const std::vector<uint8_t> junk = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
  for (const char* noun : {"JOB", "ACK", "ROLLOUT", "WEIGHTS", "RESEND", "STATUS", "STAGE", "HEARTBEAT"})
    for (int k = 0; k < 3; ++k) rogue.publish(RunChannel(run_id_, noun), junk.data(), junk.size());
  // A job of another run on this run's channel, for every actor.
  for (pid_t pid : ActorPids(run_id_)) {
    job_t j{};
    j.run_id = "someone_else";
    j.sender = "coordinator-x-1";
    j.target = "actor-" + HostName() + "-" + std::to_string(pid);
    j.suite = "object";
    j.reward_mode = "interval";
    rogue.publish(RunChannel(run_id_, "JOB"), &j);
  }
  // A stranger claiming to be the learner with weights from the future.
  learner_status_t st{};
  st.run_id = run_id_;
  st.sender = "learner-rogue-1";
  st.weight_version = 1000000;
  for (int k = 0; k < 3; ++k) rogue.publish(RunChannel(run_id_, "STATUS"), &st);
  // A well-formed rollout with NaN inside, from a stranger: validated and rejected.
  rollout_t r{};
  r.run_id = run_id_;
  r.sender = "actor-rogue-1";
  r.job_id = 999999;
  r.group_id = 999999;
  r.group_size = 8;
  r.temperature = 1.0f;
  r.reward_mode = "interval";  // the run's mode and a test-time seed: the NaN is what is wrong
  r.init_seed = 3000001;
  r.num_chunks = 1;
  r.image = 64;
  r.image_levels = 1020;
  r.num_image_values = 6 * 64 * 64;
  r.images.assign(r.num_image_values, 500);
  r.num_proprio = kProprioDims;
  r.proprio.assign(kProprioDims, std::nanf(""));
  r.num_instruction_tokens = 1;
  r.instruction_tokens = {1};
  r.num_action_tokens = 56;
  r.action_tokens.assign(56, 3);
  r.logp_old.assign(56, -1.0f);
  // Sent three times each (datagrams may be lost); the second claims weights from the future.
  for (int copy = 0; copy < 3; ++copy) {
    for (int64_t version : {int64_t{0}, int64_t{1000000}}) {
      r.weight_version = version;
      r.job_id = 999999 - (version > 0);
      std::vector<uint8_t> bytes(r.getEncodedSize());
      r.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      PublishChunks(&rogue, RunChannel(run_id_, "ROLLOUT"),
                    SplitIntoChunks({run_id_, "actor-rogue-1", copy * 2 + (version > 0), "rollout", r.job_id}, bytes,
                                    60000),
                    {}, 20e6);
    }
  }
  // A flood of 10,000 chunk claims (issue 13 §6), one 1000-byte piece each: half claim a
  // 1 TiB payload (over the assembler's limit: refused), half a 200 MB one that the pieces
  // tile (kept as partials, evicted oldest first). A receiver that allocated what a header
  // claims would hold gigabytes; one that keeps what arrived holds at most 64 pieces.
  std::vector<chunk_t> claims;
  for (int k = 0; k < 10000; ++k) {
    chunk_t c{};
    c.run_id = run_id_;
    c.sender = "actor-rogue-2";
    c.seq = 100 + k;
    c.kind = "rollout";
    c.object_id = 5000000 + k;
    c.index = 0;
    c.total_size = k % 2 ? (int64_t{1} << 40) : int64_t{200000000};
    c.count = k % 2 ? 2000000 : 200000;  // 199,999 pieces of 1000 bytes < 200 MB <= 200,000 of them
    c.checksum = k;
    c.data.assign(1000, static_cast<uint8_t>(k));
    c.size = 1000;
    claims.push_back(std::move(c));
  }
  PublishChunks(&rogue, RunChannel(run_id_, "ROLLOUT"), claims, {}, 4e6);
  ASSERT_TRUE(g.Wait(ttt, 240)) << "the run did not finish";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  CheckRun(3, 2, 2);
  std::map<std::string, double> sum = SummedCounters();
  // Most of the 5,000 over-limit claims reached the learner and were refused (some
  // datagrams may be lost), and its memory stayed where a run's is (about 170-250 MB).
  EXPECT_GE(sum["learner.rollouts_invalid"], 2500);
  for (const auto& p : Read(dir_ / "run" / "processes.json"))
    if (p["name"] == "learner") {
      std::printf("flood: the learner refused %.0f payloads, peak memory %.0f MB\n", sum["learner.rollouts_invalid"],
                  p["peak_rss_mb"].get<double>());
      EXPECT_LT(p["peak_rss_mb"].get<double>(), 500) << p.dump();
    }
  EXPECT_GT(sum["actor.dropped_malformed"], 0);
  EXPECT_GT(sum["learner.dropped_malformed"], 0);
  EXPECT_GT(sum["coordinator.dropped_malformed"], 0);
  EXPECT_GT(sum["actor.dropped_foreign_run"], 0);
  EXPECT_GT(sum["actor.dropped_foreign_sender"], 0);
  EXPECT_GT(sum["coordinator.dropped_foreign_sender"], 0);
  // The NaN rollout is invalid (or stale, if the learner is far along); the one from the
  // future is stale. Neither reached a group: the weight version equals the groups used.
  EXPECT_GE(sum["learner.rollouts_invalid"] + sum["learner.rollouts_stale"], 2);
  EXPECT_GE(sum["learner.rollouts_stale"], 1);
}

TEST_F(DistributedTest, ALoggedRunPlayedBackShowsTheMonitorWhatItShowedLive) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 2}, {"max_horizon", 72},
               {"horizon_stages", false}, {"frames_hz", 4}});
  const int http = 20000 + (getpid() + 7) % 20000;
  const std::string replay_url = "udpm://239.255.76.98:" + std::to_string(port_) + "?ttl=0&recv_buf_size=8388608";
  ProcessGroup g;
  const size_t live = g.Spawn("monitor-live",
                              {EVOLVE_BIN_DIR "/evolve", "monitor", "--lcm-url", Url(), "--run-id", run_id_,
                               "--json", dir_ / "live.json"},
                              dir_ / "live.txt");
  ASSERT_TRUE(WaitForText(dir_ / "live.txt", "evolve monitor: listening", 30)) << "the live monitor never subscribed";
  std::vector<std::string> args = TttArgs(2, 1);
  args.push_back("--log");
  const size_t ttt = g.Spawn("ttt", args, dir_ / "ttt.log");
  ASSERT_TRUE(g.Wait(ttt, 240));
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  // The monitor rewrites its snapshot every refresh period: once it shows the run done and
  // every process's last word (all five of them stopping), it has heard everything.
  auto run_of = [&](const fs::path& p) {
    std::ifstream f(p);
    const json j = json::parse(f, nullptr, false);
    return j.is_discarded() || !j.contains("runs") || !j["runs"].contains(run_id_) ? json() : j["runs"][run_id_];
  };
  auto finished = [&](const json& r) {
    if (r.is_null() || !r.value("done", false) || r["processes"].size() != 5u) return false;
    for (const auto& p : r["processes"])
      if (p["state"] != "stopping") return false;
    return true;
  };
  EXPECT_TRUE(WaitUntil([&] { return finished(run_of(dir_ / "live.json")); }, 10))
      << "the live monitor never showed the finished run: " << run_of(dir_ / "live.json").dump();
  g.Signal(live, SIGINT);
  ASSERT_TRUE(g.Wait(live, 10));
  ASSERT_TRUE(fs::exists(dir_ / "run" / "lcm.log"));
  const size_t replayed = g.Spawn("monitor-replay",
                                  {EVOLVE_BIN_DIR "/evolve", "monitor", "--lcm-url", replay_url, "--run-id", run_id_,
                                   "--json", dir_ / "replay.json", "--http", std::to_string(http)},
                                  dir_ / "replay.txt");
  ASSERT_TRUE(WaitForText(dir_ / "replay.txt", "evolve monitor: listening", 30)) << "the replay monitor never subscribed";
  const size_t player = g.Spawn("lcm-logplayer",
                                {"/usr/bin/lcm-logplayer", "--lcm-url=" + replay_url, dir_ / "run" / "lcm.log"},
                                dir_ / "player.txt");
  ASSERT_TRUE(g.Wait(player, 120));
  EXPECT_TRUE(WaitUntil([&] { return finished(run_of(dir_ / "replay.json")); }, 10))
      << "the replay never showed the finished run: " << run_of(dir_ / "replay.json").dump();
  // The browser page of the played-back run, as during the run (issue 18 §2).
  const bool browser = Sh("command -v chromium");
  if (browser) {
    ASSERT_EQ(std::system(("chromium --headless --no-sandbox --disable-gpu --virtual-time-budget=4000 --dump-dom http://127.0.0.1:" +
                           std::to_string(http) + "/ > " + (dir_ / "dom.html").string() + " 2>/dev/null").c_str()),
              0);
  }
  g.Signal(replayed, SIGINT);
  ASSERT_TRUE(g.Wait(replayed, 10));
  const json a = Read(dir_ / "live.json")["runs"][run_id_], b = Read(dir_ / "replay.json")["runs"][run_id_];
  ASSERT_FALSE(a.is_null());
  ASSERT_FALSE(b.is_null()) << "the replay showed nothing";
  for (const char* k : {"iteration", "stage", "horizon", "weight_version", "done", "critic_calls", "rollouts_accepted"})
    EXPECT_EQ(a[k], b[k]) << k;
  EXPECT_NEAR(a["mean_reward"].get<double>(), b["mean_reward"].get<double>(), 1e-9);
  ASSERT_EQ(a["processes"].size(), b["processes"].size());
  EXPECT_EQ(a["processes"].size(), 2u + 1u + 1u + 1u);  // actors, critic, learner, coordinator
  for (size_t i = 0; i < a["processes"].size(); ++i)
    for (const char* k : {"sender", "role", "host", "pid", "state", "weight_version", "silent"})
      EXPECT_EQ(a["processes"][i][k], b["processes"][i][k]) << a["processes"][i]["sender"] << " " << k;
  // The curves per iteration and the camera frames come back too.
  ASSERT_EQ(a["history"].size(), 2u) << a.dump();
  ASSERT_EQ(b["history"].size(), a["history"].size()) << b.dump();
  for (size_t i = 0; i < a["history"].size(); ++i)
    for (const char* k : {"iteration", "mean_reward", "critic_calls", "rollouts", "rollouts_per_s"})
      EXPECT_EQ(a["history"][i][k], b["history"][i][k]) << i << " " << k;
  EXPECT_EQ(a["frames"].size(), 2u);
  EXPECT_EQ(b["frames"].size(), a["frames"].size());
  ASSERT_TRUE(browser) << "chromium missing: run deploy/setup.sh";
  const std::string dom = TextOf(dir_ / "dom.html");
  EXPECT_NE(dom.find("data-role=\"learner\""), std::string::npos) << dom;
  EXPECT_NE(dom.find("data-title=\"mean reward\" data-points=\"2\""), std::string::npos) << dom;
  EXPECT_NE(dom.find("data-loaded=\"128\""), std::string::npos) << dom;
}

TEST_F(DistributedTest, JavaTypesDecodeEveryChannelOfALiveRun) {
  WriteConfig({{"suite", "object"}, {"tasks", {0}}, {"iterations", 2}, {"max_horizon", 72},
               {"horizon_stages", false}});
  ProcessGroup g;
  const size_t java = g.Spawn("java", {EVOLVE_JAVA, "-cp", EVOLVE_JAVA_CLASSPATH, "DecodeRun", Url(), run_id_, "120"},
                              dir_ / "java.txt");
  ASSERT_TRUE(WaitForText(dir_ / "java.txt", "subscribed", 60)) << "the Java subscriber never subscribed";
  const size_t ttt = g.Spawn("ttt", TttArgs(2, 1), dir_ / "ttt.log");
  ASSERT_TRUE(g.Wait(ttt, 240));
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  ASSERT_TRUE(g.Wait(java, 60));
  std::ifstream f(dir_ / "java.txt");
  std::map<std::string, std::pair<int, int>> counts;
  for (std::string line; std::getline(f, line);) {
    std::istringstream in(line);
    std::string channel;
    int seen = 0, decoded = 0;
    if (line.rfind("EVOLVE_", 0) == 0 && in >> channel >> seen >> decoded) counts[channel] = {seen, decoded};
  }
  std::string run = run_id_;
  for (auto& c : run) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const char* noun : {"JOB", "ACK", "ROLLOUT", "WEIGHTS", "STATUS", "STAGE", "HEARTBEAT", "CRITIC_REQ",
                           "CRITIC_REP"}) {
    const std::string ch = "EVOLVE_" + run + "_" + noun;
    ASSERT_TRUE(counts.count(ch)) << ch << " never heard by the Java subscriber";
    EXPECT_GT(counts[ch].second, 0) << ch;
    EXPECT_EQ(counts[ch].first, counts[ch].second) << ch << ": some messages did not decode in Java";
  }
  for (const auto& [ch, c] : counts) EXPECT_EQ(c.first, c.second) << ch;
}

// Issue 18 §1: deploy/lcm-spy in a real window (an X server of the test's own, Xvfb) on a
// live run: the window's channel table lists every channel of the run with its decoded
// type, messages and none undecodable, the periodic ones at a non-zero rate; the field view
// of a heartbeat is readable (OCR of its screenshot finds the field names). The screenshots
// are left in build/tests/figures/ (docs/figures/lcm_spy*.png come from there).
TEST_F(DistributedTest, LcmSpyShowsEveryChannelOfALiveRunInARealWindow) {
  ASSERT_TRUE(Sh("command -v Xvfb && command -v tesseract")) << "Xvfb or tesseract missing: run deploy/setup.sh";
  const std::string display = ":" + std::to_string(200 + getpid() % 500);
  ProcessGroup x;
  x.Spawn("xvfb", {"/usr/bin/Xvfb", display, "-screen", "0", "1280x900x24", "-nolisten", "tcp"}, dir_ / "xvfb.log");
  const std::string socket = "/tmp/.X11-unix/X" + display.substr(1);
  for (int i = 0; i < 100 && !fs::exists(socket); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(socket)) << "Xvfb did not start, see " << dir_ / "xvfb.log";
  // Many iterations, stopped by Ctrl-C once the window is captured: the run must still be
  // live while lcm-spy listens (a short run could end under load before the capture, and
  // the learner's status rate would then read 0).
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 50}, {"max_horizon", 96}, {"horizon_stages", false}});
  ProcessGroup g;
  const size_t ttt = g.Spawn("ttt", TttArgs(2, 1), dir_ / "ttt.log");
  ASSERT_TRUE(FirstIterationEnds(g, ttt, dir_ / "run" / "metrics.jsonl", 180)) << "see " << dir_ / "ttt.log";
  const fs::path cap = dir_ / "spy";
  ProcessGroup spy;
  const size_t s = spy.Spawn("lcm-spy",
                             {"/usr/bin/env", "DISPLAY=" + display, "EVOLVE_BUILD_DIR=" EVOLVE_BUILD_DIR, EVOLVE_LCM_SPY,
                              "--lcm-url", Url(), "--capture", cap.string(), "--after", "6", "--fields", "HEARTBEAT"},
                             dir_ / "spy.log");
  ASSERT_TRUE(spy.Wait(s, 90));
  ASSERT_EQ(ProcessGroup::Describe(spy.processes()[s]), "exit 0") << TextOf(dir_ / "spy.log");
  ASSERT_FALSE(g.Wait(ttt, 0)) << "the run ended before lcm-spy's capture did, see " << dir_ / "ttt.log";
  g.Signal(ttt, SIGINT);
  ASSERT_TRUE(g.Wait(ttt, 60));
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 130") << "see " << dir_ / "ttt.log";
  // The table, as the window held it.
  std::ifstream f(cap / "channels.tsv");
  std::string header;
  ASSERT_TRUE(std::getline(f, header)) << "no channel table";
  std::vector<std::string> cols;
  {
    std::istringstream in(header);
    for (std::string c; std::getline(in, c, '\t');) cols.push_back(c);
  }
  auto col = [&](const std::string& name) { return std::find(cols.begin(), cols.end(), name) - cols.begin(); };
  ASSERT_LT(col("Hz"), static_cast<long>(cols.size())) << header;
  std::map<std::string, std::vector<std::string>> rows;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::istringstream in(line);
    for (std::string c; std::getline(in, c, '\t');) cells.push_back(c);
    if (!cells.empty()) rows[cells[0]] = cells;
  }
  std::string run = run_id_;
  for (auto& c : run) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::map<std::string, std::string> types = {
      {"JOB", "job_t"},         {"ACK", "ack_t"},         {"ROLLOUT", "chunk_t"},         {"WEIGHTS", "chunk_t"},
      {"STATUS", "learner_status_t"}, {"STAGE", "stage_t"}, {"HEARTBEAT", "heartbeat_t"},
      {"CRITIC_REQ", "critic_request_t"}, {"CRITIC_REP", "critic_reply_t"}};
  for (const auto& [noun, type] : types) {
    const std::string ch = "EVOLVE_" + run + "_" + noun;
    ASSERT_TRUE(rows.count(ch)) << ch << " is not in lcm-spy's table";
    const auto& r = rows[ch];
    ASSERT_EQ(r.size(), cols.size()) << ch;
    EXPECT_NE(r[col("Type")].find(type), std::string::npos) << ch << " shown as type '" << r[col("Type")] << "'";
    EXPECT_GT(std::stod(r[col("Num Msgs")]), 0) << ch;
    EXPECT_EQ(r[col("Undecodable")], "0") << ch;
    if (noun == "HEARTBEAT" || noun == "STATUS" || noun == "STAGE") {  // periodic: a rate at any moment
      EXPECT_GT(std::stod(r[col("Hz")]), 0) << ch;
    }
  }
  // The field view of a heartbeat, read back from the display by OCR.
  ASSERT_TRUE(fs::exists(cap / "fields_HEARTBEAT.png"));
  ASSERT_TRUE(Sh("tesseract " + (cap / "fields_HEARTBEAT.png").string() + " " + (dir_ / "ocr").string()));
  const std::string ocr = TextOf(dir_ / "ocr.txt");
  for (const char* field : {"weight_version", "counter_names", "state"})
    EXPECT_NE(ocr.find(field), std::string::npos) << field << " not read in the field view:\n" << ocr;
  fs::create_directories(EVOLVE_FIGURES_OUT);
  fs::copy_file(cap / "spy.png", fs::path(EVOLVE_FIGURES_OUT) / "lcm_spy.png", fs::copy_options::overwrite_existing);
  fs::copy_file(cap / "fields_HEARTBEAT.png", fs::path(EVOLVE_FIGURES_OUT) / "lcm_spy_heartbeat.png",
                fs::copy_options::overwrite_existing);
  x.StopAll();
}

// Issue 18 §2: `evolve monitor --http` in a real browser (headless Chromium) during a run
// whose actors publish camera frames: the page lists every process, draws the curves of
// the finished iterations and shows the actors' frames (each decoded by the browser); a
// screenshot is left in build/tests/figures/dashboard.png.
TEST_F(DistributedTest, TheBrowserDashboardShowsProcessesCurvesAndCameraFramesOfALiveRun) {
  ASSERT_TRUE(Sh("command -v chromium")) << "chromium missing: run deploy/setup.sh";
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 5}, {"max_horizon", 96},
               {"horizon_stages", false}, {"frames_hz", 4}});
  const int http = 20000 + getpid() % 20000;
  const std::string page = "http://127.0.0.1:" + std::to_string(http) + "/";
  ProcessGroup g;
  g.Spawn("monitor", {EVOLVE_BIN_DIR "/evolve", "monitor", "--run-id", run_id_, "--lcm-url", Url(), "--http",
                      std::to_string(http), "--duration", "600"},
          dir_ / "monitor.log");
  ASSERT_TRUE(WaitForText(dir_ / "monitor.log", "dashboard on http://127.0.0.1", 30)) << TextOf(dir_ / "monitor.log");
  const size_t ttt = g.Spawn("ttt", TttArgs(2, 1), dir_ / "ttt.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  while (LinesOf(dir_ / "run" / "metrics.jsonl") < 3 && std::chrono::steady_clock::now() < deadline) {
    ASSERT_FALSE(g.Wait(ttt, 0.1)) << "the run ended early, see " << dir_ / "ttt.log";
  }
  const std::string chromium = "chromium --headless --no-sandbox --disable-gpu --hide-scrollbars "
                               "--virtual-time-budget=5000 ";
  ASSERT_EQ(std::system((chromium + "--dump-dom " + page + " > " + (dir_ / "dom.html").string() + " 2> " +
                         (dir_ / "chromium.log").string()).c_str()), 0)
      << TextOf(dir_ / "chromium.log");
  const std::string dom = TextOf(dir_ / "dom.html");
  auto count = [&](const std::string& needle) {
    size_t n = 0;
    for (size_t at = dom.find(needle); at != std::string::npos; at = dom.find(needle, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("data-role=\"actor\""), 2u) << dom;
  EXPECT_EQ(count("data-role=\"critic\""), 1u);
  EXPECT_EQ(count("data-role=\"learner\""), 1u);
  EXPECT_EQ(count("data-role=\"coordinator\""), 1u);
  for (const char* curve : {"mean reward", "critic calls", "rollouts/s"}) {
    std::smatch m;
    const std::regex re(std::string("data-title=\"") + curve + "\" data-points=\"([0-9]+)\"");
    ASSERT_TRUE(std::regex_search(dom, m, re)) << curve << " not drawn:\n" << dom;
    EXPECT_GE(std::stoi(m[1]), 2) << curve << ": the finished iterations are not all on it";
  }
  EXPECT_GE(count("data-loaded=\"128\""), 1u) << "no camera frame decoded in the browser:\n" << dom;
  fs::create_directories(EVOLVE_FIGURES_OUT);
  EXPECT_TRUE(Sh("cd " + dir_.string() + " && " + chromium + "--window-size=1120,900 --screenshot=" +
                 (fs::path(EVOLVE_FIGURES_OUT) / "dashboard.png").string() + " " + page));
  ASSERT_TRUE(g.Wait(ttt, 240));
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  EXPECT_GT(SummedCounters().at("actor.frames_published"), 0);
  g.StopAll();
}

TEST_F(DistributedTest, WithASharedKeyAStrangerCannotInjectWeightsJobsOrRewards) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 3}, {"max_horizon", 72},
               {"horizon_stages", false}});
  const std::string key_file = dir_ / "run.key";
  std::ofstream(key_file) << "correct horse battery staple, thirty-two bytes or more\n";
  fs::permissions(key_file, fs::perms::owner_read | fs::perms::owner_write);
  setenv("EVOLVE_AUTH_KEY_FILE", key_file.c_str(), 1);  // inherited by evolve ttt and its processes
  ProcessGroup g;
  const size_t ttt = g.Spawn("ttt", TttArgs(2, 1), dir_ / "ttt.log");
  unsetenv("EVOLVE_AUTH_KEY_FILE");  // this test process is the stranger: it has no key
  ASSERT_TRUE(FirstIterationEnds(g, ttt, dir_ / "run" / "metrics.jsonl", 120))
      << "the run ended early, see " << dir_ / "ttt.log";
  // The stranger knows the formats and the learner's name (both are on the wire), not the key.
  const auto learner_pids = PidsOf("evolve-learner", run_id_);
  ASSERT_EQ(learner_pids.size(), 1u);
  const std::string learner = "learner-" + HostName() + "-" + std::to_string(learner_pids[0]);
  lcm::LCM rogue(Url());
  VlaPolicy policy;
  nn::Vec zeros = nn::Vec::Zero(policy.num_params());
  const auto payload = EncodeWeights(policy.architecture(), zeros);
  for (int64_t version = 1; version < 40; version += 3) {  // whatever version is next
    PublishChunks(&rogue, RunChannel(run_id_, "WEIGHTS"),
                  SplitIntoChunks({run_id_, learner, 1, "weights", version}, payload, 60000), {}, 100e6);
  }
  learner_status_t st{};
  st.run_id = run_id_;
  st.sender = learner;
  st.weight_version = 39;
  rogue.publish(RunChannel(run_id_, "STATUS"), &st);
  for (pid_t pid : ActorPids(run_id_)) {
    job_t j{};
    j.run_id = run_id_;
    j.sender = "coordinator-x-1";
    j.target = "actor-" + HostName() + "-" + std::to_string(pid);
    j.suite = "object";
    j.reward_mode = "oracle";
    j.horizon = 8;
    j.job_id = 123456;
    j.group_size = 8;
    rogue.publish(RunChannel(run_id_, "JOB"), &j);
    critic_reply_t r{};
    r.run_id = run_id_;
    r.target = j.target;
    r.progress = 100;
    for (int64_t id = 0; id < 200; ++id) {
      r.request_id = id;
      rogue.publish(RunChannel(run_id_, "CRITIC_REP"), &r);
    }
  }
  ASSERT_TRUE(g.Wait(ttt, 240)) << "the run did not finish";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  CheckRun(3, 2, 2);  // every actor on the learner's own weights (checksums equal), versions consistent
  std::map<std::string, double> sum = SummedCounters();
  EXPECT_GT(sum["actor.dropped_unauthenticated"], 0);
  EXPECT_EQ(sum["actor.oracle_calls"], 0);  // the forged oracle job never ran
}


// A process that holds the run's key can still not make an actor use the oracle reward, an
// evaluation init state, another τ or an unbounded horizon (the actor checks every job
// against its own configuration, acknowledges the job so it is not retransmitted, refuses
// and counts it), nor pose as the learner: its weights and status lack the learner's
// Ed25519 signature (the coordinator's jobs are signed too, but a job the actor would
// refuse anyway shows the second line of defence).
TEST_F(DistributedTest, AKeyHolderCanNeitherMisuseAnActorNorPoseAsTheLearner) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 3}, {"max_horizon", 72},
               {"horizon_stages", false}});
  const std::string key = "correct horse battery staple, kept by an insider";
  const std::string key_file = dir_ / "run.key";
  std::ofstream(key_file) << key;
  fs::permissions(key_file, fs::perms::owner_read | fs::perms::owner_write);
  setenv("EVOLVE_AUTH_KEY_FILE", key_file.c_str(), 1);
  ProcessGroup g;
  const size_t ttt = g.Spawn("ttt", TttArgs(2, 1), dir_ / "ttt.log");
  unsetenv("EVOLVE_AUTH_KEY_FILE");
  ASSERT_TRUE(FirstIterationEnds(g, ttt, dir_ / "run" / "metrics.jsonl", 120))
      << "the run ended early, see " << dir_ / "ttt.log";
  const MessageAuth insider(key);
  // The jobs are signed with the coordinator's own key (read from the run directory), so
  // that what stops them is the actor's check of its configuration alone.
  MessageAuth as_coordinator(key);
  std::string secret, error;
  ASSERT_TRUE(LoadSigningKey((dir_ / "run" / "keys" / "coordinator.sign.key").string(), &secret, &error)) << error;
  as_coordinator.SetSigningKey(secret);
  lcm::LCM rogue(Url());
  int64_t seq = 900000;
  const auto actors = ActorPids(run_id_);
  for (pid_t pid : actors) {
    for (int kind = 0; kind < 4; ++kind) {
      job_t j{};
      j.utime = 1;
      j.run_id = run_id_;
      j.sender = "coordinator-insider-1";
      j.seq = ++seq;
      j.job_id = seq;
      j.target = "actor-" + HostName() + "-" + std::to_string(pid);
      j.suite = "object";
      j.task = 0;
      j.init_seed = 3000001;
      j.group_id = seq;
      j.group_size = 8;
      j.horizon = 16;
      j.reward_mode = "interval";
      j.temperature = 1.0f;
      j.tau = 0.95f;
      if (kind == 0) j.reward_mode = "oracle";
      if (kind == 1) j.init_seed = 7;  // an evaluation state
      if (kind == 2) j.tau = 0.05f;    // done at once
      if (kind == 3) j.horizon = 100000;
      for (int copy = 0; copy < 2; ++copy) as_coordinator.Publish(&rogue, RunChannel(run_id_, "JOB"), j);
    }
  }
  // Posing as the learner with the run key but not the learner's signing key: a weight set
  // of zeros for whatever version is next, and a status announcing it. Every copy fails the
  // learner's signature at the actors and the coordinator.
  const auto learner_pids = PidsOf("evolve-learner", run_id_);
  ASSERT_EQ(learner_pids.size(), 1u);
  const std::string learner = "learner-" + HostName() + "-" + std::to_string(learner_pids[0]);
  VlaPolicy policy;
  const auto payload = EncodeWeights(policy.architecture(), nn::Vec::Zero(policy.num_params()));
  for (int64_t version = 1; version < 12; version += 2)
    for (const chunk_t& c : SplitIntoChunks({run_id_, learner, 900 + version, "weights", version}, payload, 60000))
      insider.Publish(&rogue, RunChannel(run_id_, "WEIGHTS"), c);
  learner_status_t st{};
  st.run_id = run_id_;
  st.sender = learner;
  st.weight_version = 11;
  for (int k = 0; k < 3; ++k) insider.Publish(&rogue, RunChannel(run_id_, "STATUS"), st);
  ASSERT_TRUE(g.Wait(ttt, 240)) << "the run did not finish";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  CheckRun(3, 2, 2);
  std::map<std::string, double> sum = SummedCounters();
  EXPECT_EQ(sum["actor.jobs_refused"], 4.0 * actors.size()) << "each forged job refused once (its copy is a duplicate)";
  EXPECT_EQ(sum["actor.dropped_unauthenticated"], 0) << "the insider's messages carried the run's MAC";
  EXPECT_GT(sum["actor.dropped_forged_role"], 0) << "weights and a status not signed by the learner";
  EXPECT_GT(sum["coordinator.dropped_forged_role"], 0) << "a status not signed by the learner";
  EXPECT_EQ(sum["actor.weights_rejected"], 0) << "the forged weights never reached the assembler";
  EXPECT_EQ(sum["actor.oracle_calls"], 0);
  EXPECT_EQ(sum["learner.rollouts_refused"], 0);
}

// A recording of the run played back into the same, still running, run (what an attacker
// on the segment could do without any key): every replayed message is dropped and counted,
// no weight set is sent again because of it, and the weight version still equals the
// groups used.
TEST_F(DistributedTest, ARecordedRunReplayedIntoItselfIsDroppedAndCounted) {
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 4}, {"max_horizon", 72},
               {"horizon_stages", false}});
  ProcessGroup g;
  std::vector<std::string> args = TttArgs(2, 1);
  args.push_back("--log-all");
  const size_t ttt = g.Spawn("ttt", args, dir_ / "ttt.log");
  ASSERT_TRUE(FirstIterationEnds(g, ttt, dir_ / "run" / "metrics.jsonl", 120))
      << "the run ended early, see " << dir_ / "ttt.log";
  ASSERT_TRUE(fs::exists(dir_ / "run" / "run.key")) << "evolve ttt makes a key for every run";
  EXPECT_EQ(fs::status(dir_ / "run" / "run.key").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  // What was recorded so far (jobs, acks, weights, statuses, critic traffic), at 4x speed.
  fs::copy_file(dir_ / "run" / "lcm.log", dir_ / "recorded.log");
  const size_t player = g.Spawn("lcm-logplayer",
                                {"/usr/bin/lcm-logplayer", "-s", "4", "--lcm-url=" + Url(), dir_ / "recorded.log"},
                                dir_ / "player.txt");
  ASSERT_TRUE(g.Wait(player, 120));
  ASSERT_TRUE(g.Wait(ttt, 240)) << "the run did not finish";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  CheckRun(4, 2, 2);  // the weight version equals the groups used; every actor on the learner's checksum
  std::map<std::string, double> sum = SummedCounters();
  EXPECT_GT(sum["actor.dropped_replay"], 0) << "replayed jobs, weights and statuses reach the actors";
  EXPECT_GT(sum["learner.dropped_replay"], 0) << "replayed rollout chunks and resend requests reach the learner";
  EXPECT_GT(sum["coordinator.dropped_replay"], 0) << "replayed acks and statuses reach the coordinator";
  EXPECT_EQ(sum["actor.dropped_unauthenticated"] + sum["learner.dropped_unauthenticated"] +
                sum["coordinator.dropped_unauthenticated"],
            0)
      << "a replay carries valid MACs: it is caught by freshness alone";
  EXPECT_EQ(sum["actor.oracle_calls"], 0);
}

// Runs a small TTT inside a network namespace of its own where iptables drops a fraction
// of all UDP datagrams at random.
void DistributedTest::RunWithLoss(double probability) {
  const std::string ns = "evdrop" + std::to_string(getpid()) + "_" + std::to_string(static_cast<int>(probability * 100));
  if (geteuid() != 0 || !Sh("command -v ip") || !Sh("command -v iptables") || !Sh("ip netns add " + ns))
    GTEST_SKIP() << "needs root, ip and iptables to make a lossy network namespace";
  struct Cleanup {
    std::string ns;
    ~Cleanup() { Sh("ip netns del " + ns); }
  } cleanup{ns};
  ASSERT_TRUE(Sh("ip netns exec " + ns + " ip link set lo up"));
  ASSERT_TRUE(Sh("ip netns exec " + ns + " ip route add 224.0.0.0/4 dev lo"));
  ASSERT_TRUE(Sh("ip netns exec " + ns +
                 " iptables -A INPUT -p udp -m statistic --mode random --probability " + std::to_string(probability) +
                 " -j DROP"));
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 2}, {"max_horizon", 72},
               {"horizon_stages", false}, {"retransmit_first_s", 0.3}});
  std::vector<std::string> args = {"/usr/sbin/ip", "netns", "exec", ns};
  for (const auto& a : TttArgs(3, 2)) args.push_back(a);
  if (access(args[0].c_str(), X_OK) != 0) args[0] = "/sbin/ip";
  ProcessGroup g;
  const size_t ttt = g.Spawn("ttt", args, dir_ / "ttt.log");
  ASSERT_TRUE(g.Wait(ttt, 300)) << "the run did not finish in 300 s";
  ASSERT_EQ(ProcessGroup::Describe(g.processes()[ttt]), "exit 0") << "see " << dir_ / "ttt.log";
  CheckRun(2, 2, 3);
  EXPECT_GT(Recoveries(), 0) << "with datagrams lost something must have been sent again";
  std::printf("loss %.0f%%: %.0f recoveries (retransmissions, weight fetches, critic resends, resends served)\n",
              100 * probability, Recoveries());
  std::string counters;
  for (const auto& e : fs::directory_iterator(dir_ / "run" / "processes")) counters += Read(e.path()).dump() + "\n";
  RecordProperty("processes", counters);
}

TEST_F(DistributedTest, TenPercentOfDatagramsDroppedStillFinishesOnOneWeightSet) { RunWithLoss(0.10); }

// The multi-host case on one machine: the learner, coordinator and critic worker in one
// network namespace, the actors in two others, each joined to the first by a veth pair
// (a LAN segment each), LCM with ttl=1 as on a real network.
TEST_F(DistributedTest, ActorsOnOtherHostsAcrossVethPairsTrainWithTheLearner) {
  const std::string tag = std::to_string(getpid() % 10000);
  const std::string hub = "evhub" + tag, h1 = "evh1" + tag, h2 = "evh2" + tag;
  if (geteuid() != 0 || !Sh("command -v ip") || !Sh("ip netns add " + hub))
    GTEST_SKIP() << "needs root and ip to make network namespaces";
  struct Cleanup {
    std::vector<std::string> ns;
    ~Cleanup() {
      for (const auto& n : ns) Sh("ip netns del " + n);
    }
  } cleanup{{hub, h1, h2}};
  ASSERT_TRUE(Sh("ip netns add " + h1) && Sh("ip netns add " + h2));
  // One bridge in the hub joins both segments, so multicast from either host reaches all.
  ASSERT_TRUE(Sh("ip -n " + hub + " link add br0 type bridge") && Sh("ip -n " + hub + " link set br0 up"));
  ASSERT_TRUE(Sh("ip -n " + hub + " addr add 10.77.0.1/24 dev br0"));
  int host = 2;
  for (const std::string& h : {h1, h2}) {
    const std::string a = "va" + std::to_string(host) + tag, b = "vb" + std::to_string(host) + tag;
    ASSERT_TRUE(Sh("ip link add " + a + " netns " + hub + " type veth peer name " + b + " netns " + h));
    ASSERT_TRUE(Sh("ip -n " + hub + " link set " + a + " master br0") && Sh("ip -n " + hub + " link set " + a + " up"));
    ASSERT_TRUE(Sh("ip -n " + h + " addr add 10.77.0." + std::to_string(host) + "/24 dev " + b));
    ASSERT_TRUE(Sh("ip -n " + h + " link set " + b + " up") && Sh("ip -n " + h + " link set lo up"));
    ASSERT_TRUE(Sh("ip -n " + h + " route add 224.0.0.0/4 dev " + b));
    ++host;
  }
  ASSERT_TRUE(Sh("ip -n " + hub + " link set lo up") && Sh("ip -n " + hub + " route add 224.0.0.0/4 dev br0"));
  WriteConfig({{"suite", "object"}, {"tasks", {0, 1}}, {"iterations", 2}, {"max_horizon", 72},
               {"horizon_stages", false}});
  const fs::path run = dir_ / "run";
  fs::create_directories(run / "logs");
  const std::string url = "udpm://239.255.76.96:" + std::to_string(port_) + "?ttl=1&recv_buf_size=8388608";
  const std::string cfg = dir_ / "config.json";
  // ttl=1 leaves the host: every process needs the run's key (inherited through ip netns exec).
  const std::string key_file = (dir_ / "run.key").string();
  ASSERT_EQ(MessageAuth::WriteNewKey(key_file), "");
  setenv("EVOLVE_AUTH_KEY_FILE", key_file.c_str(), 1);
  struct UnsetKey {
    ~UnsetKey() { unsetenv("EVOLVE_AUTH_KEY_FILE"); }
  } unset_key;
  auto in = [&](const std::string& ns, const std::string& exe, std::vector<std::string> extra) {
    std::vector<std::string> a = {access("/usr/sbin/ip", X_OK) == 0 ? "/usr/sbin/ip" : "/sbin/ip", "netns", "exec", ns};
    for (const auto& x : RoleArgs(exe, extra, url)) a.push_back(x);
    return a;
  };

  ProcessGroup g;
  g.Spawn("critic", in(hub, "evolve-critic", {"--critic", dir_ / "critic.ckpt"}), run / "logs/critic.log");
  const size_t learner = g.Spawn(
      "learner", in(hub, "evolve-learner", {"--config", cfg, "--out", run, "--policy", dir_ / "policy.ckpt"}),
      run / "logs/learner.log");
  std::vector<size_t> actors;
  actors.push_back(g.Spawn("actor-h1", in(h1, "evolve-actor", {"--config", cfg, "--out", run}), run / "logs/a1.log"));
  actors.push_back(g.Spawn("actor-h2", in(h2, "evolve-actor", {"--config", cfg, "--out", run}), run / "logs/a2.log"));
  const size_t coordinator = g.Spawn("coordinator", in(hub, "evolve-coordinator", {"--config", cfg, "--out", run}),
                                     run / "logs/coordinator.log");
  ASSERT_TRUE(g.Wait(coordinator, 240)) << "the run did not finish across the veth pairs";
  EXPECT_EQ(ProcessGroup::Describe(g.processes()[coordinator]), "exit 0");
  ASSERT_TRUE(g.Wait(learner, 30));
  for (size_t a : actors) ASSERT_TRUE(g.Wait(a, 30));
  g.StopAll();
  RecordExits(g, run);
  CheckRun(2, 2, 2);
  // Both hosts' actors did work.
  for (const auto& e : fs::directory_iterator(run / "processes")) {
    const json s = Read(e.path());
    if (s["role"] == "actor") {
      EXPECT_GT(s["counters"]["jobs_done"].get<double>(), 0) << s.dump();
    }
  }
}

TEST_F(DistributedTest, ThirtyPercentOfDatagramsDroppedStillFinishesOnOneWeightSet) { RunWithLoss(0.30); }

}  // namespace
}  // namespace evolve
