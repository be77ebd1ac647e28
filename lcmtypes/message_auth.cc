#include "lcmtypes/message_auth.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace evolve {

std::atomic<long> MessageAuth::rejected_{0};

const MessageAuth& MessageAuth::Get() {
  static const MessageAuth auth = [] {
    if (const char* file = std::getenv("EVOLVE_AUTH_KEY_FILE"); file && *file) {
      std::ifstream f(file, std::ios::binary);
      if (!f) throw std::runtime_error(std::string("EVOLVE_AUTH_KEY_FILE: cannot read ") + file);
      std::stringstream ss;
      ss << f.rdbuf();
      std::string key = ss.str();
      while (!key.empty() && (key.back() == '\n' || key.back() == '\r')) key.pop_back();
      if (key.empty()) throw std::runtime_error(std::string("EVOLVE_AUTH_KEY_FILE: ") + file + " is empty");
      return MessageAuth(key);
    }
    if (const char* key = std::getenv("EVOLVE_AUTH_KEY"); key && *key) return MessageAuth(key);
    return MessageAuth("");
  }();
  return auth;
}

}  // namespace evolve
