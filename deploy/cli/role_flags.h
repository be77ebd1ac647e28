#pragma once
/// @file
/// The flags every process of a distributed run takes (--lcm-url, --run-id, --config,
/// --print-config, --out) and how they become a TttConfig and an lcm::LCM. One call per
/// main; throws UsageError with the flag and the accepted values.

#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <string>

#include "coordinator/ttt_config.h"
#include "deploy/cli/flag_parser.h"

namespace evolve {

/// Adds the shared flags to `flags`.
void AddRoleFlags(FlagParser* flags);

struct RoleSetup {
  TttConfig config;
  std::string run_id, lcm_url, out_dir;
  std::unique_ptr<lcm::LCM> lcm;
};

/// After Parse(): prints the configuration and returns false for --print-config;
/// otherwise reads the configuration, checks the run id and the run directory, and starts
/// LCM (throws std::runtime_error when it does not start).
bool SetUpRole(const FlagParser& flags, const std::string& program, RoleSetup* out);

}  // namespace evolve
