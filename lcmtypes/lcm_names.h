#pragma once
/// @file
/// How EVOLVE processes find their LCM network and name their channels (DESIGN.md
/// section 3). The URL comes from --lcm-url, else LCM's standard LCM_DEFAULT_URL
/// environment variable, else LCM's own default, so lcm-spy and lcm-logger started beside
/// a run see it with no extra flags. Channels are upper-case nouns scoped by run,
/// "EVOLVE_<RUN>_<NOUN>", at most 63 characters, so two runs on one network never see
/// each other's traffic. Pure functions; thread-safe.

#include <string>

namespace evolve {

/// The URL to pass to lcm::LCM: `flag` when given, else $LCM_DEFAULT_URL, else "" (LCM's
/// default).
std::string ResolveLcmUrl(const std::string& flag);

/// Throws std::invalid_argument unless `run_id` is 1-32 characters of [A-Za-z0-9_].
void ValidateRunId(const std::string& run_id);

/// "EVOLVE_<RUN>_<NOUN>" with the run id upper-cased; throws std::invalid_argument for a
/// bad run id or a name longer than LCM's 63 characters.
std::string RunChannel(const std::string& run_id, const std::string& noun);

}  // namespace evolve
