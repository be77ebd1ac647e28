#include "lcmtypes/lcm_names.h"

#include <cctype>
#include <cstdlib>
#include <stdexcept>

namespace evolve {

std::string ResolveLcmUrl(const std::string& flag) {
  if (!flag.empty()) return flag;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env ? env : "";
}

void ValidateRunId(const std::string& run_id) {
  if (run_id.empty() || run_id.size() > 32) {
    throw std::invalid_argument("run id must be 1-32 characters, got '" + run_id + "'");
  }
  for (char c : run_id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') {
      throw std::invalid_argument("run id may hold letters, digits and '_' only, got '" + run_id + "'");
    }
  }
}

std::string RunChannel(const std::string& run_id, const std::string& noun) {
  ValidateRunId(run_id);
  std::string channel = "EVOLVE_";
  for (char c : run_id) channel += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  channel += "_" + noun;
  if (channel.size() > 63) {
    throw std::invalid_argument("channel name '" + channel + "' is longer than LCM's 63 characters");
  }
  return channel;
}

}  // namespace evolve
