// `rigstream simulate`: a deterministic synthetic football match as a segment stream.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "commands.h"
#include "simulate.h"

namespace {

const char kUsage[] =
    "usage: rigstream simulate --out DIR [options]\n"
    "  --seed N         match seed (default 1): the same seed gives the same match\n"
    "  --players N      players, two teams (default 22)\n"
    "  --seconds S      length (default 60; with --live, 0 runs until SIGINT/SIGTERM)\n"
    "  --fps N          frame rate (default 30)\n"
    "  --segment S      seconds per segment (default 1)\n"
    "  --tolerance T    zfp accuracy mode tolerance (default 1e-4)\n"
    "  --live           write one segment per segment duration in real time, manifest type\n"
    "                   \"live\" rewritten atomically after each (endList false until the end)\n"
    "  --window N       live: list only the newest N segments (default 0: all)\n";

int usage(const char* message) {
  if (message) std::fprintf(stderr, "rigstream: %s\n", message);
  std::fputs(kUsage, stderr);
  return 2;
}

bool number_arg(int argc, char** argv, int& i, double& out) {
  if (i + 1 >= argc) return false;
  char* end = nullptr;
  out = std::strtod(argv[++i], &end);
  return end != argv[i] && *end == '\0' && std::isfinite(out) && out >= 0;
}

}  // namespace

int rigstream::cli::run_simulate(int argc, char** argv) {
  rigstream::tools::sim::Options options;
  bool seconds_given = false;
  std::string out_dir;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    double v = 0;
    if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (!std::strcmp(a, "--out")) {
      if (i + 1 >= argc) return usage("--out needs a directory");
      out_dir = argv[++i];
    } else if (!std::strcmp(a, "--live")) {
      options.live = true;
    } else if (!std::strcmp(a, "--seed")) {
      if (!number_arg(argc, argv, i, v) || v != std::floor(v) || v > 1e15) return usage("--seed needs a whole number");
      options.seed = static_cast<uint64_t>(v);
    } else if (!std::strcmp(a, "--players")) {
      if (!number_arg(argc, argv, i, v) || v != std::floor(v) || v < 1 || v > 1000) return usage("--players needs 1..1000");
      options.players = static_cast<uint32_t>(v);
    } else if (!std::strcmp(a, "--window")) {
      if (!number_arg(argc, argv, i, v) || v != std::floor(v) || v > 1e6) return usage("--window needs a whole number");
      options.window = static_cast<uint32_t>(v);
    } else if (!std::strcmp(a, "--seconds")) {
      if (!number_arg(argc, argv, i, v) || v > 1e7) return usage("--seconds needs a number >= 0");
      options.seconds = v;
      seconds_given = true;
    } else if (!std::strcmp(a, "--fps")) {
      if (!number_arg(argc, argv, i, v) || v <= 0 || v > 1000) return usage("--fps needs a number in (0, 1000]");
      options.fps = v;
    } else if (!std::strcmp(a, "--segment")) {
      if (!number_arg(argc, argv, i, v) || v <= 0 || v > 3600) return usage("--segment needs seconds in (0, 3600]");
      options.segment_seconds = v;
    } else if (!std::strcmp(a, "--tolerance")) {
      if (!number_arg(argc, argv, i, v) || v <= 0) return usage("--tolerance needs a number > 0");
      options.zfp.tolerance = v;
    } else {
      return usage((std::string("unknown argument ") + a).c_str());
    }
  }
  if (out_dir.empty()) return usage("--out DIR is required");
  if (!options.live && seconds_given && options.seconds == 0) return usage("--seconds 0 needs --live");
  rigstream::tools::sim::Report report;
  std::string error;
  if (!rigstream::tools::sim::run(options, out_dir, report, error)) {
    std::fprintf(stderr, "rigstream: error: %s\n", error.c_str());
    return 1;
  }
  std::fprintf(stderr, "rigstream: simulated %llu frames in %llu segments (%llu bytes) -> %s\n",
               static_cast<unsigned long long>(report.frames), static_cast<unsigned long long>(report.segments),
               static_cast<unsigned long long>(report.json_bytes), out_dir.c_str());
  return 0;
}
