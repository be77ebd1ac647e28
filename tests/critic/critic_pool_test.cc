// The critic pool over real LCM (udpm on a non-default port, loopback) between separate
// processes: requests spread over two evolve-critic workers, the answers are the critic's,
// a request to a worker killed with SIGKILL is answered by the other, and SIGTERM stops a
// worker cleanly.
#include <gtest/gtest.h>
#include <chrono>
#include <thread>
#include <fstream>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <random>
#include <map>
#include <set>

#include "critic/critic_client.h"
#include "critic/progress_critic.h"
#include "learner/instruction_tokenizer.h"
#include "learner/nn/checkpoint.h"

#include "evolve/critic_request_t.hpp"
#include "evolve/heartbeat_t.hpp"
#include "lcmtypes/typed_subscription.h"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"

namespace evolve {
namespace {

// One run id per test process (run-scoped channels keep runs apart) and one port too:
// ctest runs these tests in parallel, and the flood test's 100,000 requests on a shared
// port filled the other test's receive buffers (its requests went unanswered; seen with
// two of these tests at once beside an experiment). A receive buffer large enough for a
// burst of requests (deploy/setup.sh raises rmem_max).
const std::string& RunId() {
  static const std::string id = "pooltest_" + std::to_string(getpid());
  return id;
}
const char* Url() {
  static const std::string url =
      "udpm://239.255.76.91:" + std::to_string(9100 + (getpid() % 400) * 2) + "?ttl=0&recv_buf_size=8388608";
  return url.c_str();
}

pid_t StartWorker(const std::string& ckpt, const std::string& id, const char* max_queue = "256") {
  const std::string run = RunId(), url = Url();  // in the parent: the child's pid would differ
  const pid_t pid = fork();
  if (pid == 0) {
    execl(EVOLVE_CRITIC_BIN, EVOLVE_CRITIC_BIN, "--lcm-url", url.c_str(), "--run-id", run.c_str(), "--critic", ckpt.c_str(),
          "--id", id.c_str(), "--max-wait-ms", "2", "--max-queue", max_queue, static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

class CriticPoolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    critic_.Init(&params_, 7);
    params_ += nn::Vec::Random(params_.size()) * 0.3f;
    ckpt_ = (std::filesystem::temp_directory_path() / ("pool_critic_" + std::to_string(getpid()) + ".ckpt")).string();
    std::string error;
    ASSERT_TRUE(nn::SaveCheckpoint(ckpt_, {critic_.architecture(), params_, {}, "{}"}, &error)) << error;
    workers_ = {StartWorker(ckpt_, "critic-a"), StartWorker(ckpt_, "critic-b")};
    std::mt19937_64 rng(1);
    std::uniform_int_distribution<int> byte(0, 255);
    frames_.assign(8, std::vector<uint8_t>(64 * 64 * 6));
    for (auto& f : frames_)
      for (auto& v : f) v = static_cast<uint8_t>(byte(rng));
  }
  void TearDown() override {
    for (pid_t p : workers_)
      if (p > 0) {
        kill(p, SIGKILL);
        waitpid(p, nullptr, 0);
      }
    std::filesystem::remove(ckpt_);
  }
  double Local(int a, int b) { return Local(frames_[a].data(), frames_[b].data()); }
  double Local(const uint8_t* a, const uint8_t* b) {
    ProgressCritic::Batch batch;
    ProgressCritic::Workspace ws;
    ProgressCritic::ResizeBatch(1, 64, &batch);
    critic_.SetFrame(a, a + 64 * 64 * 3, 64, &batch, 0, 0);
    critic_.SetFrame(b, b + 64 * 64 * 3, 64, &batch, 0, 1);
    batch.tokens[0] = InstructionTokenizer::Benchmark().Encode("turn on the stove");
    critic_.Forward(params_.data(), batch, &ws);
    return ws.value(0, 0);
  }
  std::vector<CriticClient::Pair> Pairs(int n) {
    std::vector<CriticClient::Pair> p;
    for (int i = 0; i < n; ++i) p.push_back({frames_[i % 8].data(), frames_[(i * 3 + 1) % 8].data()});
    return p;
  }
  ProgressCritic critic_;
  nn::Vec params_;
  std::string ckpt_;
  std::vector<pid_t> workers_;
  std::vector<std::vector<uint8_t>> frames_;
};

TEST_F(CriticPoolTest, SpreadsOverWorkersAndFailsOverWhenOneDies) {
  lcm::LCM lcm(Url());
  ASSERT_TRUE(lcm.good());
  CriticClientOptions o;
  o.timeout_ms = 200;
  CriticClient client(&lcm, RunId(), "actor-test", o);
  // Both workers announce themselves by heartbeat.
  for (int i = 0; i < 100 && client.LiveWorkers().size() < 2; ++i) lcm.handleTimeout(50);
  ASSERT_EQ(client.LiveWorkers().size(), 2u);

  const auto pairs = Pairs(16);
  const auto values = client.Score(pairs, 64, "turn on the stove");
  ASSERT_EQ(values.size(), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(values[i], Local(i % 8, (i * 3 + 1) % 8), 1e-3) << i;
  const std::set<std::string> by(client.last_answered_by().begin(), client.last_answered_by().end());
  EXPECT_EQ(by.size(), 2u) << "requests spread over both workers";

  kill(workers_[0], SIGKILL);  // critic-a dies without a word
  waitpid(workers_[0], nullptr, 0);
  workers_[0] = -1;
  const auto again = client.Score(Pairs(16), 64, "turn on the stove");
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(again[i], Local(i % 8, (i * 3 + 1) % 8), 1e-3) << i;
  for (const auto& w : client.last_answered_by()) EXPECT_EQ(w, "critic-b");
  EXPECT_GT(client.resends(), 0) << "requests to the dead worker were sent again";

  kill(workers_[1], SIGTERM);  // clean shutdown
  int status = 0;
  waitpid(workers_[1], &status, 0);
  workers_[1] = -1;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "evolve-critic exits 0 on SIGTERM";
}

TEST_F(CriticPoolTest, MalformedRequestsAreDroppedNotAnswered) {
  lcm::LCM lcm(Url());
  CriticClientOptions o;
  o.timeout_ms = 100;
  o.max_attempts = 2;
  CriticClient client(&lcm, RunId(), "actor-bad", o);
  for (int i = 0; i < 100 && client.LiveWorkers().size() < 2; ++i) lcm.handleTimeout(50);
  ASSERT_EQ(client.LiveWorkers().size(), 2u) << "both workers must be up, or the test would pass for nothing";
  // 32x32 frames do not fit the 64x64 critic: workers drop them, the client gives up.
  EXPECT_THROW(client.Score({{frames_[0].data(), frames_[1].data()}}, 32, "x"), std::runtime_error);
  // The workers were alive all along, and still answer a well-formed request.
  const auto values = client.Score(Pairs(2), 64, "turn on the stove");
  ASSERT_EQ(values.size(), 2u);
  EXPECT_NEAR(values[0], Local(0, 1), 1e-3);
}

// One rollout's interval-mode checks (the newest frame against the latest milestone, a
// new milestone every 4 checks) with an affinity key: every check goes to one worker, and
// that worker encodes each frame once (its heartbeat counts the encodings).
TEST_F(CriticPoolTest, OneRolloutsChecksMeetOneWorkerThatEncodesEachFrameOnce) {
  lcm::LCM lcm(Url());
  CriticClient client(&lcm, RunId(), "actor-interval");
  for (int i = 0; i < 100 && client.LiveWorkers().size() < 2; ++i) lcm.handleTimeout(50);
  ASSERT_EQ(client.LiveWorkers().size(), 2u);
  std::map<std::string, double> encoded, hits;
  long malformed = 0;
  TypedSubscription<heartbeat_t> heartbeats(
      &lcm, RunChannel(RunId(), "HEARTBEAT"),
      [&](const heartbeat_t& h) {
        for (int i = 0; i < h.num_counters; ++i) {
          if (h.counter_names[i] == "frames_encoded") encoded[h.sender] = h.counter_values[i];
          if (h.counter_names[i] == "encoding_cache_hits") hits[h.sender] = h.counter_values[i];
        }
      },
      &malformed);
  std::mt19937_64 rng(9);
  std::vector<std::vector<uint8_t>> f(17, std::vector<uint8_t>(64 * 64 * 6));
  for (auto& x : f)
    for (auto& v : x) v = static_cast<uint8_t>(rng());
  std::set<std::string> by;
  for (int c = 1; c <= 16; ++c) {
    const int milestone = 4 * ((c - 1) / 4);
    const auto v = client.Score({{f[milestone].data(), f[c].data()}}, 64, "turn on the stove", /*affinity=*/5);
    ASSERT_EQ(v.size(), 1u);
    EXPECT_NEAR(v[0], Local(f[milestone].data(), f[c].data()), 1e-3) << "check " << c;
    by.insert(client.last_answered_by()[0]);
  }
  ASSERT_EQ(by.size(), 1u) << "one rollout, one worker";
  const std::string w = *by.begin();
  for (int i = 0; i < 60 && encoded[w] < 17; ++i) lcm.handleTimeout(50);  // the next heartbeat
  EXPECT_EQ(encoded[w], 17) << "frame 0, then one new frame per check";
  EXPECT_EQ(hits[w], 15);
}

long PeakRssKb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

// 100,000 well-formed requests as fast as this process can publish them, all to one
// worker: its queue is bounded (it sheds the excess and counts it), its peak memory stays
// within a bound, and it answers afterwards.
TEST_F(CriticPoolTest, AFloodOfRequestsIsShedWithinBoundedMemoryAndTheWorkerGoesOn) {
  // critic-a again with a queue of 32: the socket's buffer alone holds more than that, so
  // the bound is reached however fast this machine lets the worker drain (with the default
  // 256 it was reached only when the flood outran the worker, which load decided).
  kill(workers_[0], SIGKILL);
  waitpid(workers_[0], nullptr, 0);
  workers_[0] = StartWorker(ckpt_, "critic-a", "32");
  lcm::LCM lcm(Url());
  CriticClientOptions o;
  o.timeout_ms = 300;
  CriticClient client(&lcm, RunId(), "actor-flood", o);
  for (int i = 0; i < 100 && client.LiveWorkers().size() < 2; ++i) lcm.handleTimeout(50);
  ASSERT_EQ(client.LiveWorkers().size(), 2u);
  const long before_kb = PeakRssKb(workers_[0]);
  // critic-a's heartbeats: its shed count, and how many in a row found its queue empty with
  // nothing taken in since the one before (the flood is over for it).
  double shed = 0, taken = -1;
  int settled = 0;
  long malformed = 0;
  TypedSubscription<heartbeat_t> heartbeats(
      &lcm, RunChannel(RunId(), "HEARTBEAT"),
      [&](const heartbeat_t& h) {
        if (h.sender != "critic-a") return;
        std::map<std::string, double> c;
        for (int i = 0; i < h.num_counters; ++i) c[h.counter_names[i]] = h.counter_values[i];
        shed = std::max(shed, c["shed"]);
        const double now_taken = c["requests"] + c["shed"];
        settled = c["queue"] == 0 && now_taken == taken ? settled + 1 : 0;
        taken = now_taken;
      },
      &malformed);
  critic_request_t m{};
  m.run_id = RunId();
  m.sender = "actor-flooder";
  m.worker = "critic-a";
  m.instruction = "turn on the stove";
  m.height = m.width = 64;
  m.channels = 6;
  m.frame_size = 64 * 64 * 6;
  m.frame_a.assign(frames_[0].begin(), frames_[0].end());
  m.frame_b.assign(frames_[1].begin(), frames_[1].end());
  for (int i = 0; i < 100000; ++i) {
    m.request_id = i;
    m.frame_b[0] = static_cast<uint8_t>(i);  // a new frame each time: the encoding cache cannot answer the flood
    m.frame_b[1] = static_cast<uint8_t>(i >> 8);
    PublishSigned(&lcm, RunChannel(RunId(), "CRITIC_REQ"), m);
  }
  // Readiness, not a fixed settle: two heartbeats in a row with the queue empty and nothing
  // new taken in (the worker has read and handled, or shed, all of the flood that reached it).
  for (int i = 0; i < 600 && settled < 2; ++i) lcm.handleTimeout(50);
  ASSERT_GE(settled, 2) << "the flooded worker never settled (shed " << shed << ", taken " << taken << ")";
  const long after_kb = PeakRssKb(workers_[0]);
  ASSERT_GT(before_kb, 0);
  EXPECT_LT(after_kb, before_kb + 64 * 1024) << "peak memory grew from " << before_kb << " to " << after_kb << " kB";
  const auto values = client.Score(Pairs(4), 64, "turn on the stove");
  ASSERT_EQ(values.size(), 4u) << "the flooded worker and its peer still answer";
  EXPECT_NEAR(values[0], Local(0, 1), 1e-3);
  EXPECT_EQ(waitpid(workers_[0], nullptr, WNOHANG), 0) << "the flooded worker is alive";
  EXPECT_GT(shed, 0) << "the queue bound was never reached: the flood did not test it";
  std::printf("flood: peak memory %ld -> %ld kB, %.0f requests shed\n", before_kb, after_kb, shed);
}

}  // namespace
}  // namespace evolve
