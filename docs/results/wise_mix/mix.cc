// Offline probe: params = a * TTT + (1 - a) * SFT, other sections from the SFT checkpoint.
#include "learner/nn/checkpoint.h"
#include <cstdio>
#include <cstdlib>
using namespace evolve::nn;
int main(int argc, char** argv) {
  if (argc != 5) { std::fprintf(stderr, "usage: mix SFT TTT ALPHA OUT\n"); return 2; }
  Checkpoint s, t; std::string e;
  if (!LoadCheckpoint(argv[1], "", &s, &e) || !LoadCheckpoint(argv[2], "", &t, &e)) { std::fprintf(stderr, "%s\n", e.c_str()); return 1; }
  if (s.params.size() != t.params.size() || s.architecture != t.architecture) { std::fprintf(stderr, "mismatch\n"); return 1; }
  const float a = std::atof(argv[3]);
  Checkpoint o = t;
  o.params = a * t.params + (1 - a) * s.params;
  if (!SaveCheckpoint(argv[4], o, &e)) { std::fprintf(stderr, "%s\n", e.c_str()); return 1; }
  std::printf("%s: %zu params, alpha %g\n", argv[4], (size_t)o.params.size(), a);
}
