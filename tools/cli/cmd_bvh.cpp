// Placeholder until the bvh command lands (owned by the motion-tools work); replaced, not kept.
#include <cstdio>
#include "commands.h"
int rigstream::cli::run_bvh(int, char**) {
  std::fprintf(stderr, "rigstream: error: 'bvh' is not built yet\n");
  return 2;
}
