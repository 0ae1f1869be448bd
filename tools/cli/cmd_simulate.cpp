// Placeholder until the simulate command lands (owned by the motion-tools work); replaced, not kept.
#include <cstdio>
#include "commands.h"
int rigstream::cli::run_simulate(int, char**) {
  std::fprintf(stderr, "rigstream: error: 'simulate' is not built yet\n");
  return 2;
}
