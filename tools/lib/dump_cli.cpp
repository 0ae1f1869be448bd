// Shared plumbing of the CLI subcommands (see dump_cli.h).
#include "dump_cli.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>

namespace rigstream {
namespace tools {
namespace {

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};

Error io_error(const std::string& file, const char* what) {
  return make_error(ErrorCode::invalid_argument, file, std::string(what) + " (" + std::strerror(errno) + ")");
}

}  // namespace

Result<std::string> read_input(const std::string& file, uint64_t max_bytes) {
  std::unique_ptr<FILE, FileCloser> owned;
  FILE* in = stdin;
  if (file != "-") {
    owned.reset(std::fopen(file.c_str(), "rb"));
    if (!owned) return io_error(file, "cannot open");
    in = owned.get();
  }
  std::string text;
  char chunk[1 << 16];
  for (;;) {
    const size_t got = std::fread(chunk, 1, sizeof chunk, in);
    if (got > 0) {
      if (text.size() + got > max_bytes) {
        return make_error(ErrorCode::input_too_large, file,
                          "input is larger than " + std::to_string(max_bytes) + " bytes");
      }
      text.append(chunk, got);
    }
    if (got < sizeof chunk) break;
  }
  if (std::ferror(in)) return io_error(file, "cannot read");
  return text;
}

Error write_output(const std::string& file, const std::string& text) {
  std::unique_ptr<FILE, FileCloser> owned;
  FILE* out = stdout;
  if (!file.empty() && file != "-") {
    owned.reset(std::fopen(file.c_str(), "wb"));
    if (!owned) return io_error(file, "cannot create");
    out = owned.get();
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  const bool flushed = std::fflush(out) == 0;
  if (!written || !flushed) return io_error(file.empty() ? std::string("-") : file, "cannot write");
  if (owned && std::fclose(owned.release()) != 0) return io_error(file, "cannot write");
  return {};
}

void report_error(const Error& error, const std::string& file) {
  std::string line = "rigstream: error: ";
  line += error.path.empty() ? file + ": " + error.message : error.to_string();
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  line += '\n';
  std::fputs(line.c_str(), stderr);
}

int usage_error(const std::string& problem, const char* usage) {
  std::fprintf(stderr, "rigstream: %s\n%s", problem.c_str(), usage);
  return 2;
}

bool ArgCursor::at_option() const {
  if (done() || options_ended_) return false;
  const char* arg = argv_[index_];
  return arg[0] == '-' && arg[1] != '\0';
}

bool ArgCursor::take_end_of_options() {
  if (!at_option() || std::strcmp(argv_[index_], "--") != 0) return false;
  options_ended_ = true;
  ++index_;
  return true;
}

bool ArgCursor::take_flag(const char* name) {
  if (!at_option()) return false;
  if (std::strcmp(argv_[index_], name) != 0) return false;
  ++index_;
  return true;
}

bool ArgCursor::take_value(const char* name, std::string& value, std::string& problem) {
  if (!at_option()) return false;
  const char* arg = argv_[index_];
  const size_t length = std::strlen(name);
  if (std::strncmp(arg, name, length) != 0) return false;
  if (arg[length] == '=') {
    value = arg + length + 1;
    ++index_;
    return true;
  }
  if (arg[length] != '\0') return false;
  if (index_ + 1 >= argc_) {
    problem = std::string(name) + " needs a value";
    ++index_;
    return true;
  }
  value = argv_[index_ + 1];
  index_ += 2;
  return true;
}

bool parse_u64(const std::string& text, uint64_t& out) {
  if (text.empty() || text[0] < '0' || text[0] > '9') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  out = value;
  return true;
}

bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(value)) return false;
  out = value;
  return true;
}

const char* const kDecodeOptionsUsage =
    "  --max-input-bytes N      reject inputs larger than N bytes (default 268435456)\n"
    "  --max-rigs N             most rigs in a segment (default 100000)\n"
    "  --max-frames N           most frames in a segment (default 1048576)\n"
    "  --max-joints N           most rotations, offsets or lengths per rig (default 1024)\n"
    "  --max-values-per-field N most decoded floats in one field (default 67108864)\n"
    "  --max-total-values N     most decoded floats in a segment (default 134217728)\n"
    "  --max-json-depth N       deepest nesting of JSON arrays and objects (default 64)\n"
    "  --any-version            accept any \"version\" string, not only 0.3.x\n";

namespace {

template <class T>
bool take_limit(ArgCursor& args, const char* name, T& field, std::string& problem) {
  std::string text;
  if (!args.take_value(name, text, problem)) return false;
  if (!problem.empty()) return true;
  uint64_t value = 0;
  if (!parse_u64(text, value) || value > std::numeric_limits<T>::max()) {
    problem = std::string(name) + " needs a non-negative integer, got '" + text + "'";
    return true;
  }
  field = static_cast<T>(value);
  return true;
}

}  // namespace

bool take_decode_option(ArgCursor& args, DecodeOptions& options, std::string& problem) {
  Limits& limits = options.limits;
  if (args.take_flag("--any-version")) {
    options.strict_version = false;
    return true;
  }
  return take_limit(args, "--max-input-bytes", limits.max_input_bytes, problem) ||
         take_limit(args, "--max-rigs", limits.max_rigs, problem) ||
         take_limit(args, "--max-frames", limits.max_frames, problem) ||
         take_limit(args, "--max-joints", limits.max_joints, problem) ||
         take_limit(args, "--max-values-per-field", limits.max_values_per_field, problem) ||
         take_limit(args, "--max-total-values", limits.max_total_values, problem) ||
         take_limit(args, "--max-json-depth", limits.max_json_depth, problem);
}

int parse_decoder_command(int argc, char** argv, const std::string& usage, DecodeOptions& options,
                          std::vector<std::string>& files) {
  ArgCursor args(argc, argv);
  while (!args.done()) {
    if (args.take_end_of_options()) continue;
    if (!args.at_option()) {
      files.push_back(args.take());
      continue;
    }
    if (args.take_flag("--help")) {
      std::fputs(usage.c_str(), stdout);
      return 0;
    }
    std::string problem;
    if (take_decode_option(args, options, problem)) {
      if (!problem.empty()) return usage_error(problem, usage.c_str());
      continue;
    }
    return usage_error("unknown option '" + std::string(args.current()) + "'", usage.c_str());
  }
  return -1;
}

Result<Segment> load_segment(const std::string& file, const DecodeOptions& options, std::string& json) {
  Result<std::string> input = read_input(file, options.limits.max_input_bytes);
  if (!input) {
    report_error(input.error(), file);
    return input.error();
  }
  json = input.take();
  Result<Segment> segment =
      decode_segment(reinterpret_cast<const uint8_t*>(json.data()), json.size(), options);
  if (!segment) report_error(segment.error(), file);
  return segment;
}

}  // namespace tools
}  // namespace rigstream
