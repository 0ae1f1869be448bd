// tools/lib/dump_cli.h — what the `rigstream` subcommands share: reading inputs, writing
// outputs, the one-line error report, and option parsing (including the decoder's Limits).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigstream/error.h"
#include "rigstream/segment.h"

namespace rigstream {
namespace tools {

// Reads a whole file ("-": standard input). Errors (path = `file`): input_too_large past
// `max_bytes` (nothing beyond max_bytes + 1 is read), invalid_argument when it cannot be opened
// or read.
Result<std::string> read_input(const std::string& file, uint64_t max_bytes);

// Writes `text` to `file` ("-" or "": standard output). Errors: invalid_argument.
Error write_output(const std::string& file, const std::string& text);

// Prints exactly one line `rigstream: error: <path>: <message>` on stderr; an error without a
// JSON path is prefixed by `file` instead. Newlines inside the message become spaces.
void report_error(const Error& error, const std::string& file);

// Prints `rigstream: <problem>` and then `usage` on stderr, and returns 2 (the usage status).
int usage_error(const std::string& problem, const char* usage);

// A cursor over a subcommand's arguments (argv[0] is the subcommand's name). Options are
// `--name value` or `--name=value`; "--" ends the options.
class ArgCursor {
 public:
  ArgCursor(int argc, char** argv) : argc_(argc), argv_(argv) {}

  bool done() const { return index_ >= argc_; }
  // True when the current argument is an option (starts with '-' but is not "-") before "--".
  bool at_option() const;
  const char* current() const { return argv_[index_]; }
  // Consumes and returns the current argument.
  std::string take() { return argv_[index_++]; }
  // Consumes "--", after which every argument is positional.
  bool take_end_of_options();
  // Consumes a flag without value named `name` ("--repeat").
  bool take_flag(const char* name);
  // Consumes `name` and its value. Returns false if the current argument is not `name`;
  // `problem` is set when it is but the value is missing.
  bool take_value(const char* name, std::string& value, std::string& problem);

 private:
  int argc_;
  char** argv_;
  int index_ = 1;
  bool options_ended_ = false;
};

// Number parsing for option values: the whole text must be a number in range.
bool parse_u64(const std::string& text, uint64_t& out);
bool parse_double(const std::string& text, double& out);

// Consumes one decoder option if the cursor is at one: --max-input-bytes, --max-rigs,
// --max-frames, --max-joints, --max-values-per-field, --max-total-values (each N, mapping to
// rigstream::Limits) and --any-version (DecodeOptions::strict_version = false). Returns false if
// the current argument is none of them; `problem` is set for a bad value.
bool take_decode_option(ArgCursor& args, DecodeOptions& options, std::string& problem);

// Usage lines of the options take_decode_option() understands.
extern const char* const kDecodeOptionsUsage;

// Parses a command line made of decoder options, --help and FILE operands into `options` and
// `files`. Returns -1 when the command should go on, else its exit status: 0 after printing
// `usage` for --help, 2 after a usage error.
int parse_decoder_command(int argc, char** argv, const std::string& usage, DecodeOptions& options,
                          std::vector<std::string>& files);

// Reads `file` (within options.limits.max_input_bytes) into `json` and decodes it; on failure
// reports the error (report_error) and returns it.
Result<Segment> load_segment(const std::string& file, const DecodeOptions& options, std::string& json);

}  // namespace tools
}  // namespace rigstream
