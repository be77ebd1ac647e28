#pragma once
/// @file
/// TypedSubscription: an LCM subscription that decodes the message itself, so that a
/// datagram that does not decode (garbage, a wrong fingerprint, a wrong length) is counted
/// instead of only printed by lcm-cpp, and never reaches the handler. With a run key
/// (message_auth.h) the MAC over the received bytes is checked before anything is decoded
/// (dropped_unauthenticated), and a replayed or stale message is dropped after it
/// (dropped_replay, ReplayGuard). Handlers run on the thread that calls lcm.handle(); the
/// subscription must outlive it and is unsubscribed on destruction.

#include <lcm/lcm-cpp.hpp>

#include <exception>

#include <functional>
#include <string>

#include "lcmtypes/message_auth.h"
#include "lcmtypes/replay_guard.h"
#include "lcmtypes/role_keys.h"

namespace evolve {

/// Decodes `size` bytes into `msg`; false for anything that is not exactly one whole
/// message. lcm-gen 1.3.1's C++ decoders throw std::length_error for a string whose length
/// field is zero or negative (found by the fuzzer); an exception escaping an LCM handler
/// would end the process, so it is caught here and counts as malformed.
template <typename T>
bool SafeDecode(const void* data, size_t size, T* msg) {
  try {
    return msg->decode(data, 0, static_cast<int>(size)) == static_cast<int>(size);
  } catch (const std::exception&) {
    return false;
  }
}

/// The run a subscription serves: a message of another run is dropped before its handler
/// and counted in `*foreign` (when not null), the one meaning of dropped_foreign_run.
/// An empty run id accepts every run (an observer such as `evolve monitor --run-id ""`).
struct RunScope {
  std::string run_id;
  long* foreign = nullptr;
};

template <typename T>
class TypedSubscription {
 public:
  using Handler = std::function<void(const T&)>;
  /// `malformed` (may be null) counts the messages that failed to decode; it must outlive
  /// the subscription. `scope` drops other runs' messages (see RunScope). With `signed_by` ("learner", "coordinator") and that role's public
  /// key known ($EVOLVE_ROLE_KEYS_DIR, role_keys.h), a message not signed by the role is
  /// dropped and counted (dropped_forged_role). With `signed_when` as well, only the
  /// messages it returns true for need the role's signature (the others need the run key
  /// alone); such a subscription decodes an unsigned message before it can judge it.
  TypedSubscription(lcm::LCM* lcm, const std::string& channel, Handler handler, long* malformed,
                    RunScope scope = {}, const std::string& signed_by = "",
                    std::function<bool(const T&)> signed_when = nullptr)
      : lcm_(lcm),
        handler_(std::move(handler)),
        malformed_(malformed),
        scope_(std::move(scope)),
        role_key_(signed_by.empty() ? nullptr : TrustedRoleKey(signed_by)),
        signed_when_(std::move(signed_when)) {
    sub_ = lcm_->subscribe(channel, &TypedSubscription::On, this);
  }
  ~TypedSubscription() { lcm_->unsubscribe(sub_); }
  TypedSubscription(const TypedSubscription&) = delete;
  TypedSubscription& operator=(const TypedSubscription&) = delete;

 private:
  void On(const lcm::ReceiveBuffer* rb, const std::string&) {
    const MessageAuth& auth = MessageAuth::Get();
    const auto* data = static_cast<const uint8_t*>(rb->data);
    MessageAuth::Opened opened;
    if (!auth.Open(data, rb->data_size, &opened)) {
      MessageAuth::CountRejected();  // a run with a key: unsigned, forged or garbage
      return;
    }
    const bool unsigned_by_role = role_key_ && auth.enabled() && !MessageAuth::VerifyRole(data, opened, role_key_);
    if (unsigned_by_role && !signed_when_) {
      MessageAuth::CountForgedRole();  // holds the run key, but not the role's signing key
      return;
    }
    T msg;
    if (!SafeDecode(rb->data, opened.body, &msg)) {
      if (malformed_) ++*malformed_;
      return;
    }
    if (unsigned_by_role && signed_when_(msg)) {
      MessageAuth::CountForgedRole();
      return;
    }
    if (!scope_.run_id.empty() && msg.run_id != scope_.run_id) {
      if (scope_.foreign) ++*scope_.foreign;
      return;
    }
    if (auth.enabled()) {
      std::string sender;
      if constexpr (requires { msg.sender; }) sender = msg.sender;
      if (guard_.Check(sender, opened.incarnation, opened.counter) != ReplayGuard::Verdict::kFresh) {
        MessageAuth::CountReplay();
        return;
      }
    }
    handler_(msg);
  }
  lcm::LCM* lcm_;
  Handler handler_;
  long* malformed_;
  RunScope scope_;
  lcm::Subscription* sub_ = nullptr;
  const uint8_t* role_key_;  ///< Ed25519 public key of the role that must sign, or null
  std::function<bool(const T&)> signed_when_;  ///< null: every message needs the signature
  ReplayGuard guard_;
};

}  // namespace evolve
