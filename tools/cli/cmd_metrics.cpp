// rigstream metrics PATH... : motion metrics (rigstream/metrics.h, docs/metrics.md) of a
// segment, a manifest or a folder of segments, as one JSON object on stdout. Segments are
// decoded one at a time with one SegmentDecoder and fed in startFrame order, so memory stays at
// one segment whatever the length of the match.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "dump_cli.h"
#include "rigstream/metrics.h"
#include "rigstream/segment.h"
#include "segment_list.h"

namespace rigstream {
namespace cli {
namespace {

std::string usage() {
  return std::string(
             "usage: rigstream metrics [OPTIONS] PATH...\n"
             "Motion metrics of segments as JSON: per rig distance, top speed, speed bands,\n"
             "sprints, accelerations; per team centroid, width and depth (docs/metrics.md).\n"
             "PATH is a segment file, a manifest or a folder of *.json segments.\n"
             "options:\n"
             "  --heatmap RIG            add that rig's heatmap (seconds per cell)\n"
             "  --cell M                 heatmap cell size in metres (default 1)\n"
             "  --smoothing S            speed smoothing window in seconds (default 0.5)\n"
             "  --team ID=TEAM           put rig ID in TEAM (repeatable; default: the id's prefix\n"
             "                           before its last '-')\n"
             "  --ball-type TYPE         rigs of this type are balls (default ball)\n"
             "  --heatmap-bounds X0,Z0,X1,Z1\n"
             "                           count heatmaps only in [X0,X1) x [Z0,Z1) (a pitch; default:\n"
             "                           the bounding box of the data)\n") +
         tools::kDecodeOptionsUsage;
}

struct Args {
  DecodeOptions decode;
  MetricsOptions metrics;
  std::vector<std::string> paths;
  std::string heatmap;
  bool help = false;
};

// "X0,Z0,X1,Z1" into fixed heatmap bounds; false unless four numbers with X0 < X1, Z0 < Z1.
bool parse_bounds(const std::string& text, MetricsOptions& options) {
  double v[4];
  size_t start = 0;
  for (int i = 0; i < 4; ++i) {
    const size_t comma = i < 3 ? text.find(',', start) : text.size();
    if (comma == std::string::npos || !tools::parse_double(text.substr(start, comma - start), v[i])) return false;
    start = comma + 1;
  }
  if (!(v[0] < v[2] && v[1] < v[3])) return false;
  options.heatmap_fixed_bounds = true;
  options.heatmap_min_x = v[0], options.heatmap_min_z = v[1];
  options.heatmap_max_x = v[2], options.heatmap_max_z = v[3];
  return true;
}

// Consumes one metrics option; false if the cursor is at none of them.
bool take_metrics_option(tools::ArgCursor& args, Args& out, std::string& problem) {
  std::string value;
  if (args.take_value("--heatmap", value, problem)) {
    out.heatmap = value;
    return true;
  }
  const bool cell = args.take_value("--cell", value, problem);
  if (cell || args.take_value("--smoothing", value, problem)) {
    double number = 0;
    if (problem.empty() && (!tools::parse_double(value, number) || number <= 0))
      problem = std::string(cell ? "--cell" : "--smoothing") + " needs a positive number, got '" + value + "'";
    (cell ? out.metrics.heatmap_cell : out.metrics.smoothing_seconds) = number;
    return true;
  }
  if (args.take_value("--ball-type", value, problem)) {
    if (problem.empty() && value.empty()) problem = "--ball-type needs a type";
    out.metrics.ball_type = value;
    return true;
  }
  if (args.take_value("--heatmap-bounds", value, problem)) {
    if (problem.empty() && !parse_bounds(value, out.metrics))
      problem = "--heatmap-bounds needs X0,Z0,X1,Z1 (four numbers, X0 < X1, Z0 < Z1), got '" + value + "'";
    return true;
  }
  if (!args.take_value("--team", value, problem)) return false;
  const size_t eq = value.find('=');
  if (problem.empty() && (eq == std::string::npos || eq == 0))
    problem = "--team needs ID=TEAM, got '" + value + "'";
  else if (problem.empty())
    out.metrics.teams.emplace_back(value.substr(0, eq), value.substr(eq + 1));
  return true;
}

int parse(int argc, char** argv, const std::string& text, Args& out) {
  tools::ArgCursor args(argc, argv);
  while (!args.done()) {
    if (args.take_end_of_options()) continue;
    if (!args.at_option()) {
      out.paths.push_back(args.take());
      continue;
    }
    if (args.take_flag("--help")) {
      std::fputs(text.c_str(), stdout);
      return 0;
    }
    std::string problem;
    if (take_metrics_option(args, out, problem) || tools::take_decode_option(args, out.decode, problem)) {
      if (!problem.empty()) return tools::usage_error(problem, text.c_str());
      continue;
    }
    return tools::usage_error("unknown option '" + std::string(args.current()) + "'", text.c_str());
  }
  if (out.paths.empty()) return tools::usage_error("metrics needs at least one PATH", text.c_str());
  return -1;
}

// Every PATH's segments, merged in startFrame order (stable: PATH order breaks ties).
Result<std::vector<tools::SegmentSource>> collect(const Args& args) {
  std::vector<tools::SegmentSource> all;
  for (const std::string& path : args.paths) {
    auto list = tools::resolve_segments(path, args.decode.limits.max_input_bytes);
    if (!list) return list.error();
    for (auto& source : list.value()) all.push_back(std::move(source));
  }
  std::stable_sort(all.begin(), all.end(), [](const tools::SegmentSource& a, const tools::SegmentSource& b) {
    return a.startFrame < b.startFrame;
  });
  return all;
}

// Decodes and feeds every segment; errors name the file (and the JSON path inside it).
Error feed(const std::vector<tools::SegmentSource>& sources, const DecodeOptions& options,
           MotionMetrics& metrics) {
  SegmentDecoder decoder(options);
  for (const tools::SegmentSource& source : sources) {
    Result<std::string> text = tools::read_input(source.path, options.limits.max_input_bytes);
    if (!text) return make_error(text.error().code, source.path, text.error().message);
    const std::string& json = text.value();
    Result<Segment> segment = decoder.decode(reinterpret_cast<const uint8_t*>(json.data()), json.size());
    Error error = segment ? metrics.add(segment.value()) : segment.error();
    if (error.code != ErrorCode::ok) return make_error(error.code, source.path, error.to_string());
  }
  return {};
}

}  // namespace

int run_metrics(int argc, char** argv) {
  const std::string help = usage();
  Args args;
  if (int status = parse(argc, argv, help, args); status >= 0) return status;
  auto sources = collect(args);
  if (!sources) {
    tools::report_error(sources.error(), "");
    return 1;
  }
  MotionMetrics metrics(args.metrics);
  if (Error e = feed(sources.value(), args.decode, metrics); e.code != ErrorCode::ok) {
    tools::report_error(e, "");
    return 1;
  }
  long heatmap_rig = -1;
  if (!args.heatmap.empty() && (heatmap_rig = metrics.find_rig(args.heatmap)) < 0) {
    tools::report_error(make_error(ErrorCode::bad_value, "--heatmap", "no rig '" + args.heatmap + "' in the input"), "");
    return 1;
  }
  if (Error e = tools::write_output("-", metrics_json(metrics, {heatmap_rig})); e.code != ErrorCode::ok) {
    tools::report_error(e, "-");
    return 1;
  }
  return 0;
}

}  // namespace cli
}  // namespace rigstream
