#pragma once
/// @file
/// TypedSubscription: an LCM subscription that decodes the message itself, so that a
/// datagram that does not decode (garbage, a wrong fingerprint, a wrong length) is counted
/// instead of only printed by lcm-cpp, and never reaches the handler; with a run key
/// (message_auth.h) a message without a valid MAC is dropped and counted too. Handlers run on the
/// thread that calls lcm.handle(); the subscription must outlive it and is unsubscribed on
/// destruction.

#include <lcm/lcm-cpp.hpp>

#include <exception>

#include "lcmtypes/message_auth.h"
#include <functional>
#include <string>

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

template <typename T>
class TypedSubscription {
 public:
  using Handler = std::function<void(const T&)>;
  /// `malformed` (may be null) counts the messages that failed to decode; it must outlive
  /// the subscription.
  TypedSubscription(lcm::LCM* lcm, const std::string& channel, Handler handler, long* malformed)
      : lcm_(lcm), handler_(std::move(handler)), malformed_(malformed) {
    sub_ = lcm_->subscribe(channel, &TypedSubscription::On, this);
  }
  ~TypedSubscription() { lcm_->unsubscribe(sub_); }
  TypedSubscription(const TypedSubscription&) = delete;
  TypedSubscription& operator=(const TypedSubscription&) = delete;

 private:
  void On(const lcm::ReceiveBuffer* rb, const std::string&) {
    T msg;
    if (!SafeDecode(rb->data, rb->data_size, &msg)) {
      if (malformed_) ++*malformed_;
      return;
    }
    if constexpr (requires { msg.mac; }) {
      if (!MessageAuth::Get().Verify(msg)) {  // a run with a key: unsigned or forged
        MessageAuth::CountRejected();
        return;
      }
    }
    handler_(msg);
  }
  lcm::LCM* lcm_;
  Handler handler_;
  long* malformed_;
  lcm::Subscription* sub_ = nullptr;
};

}  // namespace evolve
