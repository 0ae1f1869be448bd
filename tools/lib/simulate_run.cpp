// Writing a simulated match as a recorded or live segment stream (tools/lib/simulate.h).
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>

#include "simulate.h"

namespace rigstream {
namespace tools {
namespace sim {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

}  // namespace

bool run(const Options& options, const std::string& out_dir, Report& report, std::string& error) {
  report = Report{};
  if (!(options.fps > 0) || !(options.segment_seconds > 0) || options.seconds < 0 || options.players > 1000) {
    error = "fps and segment length must be > 0, seconds >= 0, players <= 1000";
    return false;
  }
  if (!options.live && options.seconds == 0) {
    error = "a recording needs --seconds > 0";
    return false;
  }
  if (!make_directories(out_dir, error)) return false;
  const uint64_t per_segment = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(options.fps * options.segment_seconds)));
  const uint64_t total = options.seconds > 0 ? static_cast<uint64_t>(std::llround(options.seconds * options.fps)) : 0;
  Manifest manifest;
  manifest.type = options.live ? "live" : "recorded";
  manifest.fps = options.fps;
  manifest.endList = !options.live;
  if (options.live) manifest.stream = new_stream_id();  // a restarted simulator is a new stream
  if (options.live) {
    g_stop = 0;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
  }
  Match match(options);
  const auto start = std::chrono::steady_clock::now();
  uint64_t index = 0;
  while ((total == 0 || report.frames < total) && !g_stop) {
    const uint64_t count = total ? std::min(per_segment, total - report.frames) : per_segment;
    const RawSegment seg = match.simulate_segment(count);
    const std::string json = encode_segment(seg, options.zfp);
    const std::string uri = segment_uri(index);
    if (options.live) {  // publish at the wall-clock time the segment's last frame happens
      const auto due = start + std::chrono::duration<double>(double(report.frames + count) / options.fps);
      while (!g_stop && std::chrono::steady_clock::now() < due)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (g_stop) break;
    }
    if (!write_file_atomic(out_dir + "/" + uri, json, error)) return false;
    manifest.segments.push_back({uri, seg.startFrame, seg.endFrame});
    if (options.window > 0 && manifest.segments.size() > options.window) {
      // listed no more; files two windows old are removed (late readers may still fetch the rest)
      manifest.segments.erase(manifest.segments.begin());
      if (index >= 2ull * options.window) std::remove((out_dir + "/" + segment_uri(index - 2ull * options.window)).c_str());
    }
    report.frames += count;
    report.json_bytes += json.size();
    ++report.segments;
    ++index;
    if (options.live && !write_file_atomic(out_dir + "/manifest.json", manifest_json(manifest), error)) return false;
  }
  manifest.endList = true;  // the stream ended (length reached or stopped by a signal)
  if (options.live) {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  return write_file_atomic(out_dir + "/manifest.json", manifest_json(manifest), error);
}

}  // namespace sim
}  // namespace tools
}  // namespace rigstream
