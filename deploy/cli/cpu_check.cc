// The start-up check of every EVOLVE binary: the CPU has every feature the build's
// EVOLVE_ARCH needs (generated into evolve_cpu_features.h by CMake). It runs before main
// and before any other static initialiser of the program (constructor priority 101), and
// is itself compiled for the x86-64 baseline (deploy/cli/CMakeLists.txt), so a CPU that
// lacks AVX2 gets a message naming the feature and the option to rebuild with, not a
// SIGILL. For a test of that path, EVOLVE_CPU_PRETEND_MISSING=<feature> makes the check
// treat that feature as missing.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "evolve_cpu_features.h"

namespace {

bool Has(const char* name, bool supported) {
  const char* pretend = std::getenv("EVOLVE_CPU_PRETEND_MISSING");
  return supported && !(pretend && std::strcmp(pretend, name) == 0);
}

__attribute__((constructor(101))) void CheckCpu() {
  __builtin_cpu_init();
#define EVOLVE_CPU_FEATURE(name)                                                                           \
  if (!Has(name, __builtin_cpu_supports(name))) {                                                          \
    std::fprintf(stderr,                                                                                   \
                 "this EVOLVE build needs the CPU feature %s (built with -DEVOLVE_ARCH=%s), which this CPU "  \
                 "lacks; rebuild with cmake -DEVOLVE_ARCH=x86-64 (or the level this CPU has: x86-64-v2, "     \
                 "x86-64-v3, native)\n",                                                                   \
                 name, EVOLVE_ARCH_NAME);                                                                  \
    _exit(70);                                                                                             \
  }
  EVOLVE_CPU_FEATURES
#undef EVOLVE_CPU_FEATURE
}

}  // namespace
