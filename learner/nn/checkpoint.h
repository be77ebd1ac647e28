#pragma once
/// @file
/// Checkpoint files (DESIGN.md section 6): a header — magic "EVOLVECK", format version,
/// architecture text, parameter count, FNV-1a 64 checksum of the payload — then the
/// parameters (float32, little-endian) and optional extra sections (optimizer state).
/// Writes go to "<path>.partial.<pid>.<n>" and are renamed into place, so a crash never leaves a
/// truncated file under the real name. Loading checks all of it and reports what is wrong.

#include <string>
#include <vector>

#include "learner/nn/tensor.h"

namespace evolve::nn {

struct Checkpoint {
  std::string architecture;   ///< e.g. "policy/v1 image=64 hidden=128 ..."
  Vec params;
  std::vector<Vec> extra;     ///< further float sections (optimizer state, ...)
  std::string metadata;       ///< free text (JSON)
};

/// Returns false and sets `*error` when the file cannot be written.
bool SaveCheckpoint(const std::string& path, const Checkpoint& ckpt, std::string* error);

/// Loads `path`. When `expected_architecture` is not empty it must match. Returns false and
/// sets `*error` (truncated, bad magic, wrong checksum, architecture mismatch, ...).
bool LoadCheckpoint(const std::string& path, const std::string& expected_architecture, Checkpoint* ckpt,
                    std::string* error);

/// The integer `key=N` field of an architecture text whose first word must be `kind`
/// ("evolve.vla_policy/v1"); throws std::invalid_argument naming what is missing.
int ArchitectureField(const std::string& architecture, const std::string& kind, const std::string& key);

/// FNV-1a 64 of a byte range.
uint64_t Fnv1a64(const void* data, size_t size, uint64_t seed = 1469598103934665603ull);

/// The file name under which a TTT run keeps its policy after `iterations` iterations
/// (TttConfig::checkpoint_every): "policy_iter_0016.ckpt" for 16.
std::string IterationCheckpointName(int iterations);

}  // namespace evolve::nn
