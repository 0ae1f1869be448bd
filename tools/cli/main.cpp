// rigstream — the native command-line tool: dispatches to one subcommand per file.
// Exit status: 0 success, 1 bad input (one "rigstream: error: ..." line on stderr), 2 usage;
// `manifest` also exits 3 when it wrote the manifest without some files (docs/cli.md).
#include <zfp.h>

#include <cstdio>
#include <cstring>

#include "commands.h"

namespace {

#ifndef RIGSTREAM_VERSION
#define RIGSTREAM_VERSION "0.1.0"
#endif

const char kUsage[] =
    "usage: rigstream COMMAND [OPTIONS] ARGS...\n"
    "commands:\n"
    "  dump FILE|-        decoded segment as JSON on stdout (every float exact)\n"
    "  info FILE|-        human summary: rigs, frame ranges, zfp mode and compression per field\n"
    "  encode RAW.json    dump-format JSON -> compressed segment (libzfp)\n"
    "  decode FILE...     decode without printing and report throughput\n"
    "  bvh                BVH motion clip -> segment stream\n"
    "  simulate           synthetic match -> segment stream\n"
    "  manifest DIR       manifest.json for a folder of segment files (--watch: live)\n"
    "  metrics PATH...    motion metrics (distance, speeds, sprints, teams) as JSON\n"
    "  rigstream COMMAND --help   options of one command\n"
    "  rigstream --version\n";

struct Command {
  const char* name;
  int (*run)(int, char**);
};

const Command kCommands[] = {
    {"dump", rigstream::cli::run_dump},     {"info", rigstream::cli::run_info},
    {"encode", rigstream::cli::run_encode}, {"decode", rigstream::cli::run_decode},
    {"bvh", rigstream::cli::run_bvh},       {"simulate", rigstream::cli::run_simulate},
    {"manifest", rigstream::cli::run_manifest},
    {"metrics", rigstream::cli::run_metrics},
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs("rigstream: a command is required\n", stderr);
    std::fputs(kUsage, stderr);
    return 2;
  }
  const char* name = argv[1];
  if (std::strcmp(name, "--help") == 0 || std::strcmp(name, "-h") == 0 ||
      std::strcmp(name, "help") == 0) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (std::strcmp(name, "--version") == 0) {
    std::printf("rigstream %s (rig JSON 0.3.x; libzfp %s)\n", RIGSTREAM_VERSION, ZFP_VERSION_STRING);
    return 0;
  }
  for (const Command& command : kCommands) {
    // The subcommand sees its own name as argv[0], like a main().
    if (std::strcmp(name, command.name) == 0) return command.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "rigstream: unknown command '%s'\n", name);
  std::fputs(kUsage, stderr);
  return 2;
}
