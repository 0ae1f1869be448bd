// rigstream decode FILE... --repeat N : decodes every file N times without printing anything but
// the throughput (for benchmarks; the inputs are read into memory first, so disk time is excluded).
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "dump_cli.h"
#include "rigstream/segment.h"

namespace rigstream {
namespace cli {
namespace {

std::string usage() {
  return std::string("usage: rigstream decode [OPTIONS] FILE... [--repeat N] [--no-reuse]\n"
                     "Decodes each FILE N times (default 1) and reports MB/s of JSON, values/s and "
                     "segments/s.\n"
                     "options:\n"
                     "  --repeat N               decode every file N times (N >= 1)\n"
                     "  --no-reuse               a new JSON parser per decode (decode_segment) "
                     "instead of one\n"
                     "                           SegmentDecoder for all, for comparison\n") +
         tools::kDecodeOptionsUsage;
}

uint64_t value_count(const Segment& segment) {
  uint64_t values = 0;
  for (const Rig& rig : segment.rigs) {
    for (const FieldRange& field : rig.fields) values += field.count;
  }
  return values;
}

// Splits --repeat and --no-reuse out of the arguments, leaving the rest for
// parse_decoder_command.
int take_repeat(int argc, char** argv, std::vector<char*>& rest, uint64_t& repeat, bool& reuse,
                const std::string& text) {
  rest.push_back(argv[0]);
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    std::string value;
    if (arg == "--") {
      for (; i < argc; ++i) rest.push_back(argv[i]);
      break;
    }
    if (arg == "--no-reuse") {
      reuse = false;
      continue;
    }
    if (arg == "--repeat") {
      if (i + 1 >= argc) return tools::usage_error("--repeat needs a value", text.c_str());
      value = argv[++i];
    } else if (arg.rfind("--repeat=", 0) == 0) {
      value = arg.substr(9);
    } else {
      rest.push_back(argv[i]);
      continue;
    }
    if (!tools::parse_u64(value, repeat) || repeat == 0) {
      return tools::usage_error("--repeat needs a positive integer, got '" + value + "'", text.c_str());
    }
  }
  return -1;
}

}  // namespace

int run_decode(int argc, char** argv) {
  const std::string text = usage();
  std::vector<char*> rest;
  uint64_t repeat = 1;
  bool reuse = true;
  if (int status = take_repeat(argc, argv, rest, repeat, reuse, text); status >= 0) return status;
  DecodeOptions options;
  std::vector<std::string> files;
  const int status = tools::parse_decoder_command(static_cast<int>(rest.size()), rest.data(), text,
                                                  options, files);
  if (status >= 0) return status;
  if (files.empty()) return tools::usage_error("decode needs at least one FILE", text.c_str());

  std::vector<std::string> inputs(files.size());
  uint64_t bytes = 0, values = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    // The first pass checks every file and counts its values, outside the timed loop.
    Result<Segment> segment = tools::load_segment(files[i], options, inputs[i]);
    if (!segment) return 1;
    bytes += inputs[i].size();
    values += value_count(segment.value());
  }
  SegmentDecoder decoder(options);
  const auto start = std::chrono::steady_clock::now();
  for (uint64_t r = 0; r < repeat; ++r) {
    for (size_t i = 0; i < inputs.size(); ++i) {
      const auto* json = reinterpret_cast<const uint8_t*>(inputs[i].data());
      Result<Segment> segment = reuse ? decoder.decode(json, inputs[i].size())
                                      : decode_segment(json, inputs[i].size(), options);
      if (!segment) {
        tools::report_error(segment.error(), files[i]);
        return 1;
      }
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double segments = static_cast<double>(files.size()) * static_cast<double>(repeat);
  const double total_bytes = static_cast<double>(bytes) * static_cast<double>(repeat);
  const double total_values = static_cast<double>(values) * static_cast<double>(repeat);
  const double per_second = seconds > 0 ? 1.0 / seconds : 0.0;
  std::printf("decoded %zu file(s) x %llu: %.0f segments, %.0f bytes of JSON, %.0f values in %.6f s\n",
              files.size(), static_cast<unsigned long long>(repeat), segments, total_bytes,
              total_values, seconds);
  std::printf("throughput: %.2f MB/s of JSON, %.4g values/s, %.4g segments/s\n",
              total_bytes * per_second / 1e6, total_values * per_second, segments * per_second);
  return 0;
}

}  // namespace cli
}  // namespace rigstream
