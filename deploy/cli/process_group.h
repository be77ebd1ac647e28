#pragma once
/// @file
/// ProcessGroup: the processes a launcher started (`evolve ttt`, `evolve bench ttt`, the
/// distributed tests). Each is spawned with its stdout and stderr in a log file; the group
/// reaps them without blocking, records each exit status and peak resident memory (VmHWM,
/// sampled whenever it reaps), and stops what is left with SIGTERM, then SIGKILL after a grace
/// period. The destructor stops everything still running, so nothing outlives the
/// launcher. One thread.

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace evolve {

class ProcessGroup {
 public:
  struct Process {
    std::string name;
    pid_t pid = -1;
    bool running = false;
    int status = 0;          ///< wait status once exited
    long peak_rss_kb = 0;    ///< the largest VmHWM seen while it ran
    std::string log;
  };
  ProcessGroup() = default;
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;
  ~ProcessGroup();

  /// Starts argv[0] (a path) with `argv`; output goes to `log`. Returns the index. Throws
  /// std::runtime_error when the program cannot be started.
  size_t Spawn(const std::string& name, const std::vector<std::string>& argv, const std::string& log);
  /// Reaps the processes that have exited; returns how many are still running.
  int Reap();
  /// Waits until `index` exits or `timeout_s` passes; returns true when it exited.
  bool Wait(size_t index, double timeout_s);
  /// SIGTERM to every running process, SIGKILL to those alive after `grace_s`.
  void StopAll(double grace_s = 5.0);
  /// Sends `signal` to process `index` if it runs.
  void Signal(size_t index, int signal);

  const std::vector<Process>& processes() const { return processes_; }
  /// "exit 0", "exit 3", "signal 9", "running".
  static std::string Describe(const Process& p);

 private:
  std::vector<Process> processes_;
};

/// The directory of the running executable (to find the sibling evolve-* programs).
std::string ExecutableDir();

}  // namespace evolve
