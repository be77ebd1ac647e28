#include "deploy/cli/role_flags.h"

#include "lcmtypes/message_auth.h"

#include <cstdlib>

#include <sys/stat.h>

#include <cstdio>

#include "lcmtypes/lcm_names.h"

namespace evolve {

void AddRoleFlags(FlagParser* flags) {
  flags->Add("lcm-url", "", "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  flags->Add("run-id", "", "run id: 1-32 of [A-Za-z0-9_] (required unless --print-config)");
  flags->Add("config", "", "run configuration, JSON (default: the embedded defaults; see --print-config)");
  flags->AddSwitch("print-config", "print the configuration (every key with its value) and exit");
  flags->Add("out", "", "run directory for this process's outputs and summary (default: none)");
  flags->Add("sign-key", "", "this role's Ed25519 signing key (the learner's, the coordinator's; mode 0600)");
  flags->AddSwitch("insecure", "run without a run key ($EVOLVE_AUTH_KEY_FILE) even where the LCM URL leaves the host");
}

bool SetUpRole(const FlagParser& flags, const std::string& program, RoleSetup* out) {
  try {
    out->config = flags.Get("config").empty() ? TttConfig() : TttConfig::FromFile(flags.Get("config"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(program + ": --config: " + e.what());
  }
  if (flags.Switch("print-config")) {
    std::printf("%s\n", out->config.ToJson().c_str());
    return false;
  }
  out->run_id = flags.Get("run-id");
  if (out->run_id.empty()) throw UsageError(program + ": --run-id is required");
  try {
    ValidateRunId(out->run_id);
  } catch (const std::invalid_argument& e) {
    throw UsageError(program + ": --run-id: " + e.what());
  }
  out->out_dir = flags.Get("out");
  struct stat st {};
  if (!out->out_dir.empty() && (stat(out->out_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)))
    throw UsageError(program + ": --out: " + out->out_dir + " is not a directory");
  out->lcm_url = ResolveLcmUrl(flags.Get("lcm-url"));
  // Before the process's MessageAuth is first read: it signs with this key.
  if (!flags.Get("sign-key").empty()) setenv("EVOLVE_SIGN_KEY_FILE", flags.Get("sign-key").c_str(), 1);
  RequireKeyOrInsecure(out->lcm_url, flags.Switch("insecure"), program);
  out->lcm = std::make_unique<lcm::LCM>(out->lcm_url);
  if (!out->lcm->good()) throw std::runtime_error("LCM did not start on '" + out->lcm_url + "'");
  return true;
}

}  // namespace evolve
