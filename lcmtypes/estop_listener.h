#pragma once
/// @file
/// EstopListener: one process's side of the emergency stop (issue 18 §3, DESIGN.md
/// section 3). It follows EVOLVE_<RUN>_ESTOP and keeps the newest command by its utime
/// (a stop, or the resume after it), logs each change with the operator's reason, and
/// acknowledges every copy it receives on EVOLVE_<RUN>_ESTOP_ACK. An actor holds the
/// acknowledgements of a stop while a rollout is still moving (HoldAcks) and releases them
/// once it has halted, so that an acknowledgement means "halted", and its utime says when.
/// Any holder of the run key may stop the run (the safe direction); only a resume signed
/// with the operator's key (keys/operator.sign.key, which `evolve stop --run-dir` uses) is
/// obeyed where the role keys are known, so a process that holds only the run key (a
/// compromised actor) cannot restart a stopped run.
///
/// Handlers run on the thread that handles `lcm`; not thread-safe. The lcm::LCM must
/// outlive the listener.

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "evolve/estop_t.hpp"

namespace evolve {

class EstopListener {
 public:
  /// `malformed` and `foreign` (may be null) count undecodable datagrams and other runs'
  /// commands; they must outlive the listener.
  EstopListener(lcm::LCM* lcm, std::string run_id, std::string sender, long* malformed = nullptr,
                long* foreign = nullptr);
  ~EstopListener();

  /// True while the newest command heard is a stop.
  bool stopped() const { return stopped_; }
  /// While held, the acknowledgements of stop commands wait; releasing sends them with
  /// the current time (the moment this process had halted). Resumes are acknowledged at once.
  void HoldAcks(bool hold);
  /// Commands that changed the state (stops and resumes obeyed).
  long changes() const { return changes_; }

 private:
  void On(const estop_t& m);
  void Ack(const std::string& target, int64_t seq);

  lcm::LCM* lcm_;
  std::string run_id_, sender_, ack_channel_;
  std::shared_ptr<void> subscription_;
  bool stopped_ = false, hold_ = false;
  int64_t newest_utime_ = 0;
  long changes_ = 0;
  std::vector<std::pair<std::string, int64_t>> held_;  // (commander, seq)
};

}  // namespace evolve
