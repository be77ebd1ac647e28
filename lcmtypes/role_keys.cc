#include "lcmtypes/role_keys.h"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "lcmtypes/digests.h"
#include "lcmtypes/message_auth.h"

namespace evolve {
namespace {

std::string Hex(const uint8_t* p, size_t n) {
  std::string s(2 * n, '0');
  sodium_bin2hex(s.data(), s.size() + 1, p, n);
  return s;
}

bool FromHexFile(const std::string& path, size_t bytes, std::vector<uint8_t>* out, std::string* error) {
  std::ifstream f(path);
  std::string text;
  if (!f || !(f >> text)) {
    *error = path + ": cannot read it";
    return false;
  }
  out->assign(bytes, 0);
  size_t n = 0;
  if (text.size() != 2 * bytes ||
      sodium_hex2bin(out->data(), bytes, text.data(), text.size(), nullptr, &n, nullptr) != 0 || n != bytes) {
    *error = path + ": expected " + std::to_string(2 * bytes) + " hex digits, got " + std::to_string(text.size()) + " characters";
    return false;
  }
  return true;
}

}  // namespace

std::string WriteNewFile(const std::string& path, const std::string& text, unsigned mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) return "cannot create " + path + ": " + std::strerror(errno);
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) {
    ::unlink(path.c_str());
    return "cannot write " + path + ": " + std::strerror(errno);
  }
  return "";
}

std::string WriteRoleKeyPair(const std::string& dir, const std::string& role) {
  const std::string secret = dir + "/" + role + ".sign.key", pub = dir + "/" + role + ".sign.pub";
  if (access(secret.c_str(), F_OK) == 0 && access(pub.c_str(), F_OK) == 0) return "";
  InitSodium();
  unsigned char pk[crypto_sign_PUBLICKEYBYTES], sk[crypto_sign_SECRETKEYBYTES];
  crypto_sign_keypair(pk, sk);
  std::string why = WriteNewFile(secret, Hex(sk, sizeof(sk)) + "\n", 0600);
  sodium_memzero(sk, sizeof(sk));
  if (why.empty()) why = WriteNewFile(pub, Hex(pk, sizeof(pk)) + "\n", 0644);
  return why;
}

bool LoadSigningKey(const std::string& path, std::string* secret, std::string* error) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    *error = path + ": cannot read it (" + std::strerror(errno) + ")";
    return false;
  }
  if (st.st_mode & 077) {
    *error = path + ": readable by group or others; a signing key must be mode 0600";
    return false;
  }
  std::vector<uint8_t> bytes;
  if (!FromHexFile(path, crypto_sign_SECRETKEYBYTES, &bytes, error)) return false;
  secret->assign(bytes.begin(), bytes.end());
  sodium_memzero(bytes.data(), bytes.size());
  return true;
}

bool LoadRolePublicKey(const std::string& path, std::array<uint8_t, 32>* key, std::string* error) {
  std::vector<uint8_t> bytes;
  if (!FromHexFile(path, crypto_sign_PUBLICKEYBYTES, &bytes, error)) return false;
  std::copy(bytes.begin(), bytes.end(), key->begin());
  return true;
}

const uint8_t* TrustedRoleKey(const std::string& role) {
  static std::mutex mu;
  static std::map<std::string, std::array<uint8_t, 32>> cache;
  const char* dir = std::getenv("EVOLVE_ROLE_KEYS_DIR");
  if (!dir || !*dir) return nullptr;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(role);
  if (it == cache.end()) {
    std::array<uint8_t, 32> key;
    std::string error;
    if (!LoadRolePublicKey(std::string(dir) + "/" + role + ".sign.pub", &key, &error))
      throw std::runtime_error("EVOLVE_ROLE_KEYS_DIR: " + error);
    it = cache.emplace(role, key).first;
  }
  return it->second.data();
}

std::string MakeRunKeys(const std::string& run_dir, bool with_run_key) {
  const std::string key = run_dir + "/run.key";
  std::string why;
  if (with_run_key)
    why = access(key.c_str(), F_OK) == 0 ? MessageAuth::CheckKeyFile(key) : MessageAuth::WriteNewKey(key);
  if (!why.empty()) return why;
  const std::string keys = run_dir + "/keys";
  if (::mkdir(keys.c_str(), 0755) != 0 && errno != EEXIST) return "cannot create " + keys + ": " + std::strerror(errno);
  for (const char* role : kSignedRoles)
    if (!(why = WriteRoleKeyPair(keys, role)).empty()) return why;
  return "";
}

}  // namespace evolve
