#include "lcmtypes/digests.h"

#include <sodium.h>

#include <stdexcept>

namespace evolve {

void InitSodium() {
  static const int status = sodium_init();  // thread-safe: a function-local static
  if (status < 0) throw std::runtime_error("libsodium could not be initialised");
}

Digest256 Sha256(const uint8_t* data, size_t n) {
  InitSodium();
  Digest256 d;
  crypto_hash_sha256(d.data(), data, n);
  return d;
}

Digest256 HmacSha256(const std::string& key, const uint8_t* a, size_t na, const uint8_t* b, size_t nb) {
  InitSodium();
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, reinterpret_cast<const unsigned char*>(key.data()), key.size());
  crypto_auth_hmacsha256_update(&st, a, na);
  if (nb > 0) crypto_auth_hmacsha256_update(&st, b, nb);
  Digest256 d;
  crypto_auth_hmacsha256_final(&st, d.data());
  sodium_memzero(&st, sizeof(st));
  return d;
}

Digest256 HmacSha256(const std::string& key, const uint8_t* data, size_t n) {
  return HmacSha256(key, data, n, nullptr, 0);
}

Digest256 Blake2b256(const uint8_t* data, size_t n) {
  InitSodium();
  Digest256 d;
  crypto_generichash(d.data(), d.size(), data, n, nullptr, 0);
  return d;
}

Digest256 KeyedBlake2b256(const Digest256& key, const uint8_t* a, size_t na, const uint8_t* b, size_t nb) {
  InitSodium();
  crypto_generichash_state st;
  crypto_generichash_init(&st, key.data(), key.size(), 32);
  crypto_generichash_update(&st, a, na);
  if (nb > 0) crypto_generichash_update(&st, b, nb);
  Digest256 d;
  crypto_generichash_final(&st, d.data(), d.size());
  sodium_memzero(&st, sizeof(st));
  return d;
}

bool ConstantTimeEqual(const uint8_t* a, const uint8_t* b, size_t n) {
  InitSodium();
  return sodium_memcmp(a, b, n) == 0;
}

void RandomBytes(uint8_t* out, size_t n) {
  InitSodium();
  randombytes_buf(out, n);
}

}  // namespace evolve
