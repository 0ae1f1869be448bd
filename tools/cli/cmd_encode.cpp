// rigstream encode RAW.json : the `dump` format back into a compressed segment with libzfp.
// Defaults: fixed accuracy 1e-4, float32 streams, the layout that compresses best per field.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "dump_cli.h"
#include "encoder.h"

namespace rigstream {
namespace cli {
namespace {

const char kUsage[] =
    "usage: rigstream encode [OPTIONS] RAW.json|- [-o OUT]\n"
    "Compresses a segment in the `rigstream dump` format (every field one zfp stream).\n"
    "options:\n"
    "  -o, --output OUT         write the segment to OUT (default: stdout)\n"
    "  --mode M                 accuracy (default), precision, rate or reversible\n"
    "  --tolerance X            accuracy mode: absolute error bound (default 1e-4)\n"
    "  --precision N            precision mode: bit planes 1..64 (default 20)\n"
    "  --rate R                 rate mode: bits per value, 0 < R <= 64 (default 16)\n"
    "  --double                 write float64 streams instead of float32\n"
    "  --layout L               auto (default: smallest), 1d, 2d (components x frames)\n"
    "                           or 3d (joint components x joints x frames)\n"
    "  --max-input-bytes N      reject inputs larger than N bytes (default 1073741824)\n";

struct EncodeCommand {
  std::string input, output = "-";
  tools::ZfpSettings settings;
  uint64_t max_input_bytes = 1ull << 30;
};

bool parse_mode(const std::string& text, tools::ZfpMode& mode) {
  if (text == "accuracy") mode = tools::ZfpMode::accuracy;
  else if (text == "precision") mode = tools::ZfpMode::precision;
  else if (text == "rate") mode = tools::ZfpMode::rate;
  else if (text == "reversible") mode = tools::ZfpMode::reversible;
  else return false;
  return true;
}

bool parse_layout(const std::string& text, tools::Layout& layout) {
  if (text == "auto") layout = tools::Layout::automatic;
  else if (text == "1d") layout = tools::Layout::flat_1d;
  else if (text == "2d") layout = tools::Layout::frames_2d;
  else if (text == "3d") layout = tools::Layout::joints_3d;
  else return false;
  return true;
}

// One option with a value; returns false if the cursor is not at one. `problem` names a bad value.
bool take_setting(tools::ArgCursor& args, EncodeCommand& command, std::string& problem) {
  std::string value;
  tools::ZfpSettings& s = command.settings;
  uint64_t number = 0;
  if (args.take_value("-o", value, problem) || args.take_value("--output", value, problem)) {
    command.output = value;
  } else if (args.take_value("--mode", value, problem)) {
    if (problem.empty() && !parse_mode(value, s.mode)) problem = "unknown --mode '" + value + "'";
  } else if (args.take_value("--layout", value, problem)) {
    if (problem.empty() && !parse_layout(value, s.layout)) problem = "unknown --layout '" + value + "'";
  } else if (args.take_value("--tolerance", value, problem)) {
    if (problem.empty() && (!tools::parse_double(value, s.tolerance) || !(s.tolerance > 0))) {
      problem = "--tolerance needs a positive number, got '" + value + "'";
    }
  } else if (args.take_value("--precision", value, problem)) {
    if (problem.empty() && (!tools::parse_u64(value, number) || number < 1 || number > 64)) {
      problem = "--precision needs an integer from 1 to 64, got '" + value + "'";
    }
    s.precision = static_cast<uint32_t>(number);
  } else if (args.take_value("--rate", value, problem)) {
    if (problem.empty() && (!tools::parse_double(value, s.rate) || !(s.rate > 0) || s.rate > 64)) {
      problem = "--rate needs a number in (0, 64], got '" + value + "'";
    }
  } else if (args.take_value("--max-input-bytes", value, problem)) {
    if (problem.empty() && !tools::parse_u64(value, command.max_input_bytes)) {
      problem = "--max-input-bytes needs a non-negative integer, got '" + value + "'";
    }
  } else if (args.take_flag("--double")) {
    s.float64 = true;
  } else {
    return false;
  }
  return true;
}

// Returns -1 to go on, else the exit status.
int parse_command(int argc, char** argv, EncodeCommand& command) {
  tools::ArgCursor args(argc, argv);
  std::vector<std::string> inputs;
  while (!args.done()) {
    if (args.take_end_of_options()) continue;
    if (!args.at_option()) {
      inputs.push_back(args.take());
      continue;
    }
    if (args.take_flag("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    std::string problem;
    if (take_setting(args, command, problem)) {
      if (!problem.empty()) return tools::usage_error(problem, kUsage);
      continue;
    }
    return tools::usage_error("unknown option '" + std::string(args.current()) + "'", kUsage);
  }
  if (inputs.size() != 1) return tools::usage_error("encode takes exactly one RAW.json (or -)", kUsage);
  command.input = inputs[0];
  return -1;
}

}  // namespace

int run_encode(int argc, char** argv) {
  EncodeCommand command;
  if (int status = parse_command(argc, argv, command); status >= 0) return status;

  Result<std::string> input = tools::read_input(command.input, command.max_input_bytes);
  if (!input) {
    tools::report_error(input.error(), command.input);
    return 1;
  }
  Result<tools::RawSegment> raw = tools::parse_dump_json(input.value());
  if (!raw) {
    tools::report_error(raw.error(), command.input);
    return 1;
  }
  const std::string segment = tools::encode_segment(raw.value(), command.settings);
  if (Error error = tools::write_output(command.output, segment); error.code != ErrorCode::ok) {
    tools::report_error(error, command.output);
    return 1;
  }
  return 0;
}

}  // namespace cli
}  // namespace rigstream
