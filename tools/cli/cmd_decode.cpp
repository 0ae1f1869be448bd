// rigstream decode FILE... --repeat N : decodes every file N times without printing anything but
// the throughput (for benchmarks; the inputs are read into memory first, so disk time is excluded).
#include <algorithm>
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
  return std::string("usage: rigstream decode [OPTIONS] FILE... [--repeat N] [--no-reuse] [--fields LIST]\n"
                     "Decodes each FILE N times (default 1) and reports MB/s of JSON, values/s and "
                     "segments/s.\n"
                     "options:\n"
                     "  --repeat N               decode every file N times (N >= 1)\n"
                     "  --no-reuse               a new JSON parser per decode (decode_segment) "
                     "instead of one\n"
                     "                           SegmentDecoder for all, for comparison\n"
                     "  --fields LIST            decode only these fields (comma-separated: loc,boneRot,\n"
                     "                           boneOff,boneLen; default all); the JSON is checked whole\n") +
         tools::kDecodeOptionsUsage;
}

uint64_t value_count(const Segment& segment) {
  uint64_t values = 0;
  for (const Rig& rig : segment.rigs) {
    for (const FieldRange& field : rig.fields) values += field.count;
  }
  return values;
}

// The DecodeOptions::fields mask of a comma-separated list of field names; false for an unknown
// or empty name.
bool parse_fields(const std::string& list, uint32_t& mask) {
  mask = 0;
  size_t start = 0;
  while (true) {
    const size_t end = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, end - start);
    bool known = false;
    for (int f = 0; f < kFieldCount; ++f) {
      if (name != field_name(static_cast<Field>(f))) continue;
      mask |= field_bit(static_cast<Field>(f));
      known = true;
    }
    if (!known) return false;
    if (end == list.size()) return true;
    start = end + 1;
  }
}

// The flags of this command only, taken out of the arguments before parse_decoder_command.
struct DecodeFlags {
  uint64_t repeat = 1;
  bool reuse = true;
  uint32_t fields = kAllFields;
};

// A flag's value: "--name VALUE" or "--name=VALUE". Returns false when `arg` is not the flag.
bool flag_value(const std::string& name, int argc, char** argv, int& i, std::string& value, bool& missing) {
  const std::string arg = argv[i];
  missing = false;
  if (arg == name) {
    if (i + 1 >= argc) {
      missing = true;
      return true;
    }
    value = argv[++i];
    return true;
  }
  if (arg.rfind(name + "=", 0) != 0) return false;
  value = arg.substr(name.size() + 1);
  return true;
}

// Splits --repeat, --no-reuse and --fields out of the arguments, leaving the rest for
// parse_decoder_command.
int take_decode_flags(int argc, char** argv, std::vector<char*>& rest, DecodeFlags& flags,
                      const std::string& text) {
  rest.push_back(argv[0]);
  for (int i = 1; i < argc; ++i) {
    std::string value;
    bool missing = false;
    if (std::string(argv[i]) == "--") {
      for (; i < argc; ++i) rest.push_back(argv[i]);
      break;
    }
    if (std::string(argv[i]) == "--no-reuse") {
      flags.reuse = false;
    } else if (flag_value("--repeat", argc, argv, i, value, missing)) {
      if (missing) return tools::usage_error("--repeat needs a value", text.c_str());
      if (!tools::parse_u64(value, flags.repeat) || flags.repeat == 0)
        return tools::usage_error("--repeat needs a positive integer, got '" + value + "'", text.c_str());
    } else if (flag_value("--fields", argc, argv, i, value, missing)) {
      if (missing) return tools::usage_error("--fields needs a value", text.c_str());
      if (!parse_fields(value, flags.fields))
        return tools::usage_error("--fields takes loc, boneRot, boneOff, boneLen separated by commas, got '" +
                                      value + "'", text.c_str());
    } else {
      rest.push_back(argv[i]);
    }
  }
  return -1;
}

}  // namespace

int run_decode(int argc, char** argv) {
  const std::string text = usage();
  std::vector<char*> rest;
  DecodeFlags flags;
  if (int status = take_decode_flags(argc, argv, rest, flags, text); status >= 0) return status;
  const uint64_t repeat = flags.repeat;
  const bool reuse = flags.reuse;
  DecodeOptions options;
  std::vector<std::string> files;
  const int status = tools::parse_decoder_command(static_cast<int>(rest.size()), rest.data(), text,
                                                  options, files);
  if (status >= 0) return status;
  options.fields = flags.fields;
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
