#pragma once
/// @file
/// AtomicWriteFile: replaces a file so that a crash or a full disk never leaves it half
/// written. The bytes go to `path.partial.<pid>.<n>`, a name no other writer uses; every
/// write is checked, the file is fsync'ed, renamed over `path`, and the folder is fsync'ed
/// so the rename itself survives a power loss. On any failure the partial file is removed and the previous `path` is left as it
/// was, still loadable. Checkpoints are the system's main persistent files, so the network
/// library owns this writer; the learner's and the coordinator's state files and the
/// process summaries use it too. Thread- and process-safe, also for one path: concurrent
/// writers of the same path each rename a complete file, and the last rename wins.

#include <string>

namespace evolve::nn {

/// Writes `bytes` to `path` atomically and durably. Returns false with `*error` naming the
/// file, the step that failed and the system's reason (e.g. "No space left on device").
bool AtomicWriteFile(const std::string& path, const std::string& bytes, std::string* error);

}  // namespace evolve::nn
