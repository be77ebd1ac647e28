#pragma once
/// @file
/// Message authentication and freshness for a run (DESIGN.md section 3). With a run key,
/// every LCM message a process publishes carries a 52-byte trailer after its LCM encoding:
///
///   incarnation (8) | counter (8) | MAC(body || incarnation || counter) (32) | "EVA2" (4)
///
/// A process that holds a role's signing key (the learner's, the coordinator's: role_keys.h)
/// also signs body || incarnation || counter with Ed25519, a 116-byte trailer:
///
///   incarnation (8) | counter (8) | signature (64) | MAC(body || the 80 bytes before) (32) | "EVS2" (4)
///
/// so a process that holds only the run key cannot pose as the learner or the coordinator.
/// The MAC is keyed BLAKE2b-256 (RFC 7693) under a 32-byte key derived from the run key as
/// its unkeyed BLAKE2b-256, so a run key of any length works. Until trailer version 2 it was
/// HMAC-SHA256 ("EVA1", "EVS1"); libsodium's BLAKE2b is about 1.6x as fast here (`evolve bench
/// auth`), and libsodium was a tenth of a TTT run's CPU (`perf` of `evolve bench ttt`). A
/// version-1 datagram is not opened.
///
/// The incarnation is drawn when the process starts (its start time in milliseconds in the
/// high 48 bits, 16 random bits below), so a restarted process is a new incarnation and
/// never mistaken for a replay; the counter grows with every message the process publishes.
/// A receiver checks the MAC over the received bytes before it decodes anything (a forged
/// or garbage datagram costs one MAC), then drops a message whose (incarnation, counter) it
/// has seen or passed (ReplayGuard), and one from an incarnation older than the newest it
/// has seen from that sender. LCM decoders ignore bytes after a message, so lcm-spy and
/// lcm-logger read signed traffic as they read any other.
///
/// The key comes from the file named by $EVOLVE_AUTH_KEY_FILE (at least 32 bytes, readable
/// by its owner only) or from $EVOLVE_AUTH_KEY, never from the command line (where `ps`
/// shows it). `evolve ttt` and the Slurm script make a fresh random key for every run.
/// Cryptography from libsodium.
///
/// One process-wide instance, read from the environment on first use; thread-safe.

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "lcmtypes/digests.h"

namespace evolve {

/// Bytes of the trailer an authenticated message carries, and one also signed by its role.
inline constexpr size_t kAuthTrailerBytes = 8 + 8 + 32 + 4;
inline constexpr size_t kSignedTrailerBytes = 8 + 8 + 64 + 32 + 4;
inline constexpr size_t kSignatureBytes = 64;
/// Bytes a run key needs at least.
inline constexpr size_t kMinKeyBytes = 32;

class MessageAuth {
 public:
  /// The process's instance (from the environment). Throws std::runtime_error naming the
  /// file and the reason when $EVOLVE_AUTH_KEY_FILE cannot be read, is empty, is shorter
  /// than 32 bytes or is readable by group or others.
  static const MessageAuth& Get();
  /// An instance with `key` ("" : authentication off), for tests and tools. `incarnation`
  /// 0 draws one.
  explicit MessageAuth(std::string key, uint64_t incarnation = 0, std::string signing_key = "");

  bool enabled() const { return !key_.empty(); }
  uint64_t incarnation() const { return incarnation_; }

  /// Appends the trailer to `bytes` (an encoded message) with the next counter (no-op when
  /// off).
  void Seal(std::vector<uint8_t>* bytes) const;
  /// What Open found in a datagram.
  struct Opened {
    size_t body = 0;                    ///< bytes of the LCM message before the trailer
    uint64_t incarnation = 0, counter = 0;
    const uint8_t* signature = nullptr;  ///< the role's Ed25519 signature, when signed
  };
  /// Checks a received datagram: the MAC over the received bytes, before anything is
  /// decoded. When off, accepts anything and strips a trailer if one is there (an observer
  /// without the key can still decode a signed run).
  bool Open(const uint8_t* data, size_t size, Opened* out) const;
  /// Verifies the role signature `opened` carries (over data[0, body + 16)) against a
  /// 32-byte Ed25519 public key.
  static bool VerifyRole(const uint8_t* data, const Opened& opened, const uint8_t* public_key);
  /// The secret Ed25519 key (64 bytes) this process signs with, "" when none.
  void SetSigningKey(std::string secret_key) { signing_key_ = std::move(secret_key); }
  bool signs() const { return !signing_key_.empty(); }

  /// Encodes `msg`, seals it and publishes it.
  template <typename T>
  void Publish(lcm::LCM* lcm, const std::string& channel, const T& msg) const {
    std::vector<uint8_t> bytes(msg.getEncodedSize());
    msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    Seal(&bytes);
    lcm->publish(channel, bytes.data(), static_cast<unsigned int>(bytes.size()));
  }

  /// Messages dropped in this process for a missing or wrong MAC, as replays, and for a
  /// missing or wrong role signature.
  static long rejected() { return rejected_.load(); }
  static void CountRejected() { ++rejected_; }
  static long replays() { return replays_.load(); }
  static void CountReplay() { ++replays_; }
  static long forged_role() { return forged_role_.load(); }
  static void CountForgedRole() { ++forged_role_; }

  /// The MAC of the concatenation of two byte ranges under this instance's key (what Seal
  /// appends and Open checks), for tests and tools.
  Digest256 Mac(const uint8_t* a, size_t na, const uint8_t* b, size_t nb) const;

  /// Checks a key file: readable, at least 32 bytes, no group or other permissions.
  /// Returns "" or the reason, naming the path.
  static std::string CheckKeyFile(const std::string& path);
  /// Writes a fresh random key (32 random bytes as 64 hex digits) to a new file `path`
  /// with mode 0600. Returns "" or the reason.
  static std::string WriteNewKey(const std::string& path);

 private:
  std::string key_;
  Digest256 mac_key_{};  // BLAKE2b-256 of key_
  std::string signing_key_;
  uint64_t incarnation_;
  mutable std::atomic<uint64_t> counter_{0};
  static std::atomic<long> rejected_, replays_, forged_role_;
};

/// Signs `msg` with the process's key (if any) and publishes it.
template <typename T>
void PublishSigned(lcm::LCM* lcm, const std::string& channel, const T& msg) {
  MessageAuth::Get().Publish(lcm, channel, msg);
}

/// True when LCM traffic on `url` can leave this host: a udpm URL with ttl > 0, or a
/// network provider other than udpm, memq and file.
bool UrlLeavesHost(const std::string& url);

/// The start-up rule of every process of a run: without a key, a URL that can leave the
/// host is refused (std::runtime_error naming the URL, the ttl and what to do) unless
/// `insecure`; on loopback one warning line goes to stderr (not with `insecure`).
void RequireKeyOrInsecure(const std::string& url, bool insecure, const std::string& program);

}  // namespace evolve
