// rigstream dump FILE|- : the decoded segment as JSON (docs/cli.md fixes the format; outside tests
// depend on it). Nothing reaches stdout unless the whole segment decoded.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "dump_cli.h"
#include "encoder.h"
#include "rigstream/segment.h"

namespace rigstream {
namespace cli {
namespace {

std::string usage() {
  return std::string("usage: rigstream dump [OPTIONS] FILE|-\n"
                     "Prints the decoded segment as JSON on stdout.\n"
                     "options:\n") +
         tools::kDecodeOptionsUsage;
}

}  // namespace

int run_dump(int argc, char** argv) {
  const std::string text = usage();
  DecodeOptions options;
  std::vector<std::string> files;
  if (int status = tools::parse_decoder_command(argc, argv, text, options, files); status >= 0) {
    return status;
  }
  if (files.size() != 1) return tools::usage_error("dump takes exactly one FILE (or -)", text.c_str());

  std::string json;
  Result<Segment> segment = tools::load_segment(files[0], options, json);
  if (!segment) return 1;
  if (Error error = tools::write_output("-", tools::dump_json(segment.value()));
      error.code != ErrorCode::ok) {
    tools::report_error(error, "-");
    return 1;
  }
  return 0;
}

}  // namespace cli
}  // namespace rigstream
