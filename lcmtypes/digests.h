#pragma once
/// @file
/// The digests and MACs of a run's messages, through libsodium (Debian's libsodium-dev):
/// SHA-256, HMAC-SHA256 (RFC 2104), BLAKE2b-256 (RFC 7693), unkeyed and keyed (the MAC of
/// message_auth.h: BLAKE2b in its keyed mode is a MAC, and libsodium's runs at about 1.6x
/// the rate of its HMAC-SHA256 here), and a constant-time compare. Pure functions;
/// thread-safe (libsodium is initialised on first use, once).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace evolve {

using Digest256 = std::array<uint8_t, 32>;

Digest256 Sha256(const uint8_t* data, size_t n);
Digest256 HmacSha256(const std::string& key, const uint8_t* data, size_t n);
/// HMAC-SHA256 of the concatenation of two byte ranges (the message, then its trailer).
Digest256 HmacSha256(const std::string& key, const uint8_t* a, size_t na, const uint8_t* b, size_t nb);
/// BLAKE2b with a 32-byte output, no key, of `n` bytes.
Digest256 Blake2b256(const uint8_t* data, size_t n);
/// BLAKE2b with a 32-byte output keyed with the 32-byte `key`, of the concatenation of two
/// byte ranges (the message, then its trailer).
Digest256 KeyedBlake2b256(const Digest256& key, const uint8_t* a, size_t na, const uint8_t* b, size_t nb);
/// Compares without an early exit, so timing does not tell how much of a MAC was right.
bool ConstantTimeEqual(const uint8_t* a, const uint8_t* b, size_t n);
/// `n` bytes from the operating system's random source.
void RandomBytes(uint8_t* out, size_t n);
/// Makes sure libsodium is initialised; throws std::runtime_error when it cannot be.
void InitSodium();

}  // namespace evolve
