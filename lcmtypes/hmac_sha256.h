#pragma once
/// @file
/// SHA-256 and HMAC-SHA256 (RFC 2104) through libsodium (Debian's libsodium-dev), and a
/// constant-time compare. Pure functions; thread-safe (libsodium is initialised on first
/// use, once).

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
/// Compares without an early exit, so timing does not tell how much of a MAC was right.
bool ConstantTimeEqual(const uint8_t* a, const uint8_t* b, size_t n);
/// `n` bytes from the operating system's random source.
void RandomBytes(uint8_t* out, size_t n);
/// Makes sure libsodium is initialised; throws std::runtime_error when it cannot be.
void InitSodium();

}  // namespace evolve
