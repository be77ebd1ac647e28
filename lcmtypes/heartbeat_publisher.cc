#include "lcmtypes/heartbeat_publisher.h"

#include <unistd.h>

#include "evolve/heartbeat_t.hpp"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"

namespace evolve {

int64_t NowMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string HostName() {
  char host[256] = "";
  gethostname(host, sizeof(host) - 1);
  return host;
}

std::string ProcessId(const std::string& role) { return role + "-" + HostName() + "-" + std::to_string(getpid()); }

HeartbeatPublisher::HeartbeatPublisher(lcm::LCM* lcm, std::string run_id, std::string role, std::string sender,
                                       double period_s)
    : lcm_(lcm),
      run_id_(std::move(run_id)),
      role_(std::move(role)),
      sender_(std::move(sender)),
      host_(HostName()),
      channel_(RunChannel(run_id_, "HEARTBEAT")),
      period_(period_s) {}

void HeartbeatPublisher::Maybe(const std::string& state, int64_t weight_version, float load,
                               const std::map<std::string, double>& counters, bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_ < period_) return;
  last_ = now;
  heartbeat_t m{};
  m.utime = NowMicros();
  m.run_id = run_id_;
  m.role = role_;
  m.sender = sender_;
  m.host = host_;
  m.pid = getpid();
  m.state = state;
  m.seq = seq_++;
  m.weight_version = weight_version;
  m.load = load;
  m.num_counters = static_cast<int32_t>(counters.size());
  for (const auto& [k, v] : counters) {
    m.counter_names.push_back(k);
    m.counter_values.push_back(v);
  }
  PublishSigned(lcm_, channel_, m);
}

}  // namespace evolve
