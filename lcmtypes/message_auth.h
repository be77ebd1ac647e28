#pragma once
/// @file
/// Message authentication with a shared secret (HMAC-SHA256). When a run is given a key,
/// every process signs what it publishes and drops what does not carry a valid MAC, so a
/// process that lacks the key cannot inject weights, jobs, rewards (critic replies),
/// heartbeats or acknowledgements. The key comes from the file named by
/// $EVOLVE_AUTH_KEY_FILE or from $EVOLVE_AUTH_KEY, never from the command line (where `ps`
/// shows it). The MAC covers the whole message encoded with an empty `mac` field.
///
/// One process-wide instance, read from the environment on first use; thread-safe to read.

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <string>
#include <vector>

#include "lcmtypes/hmac_sha256.h"

namespace evolve {

class MessageAuth {
 public:
  /// The process's instance (from the environment). Throws std::runtime_error when
  /// $EVOLVE_AUTH_KEY_FILE names a file that cannot be read or is empty.
  static const MessageAuth& Get();
  /// An instance with `key` ("" : authentication off), for tests.
  explicit MessageAuth(std::string key) : key_(std::move(key)) {}

  bool enabled() const { return !key_.empty(); }

  /// Sets msg->mac to the MAC of msg (no-op when off). T is an lcmtype with mac fields.
  template <typename T>
  void Sign(T* msg) const {
    msg->mac_size = 0;
    msg->mac.clear();
    if (!enabled()) return;
    const Digest256 d = Mac(*msg);
    msg->mac.assign(d.begin(), d.end());
    msg->mac_size = 32;
  }
  /// True when off, or when msg carries the right MAC.
  template <typename T>
  bool Verify(const T& msg) const {
    if (!enabled()) return true;
    if (msg.mac_size != 32 || msg.mac.size() != 32) return false;
    T copy = msg;
    copy.mac_size = 0;
    copy.mac.clear();
    const Digest256 d = Mac(copy);
    return ConstantTimeEqual(d.data(), msg.mac.data(), 32);
  }

  /// Messages dropped for a missing or wrong MAC in this process.
  static long rejected() { return rejected_.load(); }
  static void CountRejected() { ++rejected_; }

 private:
  template <typename T>
  Digest256 Mac(const T& unsigned_msg) const {
    std::vector<uint8_t> bytes(unsigned_msg.getEncodedSize());
    unsigned_msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    return HmacSha256(key_, bytes.data(), bytes.size());
  }
  std::string key_;
  static std::atomic<long> rejected_;
};

/// Signs a copy of `msg` with the process's key (if any) and publishes it.
template <typename T>
void PublishSigned(lcm::LCM* lcm, const std::string& channel, T msg) {
  MessageAuth::Get().Sign(&msg);
  lcm->publish(channel, &msg);
}

}  // namespace evolve
