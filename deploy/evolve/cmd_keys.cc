// evolve keys: the keys of a run directory (the shared MAC key and the learner's, the
// coordinator's and the operator's signing key pairs), for launchers that start the processes themselves
// (deploy/slurm/evolve_ttt.sbatch). `evolve ttt` makes them itself.
#include <cstdio>
#include <filesystem>

#include "deploy/cli/flag_parser.h"
#include "deploy/evolve/commands.h"
#include "lcmtypes/role_keys.h"

namespace evolve::cli {

int Keys(int argc, char** argv) {
  FlagParser flags("evolve keys",
                   "Make a run directory's keys: run.key (shared MAC key, mode 0600) and keys/<role>.sign.{key,pub} "
                   "for the learner, the coordinator and the operator (whose key alone resumes a stopped run: evolve stop "
                   "--run-dir). Existing keys are kept.");
  flags.Add("out", "", "run directory", true);
  if (!flags.Parse(argc, argv)) return 0;
  std::error_code ec;
  std::filesystem::create_directories(flags.Get("out"), ec);
  if (ec) throw UsageError("evolve keys: --out: cannot create " + flags.Get("out") + ": " + ec.message());
  const std::string why = MakeRunKeys(flags.Get("out"));
  if (!why.empty()) throw UsageError("evolve keys: --out: " + why);
  std::printf("%s/run.key, %s/keys/{learner,coordinator,operator}.sign.{key,pub}\n", flags.Get("out").c_str(),
              flags.Get("out").c_str());
  return 0;
}

}  // namespace evolve::cli
