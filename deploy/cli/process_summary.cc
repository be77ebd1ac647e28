#include "deploy/cli/process_summary.h"

#include "learner/nn/atomic_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

namespace evolve {

bool WriteProcessSummary(const std::string& dir, const std::string& sender, const std::string& role, bool finished,
                         int64_t weight_version, int64_t weight_checksum, const std::map<std::string, double>& counters) {
  if (dir.empty()) return true;
  const std::string folder = dir + "/processes";
  mkdir(folder.c_str(), 0755);
  nlohmann::json j = {{"sender", sender},
                      {"role", role},
                      {"pid", getpid()},
                      {"finished", finished},
                      {"weight_version", weight_version},
                      {"weight_checksum", weight_checksum},
                      {"counters", counters}};
  const std::string path = folder + "/" + sender + ".json";
  std::string error;
  if (!nn::AtomicWriteFile(path, j.dump(2) + "\n", &error)) {
    std::fprintf(stderr, "%s: %s\n", sender.c_str(), error.c_str());
    return false;
  }
  return true;
}

}  // namespace evolve
