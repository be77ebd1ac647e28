#pragma once
/// @file
/// The bytes of a weight broadcast: magic "EVW1", the architecture text (so an actor
/// builds the matching network with no file of its own), then the flat float32
/// parameters. The learner announces each version with the FNV-1a 64 checksum of these
/// bytes; an actor adopts a version only when its bytes are whole and match. Pure
/// functions; thread-safe.

#include <cstdint>
#include <string>
#include <vector>

#include "learner/nn/tensor.h"

namespace evolve {

std::vector<uint8_t> EncodeWeights(const std::string& architecture, const nn::Vec& params);

/// Returns false with `*error` for a bad magic, a truncated buffer or a size that is not a
/// whole number of floats.
bool DecodeWeights(const std::vector<uint8_t>& bytes, std::string* architecture, nn::Vec* params, std::string* error);

}  // namespace evolve
