#include "lcmtypes/message_auth.h"

#include "lcmtypes/role_keys.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sodium.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace evolve {
namespace {

constexpr char kMagic[4] = {'E', 'V', 'A', '2'};
constexpr char kSignedMagic[4] = {'E', 'V', 'S', '2'};

void PutU64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint64_t GetU64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

uint64_t NewIncarnation() {
  const uint64_t ms = static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  uint8_t r[2];
  RandomBytes(r, 2);
  return (ms << 16) | (static_cast<uint64_t>(r[0]) << 8) | r[1];
}

// Opens `path` once, checks what was opened (a regular file, mode without group or other
// bits, at least kMinKeyBytes) and reads the key from the same descriptor, so the file
// checked is the file read. Returns "" and `*key`, or the reason, naming the path.
std::string ReadCheckedKey(const std::string& path, std::string* key) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return path + ": cannot read it (" + std::strerror(errno) + ")";
  struct Closer {
    int fd;
    ~Closer() { close(fd); }
  } closer{fd};
  struct stat st {};
  if (fstat(fd, &st) != 0) return path + ": cannot read it (" + std::strerror(errno) + ")";
  if (!S_ISREG(st.st_mode)) return path + ": not a regular file";
  if (st.st_mode & 077) {
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return path + ": readable by group or others (mode " + mode + "); a run key must be mode 0600 (chmod 600 " +
           path + ")";
  }
  key->clear();
  char buf[4096];
  for (;;) {
    const ssize_t n = read(fd, buf, sizeof(buf));
    if (n < 0) return path + ": cannot read it (" + std::strerror(errno) + ")";
    if (n == 0) break;
    key->append(buf, static_cast<size_t>(n));
    if (key->size() > (1 << 20)) return path + ": larger than 1 MiB; not a run key";
  }
  while (!key->empty() && (key->back() == '\n' || key->back() == '\r')) key->pop_back();
  if (key->size() < kMinKeyBytes)
    return path + ": holds " + std::to_string(key->size()) + " bytes; a run key needs at least " +
           std::to_string(kMinKeyBytes);
  return "";
}

std::string ReadKeyFile(const std::string& path) {
  std::string key;
  const std::string why = ReadCheckedKey(path, &key);
  if (!why.empty()) throw std::runtime_error("EVOLVE_AUTH_KEY_FILE: " + why);
  return key;
}

}  // namespace

std::atomic<long> MessageAuth::rejected_{0};
std::atomic<long> MessageAuth::replays_{0};
std::atomic<long> MessageAuth::forged_role_{0};

MessageAuth::MessageAuth(std::string key, uint64_t incarnation, std::string signing_key)
    : key_(std::move(key)),
      signing_key_(std::move(signing_key)),
      incarnation_(incarnation ? incarnation : NewIncarnation()) {
  if (!key_.empty()) mac_key_ = Blake2b256(reinterpret_cast<const uint8_t*>(key_.data()), key_.size());
}

Digest256 MessageAuth::Mac(const uint8_t* a, size_t na, const uint8_t* b, size_t nb) const {
  return KeyedBlake2b256(mac_key_, a, na, b, nb);
}

const MessageAuth& MessageAuth::Get() {
  static const MessageAuth auth = [] {
    std::string key;
    if (const char* file = std::getenv("EVOLVE_AUTH_KEY_FILE"); file && *file) {
      key = ReadKeyFile(file);
    } else if (const char* k = std::getenv("EVOLVE_AUTH_KEY"); k && *k) {
      if (std::strlen(k) < kMinKeyBytes)
        throw std::runtime_error("EVOLVE_AUTH_KEY holds " + std::to_string(std::strlen(k)) +
                                 " bytes; a run key needs at least " + std::to_string(kMinKeyBytes));
      key = k;
    }
    std::string secret;
    if (const char* file = std::getenv("EVOLVE_SIGN_KEY_FILE"); file && *file) {
      std::string error;
      if (!LoadSigningKey(file, &secret, &error)) throw std::runtime_error("EVOLVE_SIGN_KEY_FILE: " + error);
    }
    return MessageAuth(key, 0, secret);
  }();
  return auth;
}

std::string MessageAuth::CheckKeyFile(const std::string& path) {
  std::string key;
  return ReadCheckedKey(path, &key);
}

std::string MessageAuth::WriteNewKey(const std::string& path) {
  uint8_t raw[32];
  RandomBytes(raw, sizeof(raw));
  char hex[65];
  for (int i = 0; i < 32; ++i) std::snprintf(hex + 2 * i, 3, "%02x", raw[i]);
  return WriteNewFile(path, std::string(hex, 64) + "\n", 0600);
}

void MessageAuth::Seal(std::vector<uint8_t>* bytes) const {
  if (!enabled()) return;
  const size_t body = bytes->size();
  const bool sign = signs();
  bytes->resize(body + (sign ? kSignedTrailerBytes : kAuthTrailerBytes));
  uint8_t* t = bytes->data() + body;
  PutU64(t, incarnation_);
  PutU64(t + 8, ++counter_);
  size_t covered = 16;
  if (sign) {
    crypto_sign_detached(t + 16, nullptr, bytes->data(), body + 16,
                         reinterpret_cast<const unsigned char*>(signing_key_.data()));
    covered += kSignatureBytes;
  }
  const Digest256 mac = Mac(bytes->data(), body, t, covered);
  std::memcpy(t + covered, mac.data(), 32);
  std::memcpy(t + covered + 32, sign ? kSignedMagic : kMagic, 4);
}

bool MessageAuth::Open(const uint8_t* data, size_t size, Opened* out) const {
  *out = Opened();
  size_t trailer = 0;
  if (size >= 4 && std::memcmp(data + size - 4, kMagic, 4) == 0 && size >= kAuthTrailerBytes) trailer = kAuthTrailerBytes;
  if (size >= 4 && std::memcmp(data + size - 4, kSignedMagic, 4) == 0 && size >= kSignedTrailerBytes)
    trailer = kSignedTrailerBytes;
  if (!enabled()) {
    out->body = size - trailer;
    return true;
  }
  if (trailer == 0) return false;
  const size_t n = size - trailer, covered = trailer - 36;
  const uint8_t* t = data + n;
  const Digest256 mac = Mac(data, n, t, covered);
  if (!ConstantTimeEqual(mac.data(), t + covered, 32)) return false;
  out->body = n;
  out->incarnation = GetU64(t);
  out->counter = GetU64(t + 8);
  out->signature = trailer == kSignedTrailerBytes ? t + 16 : nullptr;
  return true;
}

bool MessageAuth::VerifyRole(const uint8_t* data, const Opened& opened, const uint8_t* public_key) {
  InitSodium();
  return opened.signature &&
         crypto_sign_verify_detached(opened.signature, data, opened.body + 16, public_key) == 0;
}

bool UrlLeavesHost(const std::string& url) {
  const std::string provider = url.substr(0, url.find("://"));
  if (provider == "memq" || provider == "file") return false;
  if (provider != "udpm" && !url.empty()) return true;
  const size_t q = url.find("ttl=");
  if (q == std::string::npos) return false;  // LCM's udpm default is ttl 0
  return std::atoi(url.c_str() + q + 4) > 0;
}

void RequireKeyOrInsecure(const std::string& url, bool insecure, const std::string& program) {
  if (MessageAuth::Get().enabled() || insecure) return;
  if (UrlLeavesHost(url))
    throw std::runtime_error(program + ": LCM URL '" + url +
                             "' can leave this host and no run key is set: set EVOLVE_AUTH_KEY_FILE to the run's key "
                             "(evolve ttt and the Slurm script make one per run), or pass --insecure");
  std::fprintf(stderr, "%s: warning: no run key; messages on this host are not authenticated\n", program.c_str());
}

}  // namespace evolve
