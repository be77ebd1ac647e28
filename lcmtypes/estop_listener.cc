#include "lcmtypes/estop_listener.h"

#include <cstdio>

#include "lcmtypes/lcm_names.h"
#include "lcmtypes/retransmit_queue.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve {

EstopListener::EstopListener(lcm::LCM* lcm, std::string run_id, std::string sender, long* malformed, long* foreign)
    : lcm_(lcm),
      run_id_(std::move(run_id)),
      sender_(std::move(sender)),
      ack_channel_(RunChannel(run_id_, "ESTOP_ACK")) {
  // A stop needs the run key only; a resume also the operator's signature (where the role
  // keys are known), else it is dropped and counted (dropped_forged_role).
  subscription_ = std::make_shared<TypedSubscription<estop_t>>(
      lcm_, RunChannel(run_id_, "ESTOP"), [this](const estop_t& m) { On(m); }, malformed, RunScope{run_id_, foreign},
      "operator", [](const estop_t& m) { return !m.stop; });
}

EstopListener::~EstopListener() = default;

void EstopListener::On(const estop_t& m) {
  if (m.utime > newest_utime_) {
    newest_utime_ = m.utime;
    if (m.stop != stopped_) {
      stopped_ = m.stop;
      ++changes_;
      std::fprintf(stderr, "%s: %s by %s%s%s\n", sender_.c_str(), m.stop ? "EMERGENCY STOP" : "resumed", m.sender.c_str(),
                   m.reason.empty() ? "" : ": ", m.reason.c_str());
    }
  }
  // Every copy is acknowledged (the first acknowledgement may be lost); a stop's only once
  // this process has halted.
  if (hold_ && m.stop && stopped_) {
    held_.emplace_back(m.sender, m.seq);
    return;
  }
  Ack(m.sender, m.seq);
}

void EstopListener::HoldAcks(bool hold) {
  hold_ = hold;
  if (hold) return;
  for (const auto& [target, seq] : held_) Ack(target, seq);
  held_.clear();
}

void EstopListener::Ack(const std::string& target, int64_t seq) {
  PublishAck(lcm_, ack_channel_, run_id_, sender_, target, seq);  // utime: now, the halt
}

}  // namespace evolve
