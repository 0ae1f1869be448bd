// tools/cli/commands.h — the subcommands of the `rigstream` CLI, one file each.
// Each returns the process exit status: 0 success, 1 bad input (one "rigstream: error: ..." line
// on stderr), 2 usage error; `manifest` adds 3 (written, but some files were left out).
#pragma once

namespace rigstream {
namespace cli {

int run_dump(int argc, char** argv);      // cmd_dump.cpp
int run_info(int argc, char** argv);      // cmd_info.cpp
int run_encode(int argc, char** argv);    // cmd_encode.cpp
int run_decode(int argc, char** argv);    // cmd_decode.cpp (throughput)
int run_bvh(int argc, char** argv);       // cmd_bvh.cpp (BVH clip -> segment stream)
int run_simulate(int argc, char** argv);  // cmd_simulate.cpp (synthetic match)
int run_manifest(int argc, char** argv);  // cmd_manifest.cpp (folder of segments -> manifest)
int run_metrics(int argc, char** argv);   // cmd_metrics.cpp (motion metrics)

}  // namespace cli
}  // namespace rigstream
