#include "deploy/cli/process_group.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace evolve {

ProcessGroup::~ProcessGroup() { StopAll(2.0); }

size_t ProcessGroup::Spawn(const std::string& name, const std::vector<std::string>& argv, const std::string& log) {
  if (access(argv.at(0).c_str(), X_OK) != 0)
    throw std::runtime_error("cannot start " + name + ": " + argv[0] + " is not an executable");
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed for " + name + ": " + std::strerror(errno));
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // nothing outlives the launcher, even a killed one
    setpgid(0, 0);  // a Ctrl-C at the terminal reaches the launcher, which stops the group in order
    execv(args[0], args.data());
    _exit(127);
  }
  processes_.push_back({name, pid, true, 0, 0, log});
  return processes_.size() - 1;
}

namespace {
// Peak resident memory of a running process (VmHWM) in kB, 0 when unknown. wait4's
// ru_maxrss would count the launcher's pages the child had between fork and exec.
long PeakRssKb(pid_t pid) {
  FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/status").c_str(), "r");
  if (!f) return 0;
  char line[256];
  long kb = 0;
  while (std::fgets(line, sizeof(line), f))
    if (std::sscanf(line, "VmHWM: %ld kB", &kb) == 1) break;
  std::fclose(f);
  return kb;
}
}  // namespace

int ProcessGroup::Reap() {
  int running = 0;
  for (auto& p : processes_) {
    if (!p.running) continue;
    p.peak_rss_kb = std::max(p.peak_rss_kb, PeakRssKb(p.pid));
    int status = 0;
    struct rusage ru {};
    const pid_t r = wait4(p.pid, &status, WNOHANG, &ru);
    if (r == p.pid) {
      p.running = false;
      p.status = status;
    } else {
      ++running;
    }
  }
  return running;
}

bool ProcessGroup::Wait(size_t index, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    Reap();
    if (!processes_.at(index).running) return true;
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void ProcessGroup::Signal(size_t index, int signal) {
  Reap();
  if (processes_.at(index).running) kill(processes_[index].pid, signal);
}

void ProcessGroup::StopAll(double grace_s) {
  if (Reap() == 0) return;
  for (auto& p : processes_)
    if (p.running) kill(p.pid, SIGTERM);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  while (Reap() > 0 && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  for (auto& p : processes_)
    if (p.running) kill(p.pid, SIGKILL);
  while (Reap() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

std::string ProcessGroup::Describe(const Process& p) {
  if (p.running) return "running";
  if (WIFEXITED(p.status)) return "exit " + std::to_string(WEXITSTATUS(p.status));
  if (WIFSIGNALED(p.status)) return "signal " + std::to_string(WTERMSIG(p.status));
  return "status " + std::to_string(p.status);
}

std::string ExecutableDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  std::string path(buf, n);
  return path.substr(0, path.find_last_of('/'));
}

}  // namespace evolve
