#pragma once
/// @file
/// The one-file summary a process of a run leaves when it stops:
/// <run dir>/processes/<sender>.json with its role, pid, exit reason, weight version and
/// checksum, and its counters. Tests and `evolve ttt` read these. Written atomically.

#include <cstdint>
#include <map>
#include <string>

namespace evolve {

/// Returns false (and prints why) when the file cannot be written; `dir` "" writes nothing.
bool WriteProcessSummary(const std::string& dir, const std::string& sender, const std::string& role, bool finished,
                         int64_t weight_version, int64_t weight_checksum, const std::map<std::string, double>& counters);

}  // namespace evolve
