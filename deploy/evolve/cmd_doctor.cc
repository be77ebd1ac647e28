// evolve doctor: checks one host before a run (issue 18 section 5): EGL renders, the UDP
// receive buffer limit and the URL's recv_buf_size, multicast reaching this host, the auth
// key file, free disk in the run directory, and the CPU features the binaries need. Each
// check prints PASS, WARN or FAIL with what to do; exit 0 unless a check failed.
#include <sys/statvfs.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <regex>
#include <thread>

#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "actor/sim/suites.h"
#include "deploy/cli/flag_parser.h"
#include "deploy/evolve/commands.h"
#include "evolve_cpu_features.h"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"

namespace evolve::cli {
namespace {

constexpr long kWantRmem = 16 * 1024 * 1024;

struct Report {
  int failed = 0, warned = 0;
  void Line(const char* verdict, const std::string& what, const std::string& detail) {
    std::printf("%-5s %-22s %s\n", verdict, what.c_str(), detail.c_str());
    failed += verdict[0] == 'F';
    warned += verdict[0] == 'W';
  }
};

long ReadLong(const std::string& path) {
  std::ifstream f(path);
  long v = -1;
  f >> v;
  return f ? v : -1;
}

void CheckEgl(Report* r) {
  std::string error;
  auto env = SimEnv::Create(FindTask("object", 0), &error, 64);
  if (!env) return r->Line("FAIL", "EGL rendering", "the scene did not build: " + error);
  auto renderer = SceneRenderer::Create(env->model(), 64, &error);
  if (!renderer) {
    return r->Line("FAIL", "EGL rendering",
                   error + " (install libegl-mesa0 and libgl1-mesa-dri, or a GPU driver with EGL)");
  }
  std::vector<uint8_t> rgb;
  const auto start = std::chrono::steady_clock::now();
  renderer->Render(env->data(), "agentview", &rgb);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  uint8_t lo = 255, hi = 0;
  for (uint8_t v : rgb) lo = std::min(lo, v), hi = std::max(hi, v);
  if (hi - lo < 16) return r->Line("FAIL", "EGL rendering", "a 64x64 frame came back blank (all pixels near " + std::to_string(lo) + ")");
  char text[96];
  std::snprintf(text, sizeof text, "a 64x64 agentview frame in %.1f ms", ms);
  r->Line("PASS", "EGL rendering", text);
}

void CheckBuffers(const std::string& url, Report* r) {
  const long rmem = ReadLong("/proc/sys/net/core/rmem_max");
  if (rmem < 0) r->Line("WARN", "net.core.rmem_max", "cannot read /proc/sys/net/core/rmem_max");
  else if (rmem < kWantRmem)
    r->Line("FAIL", "net.core.rmem_max", std::to_string(rmem) + " bytes; LCM loses weight bursts below 16 MB: run 'sudo sysctl -w net.core.rmem_max=16777216'");
  else r->Line("PASS", "net.core.rmem_max", std::to_string(rmem) + " bytes");
  std::smatch m;
  if (!std::regex_search(url, m, std::regex("recv_buf_size=([0-9]+)"))) {
    r->Line("WARN", "recv_buf_size", "the URL '" + url + "' sets none: add ?recv_buf_size=8388608 (or more) to it");
  } else {
    const long want = std::stol(m[1]);
    if (want < 2 * 1024 * 1024) r->Line("WARN", "recv_buf_size", std::to_string(want) + " bytes is small for 7.6 MB weight sets: use 8388608");
    else if (rmem >= 0 && want > rmem) r->Line("FAIL", "recv_buf_size", std::to_string(want) + " bytes asked, but the kernel caps it at rmem_max " + std::to_string(rmem));
    else r->Line("PASS", "recv_buf_size", std::to_string(want) + " bytes");
  }
}

void CheckMulticast(const std::string& url, Report* r) {
  lcm::LCM lcm(url);
  if (!lcm.good()) return r->Line("FAIL", "LCM / multicast", "LCM did not start on '" + url + "' (no multicast route? try 'ip route add 224.0.0.0/4 dev lo')");
  const std::string channel = "EVOLVE_DOCTOR_" + std::to_string(getpid());
  int got = 0;
  struct Counter {
    int* got;
    void On(const lcm::ReceiveBuffer*, const std::string&) { ++*got; }
  } counter{&got};
  lcm.subscribe(channel, &Counter::On, &counter);
  std::vector<uint8_t> payload(1000, 7);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 20 && got < 20; ++i) {
    lcm.publish(channel, payload.data(), payload.size());
    lcm.handleTimeout(50);
  }
  while (got < 20 && std::chrono::steady_clock::now() - start < std::chrono::seconds(1)) lcm.handleTimeout(50);
  const std::string where = "'" + (url.empty() ? std::string("LCM's default URL") : url) + "'";
  if (got == 0) r->Line("FAIL", "LCM / multicast", "20 messages sent on " + where + ", none came back: no multicast route to this host ('ip route add 224.0.0.0/4 dev lo' for one host; check the switch's IGMP for many)");
  else if (got < 20) r->Line("WARN", "LCM / multicast", std::to_string(got) + " of 20 messages came back on " + where);
  else r->Line("PASS", "LCM / multicast", "20 of 20 messages came back on " + where);
  if (UrlLeavesHost(url)) r->Line("PASS", "LCM scope", "ttl > 0: the run reaches other hosts (a key is required)");
  else r->Line("PASS", "LCM scope", "ttl 0: this host only");
}

void CheckKey(const std::string& url, Report* r) {
  const char* path = std::getenv("EVOLVE_AUTH_KEY_FILE");
  if (!path || !*path) {
    if (UrlLeavesHost(url)) r->Line("FAIL", "auth key", "EVOLVE_AUTH_KEY_FILE is not set and the URL leaves the host: processes will refuse to start (evolve keys --out RUN_DIR makes one)");
    else r->Line("WARN", "auth key", "EVOLVE_AUTH_KEY_FILE is not set (fine on loopback; evolve ttt makes a key per run)");
    return;
  }
  const std::string why = MessageAuth::CheckKeyFile(path);
  if (!why.empty()) r->Line("FAIL", "auth key", why);
  else r->Line("PASS", "auth key", std::string(path) + " (mode 0600, at least 32 bytes)");
}

void CheckDisk(const std::string& dir, Report* r) {
  struct statvfs s{};
  if (statvfs(dir.c_str(), &s) != 0) return r->Line("FAIL", "free disk", "cannot stat " + dir + " (does it exist?)");
  const double gb = static_cast<double>(s.f_bavail) * s.f_frsize / 1e9;
  char text[160];
  std::snprintf(text, sizeof text, "%.1f GB free in %s", gb, dir.c_str());
  // A run keeps a 7.6 MB checkpoint, logs and about 4 KB per rollout; 1 GB holds many.
  r->Line(gb < 1.0 ? "FAIL" : gb < 5.0 ? "WARN" : "PASS", "free disk", gb < 1.0 ? std::string(text) + ": free some space" : text);
}

void CheckCpu(Report* r) {
  std::string features;
#define EVOLVE_CPU_FEATURE(name) features += std::string(features.empty() ? "" : " ") + name;
  EVOLVE_CPU_FEATURES
#undef EVOLVE_CPU_FEATURE
  // The start-up check has already passed, or this line would not print.
  r->Line("PASS", "CPU features", std::string("built for ") + EVOLVE_ARCH_NAME + " (" + (features.empty() ? "baseline" : features) + "), all present");
}

}  // namespace

int Doctor(int argc, char** argv) {
  FlagParser flags("evolve doctor",
                   "Check this host for a run: EGL, UDP buffers, multicast, the auth key, free disk, CPU features.");
  flags.Add("lcm-url", "", "LCM URL the run will use (default: $LCM_DEFAULT_URL, else LCM's default)");
  flags.Add("out", ".", "run directory whose disk is checked");
  if (!flags.Parse(argc, argv)) return 0;
  const std::string url = ResolveLcmUrl(flags.Get("lcm-url"));
  Report r;
  CheckCpu(&r);
  CheckEgl(&r);
  CheckBuffers(url, &r);
  CheckMulticast(url, &r);
  CheckKey(url, &r);
  CheckDisk(flags.Get("out"), &r);
  std::printf("%s: %d failed, %d warnings\n", r.failed ? "not ready" : "ready", r.failed, r.warned);
  return r.failed ? 1 : 0;
}

}  // namespace evolve::cli
