#pragma once
/// @file
/// SHA-256 (FIPS 180-4) and HMAC-SHA256 (RFC 2104), written here because the project takes
/// nothing outside Debian's packages it already uses. Pure functions; thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace evolve {

using Digest256 = std::array<uint8_t, 32>;

Digest256 Sha256(const uint8_t* data, size_t n);
Digest256 HmacSha256(const std::string& key, const uint8_t* data, size_t n);
/// Compares without an early exit, so timing does not tell how much of a MAC was right.
bool ConstantTimeEqual(const uint8_t* a, const uint8_t* b, size_t n);

}  // namespace evolve
