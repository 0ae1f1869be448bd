// rigstream_bench_metrics — what motion metrics (rigstream/metrics.h) cost next to decoding the
// same segments natively. Not a test: it prints the timings and the ratio.
//
// Data: the `rigstream simulate` match (22 players + ball, 20-joint humanoids with loc, boneRot,
// boneOff, boneLen; fixed accuracy 1e-4 as the simulator writes them), made segment by segment
// in memory so a 90-minute match never has to sit on disk or in RAM. Each segment is decoded
// with one SegmentDecoder (timed), then fed to one MotionMetrics (timed); making and encoding
// the segment is not timed. The best of --runs passes over the same encoded segment texts is
// kept for both, so a change of machine load affects both alike.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "encoder.h"
#include "rigstream/metrics.h"
#include "rigstream/segment.h"
#include "simulate.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  double minutes = 90;
  double segment_seconds = 1;
  uint32_t players = 22;
  int runs = 3;
  uint32_t keep = 600;  // segments kept in memory between runs (the rest re-simulated)
};

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string name = argv[i];
    const double value = std::atof(argv[i + 1]);
    if (name == "--minutes") o.minutes = value;
    else if (name == "--segment-seconds") o.segment_seconds = value;
    else if (name == "--players") o.players = static_cast<uint32_t>(value);
    else if (name == "--runs") o.runs = std::max(1, static_cast<int>(value));
    else return false;
  }
  return (argc % 2) == 1 && o.minutes > 0 && o.segment_seconds > 0;
}

struct Totals {
  double decode = 0, metrics = 0;
  uint64_t segments = 0, bytes = 0;
};

// One pass over the segment texts: decode each (timed), feed it (timed).
bool pass(const std::vector<std::string>& texts, Totals& totals, rigstream::MotionMetrics& metrics) {
  rigstream::SegmentDecoder decoder;
  for (const std::string& text : texts) {
    const auto t0 = Clock::now();
    auto segment = decoder.decode(reinterpret_cast<const uint8_t*>(text.data()), text.size());
    totals.decode += seconds_since(t0);
    if (!segment) {
      std::fprintf(stderr, "decode failed: %s\n", segment.error().to_string().c_str());
      return false;
    }
    const auto t1 = Clock::now();
    const rigstream::Error error = metrics.add(segment.value());
    totals.metrics += seconds_since(t1);
    if (error.code != rigstream::ErrorCode::ok) {
      std::fprintf(stderr, "metrics failed: %s\n", error.to_string().c_str());
      return false;
    }
    ++totals.segments;
    totals.bytes += text.size();
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    std::fprintf(stderr, "usage: rigstream_bench_metrics [--minutes M] [--segment-seconds S] "
                         "[--players N] [--runs N]\n");
    return 2;
  }
  rigstream::tools::sim::Options sim;
  sim.players = o.players;
  sim.segment_seconds = o.segment_seconds;
  rigstream::tools::sim::Match match(sim);
  const uint64_t per_segment = static_cast<uint64_t>(o.segment_seconds * sim.fps + 0.5);
  const uint64_t total_frames = static_cast<uint64_t>(o.minutes * 60 * sim.fps + 0.5);

  // The match is made in chunks of `keep` segments; each chunk is timed --runs times and the
  // best pass counts. Metrics of the best pass are continued across chunks, so the last
  // MotionMetrics has seen the whole match once.
  Totals best_total;
  rigstream::MotionMetrics metrics;
  std::vector<std::string> texts;
  for (uint64_t frame = 0; frame < total_frames;) {
    texts.clear();
    for (uint32_t k = 0; k < o.keep && frame < total_frames; ++k) {
      const uint64_t count = std::min(per_segment, total_frames - frame);
      texts.push_back(rigstream::tools::encode_segment(match.simulate_segment(count), sim.zfp));
      frame += count;
    }
    Totals best;
    for (int run = 0; run < o.runs; ++run) {
      // Earlier runs feed a fresh MotionMetrics (the same work: every rig continues a track
      // after the first segment); the last run continues the whole-match one.
      Totals totals;
      rigstream::MotionMetrics fresh;
      if (!pass(texts, totals, run + 1 == o.runs ? metrics : fresh)) return 1;
      if (run == 0 || totals.decode < best.decode) best.decode = totals.decode;
      if (run == 0 || totals.metrics < best.metrics) best.metrics = totals.metrics;
      best.segments = totals.segments;
      best.bytes = totals.bytes;
    }
    best_total.decode += best.decode;
    best_total.metrics += best.metrics;
    best_total.segments += best.segments;
    best_total.bytes += best.bytes;
  }
  const double ratio = best_total.metrics / best_total.decode;
  std::printf("match: %.0f min, %u players + ball, %.0f fps, %llu segments of %llu frames, %.1f MB of JSON\n",
              o.minutes, o.players, sim.fps, static_cast<unsigned long long>(best_total.segments),
              static_cast<unsigned long long>(per_segment), static_cast<double>(best_total.bytes) / 1e6);
  std::printf("decode (SegmentDecoder): %.3f s   metrics (MotionMetrics::add): %.3f s   best of %d\n",
              best_total.decode, best_total.metrics, o.runs);
  std::printf("metrics / decode: %.2f %%\n", 100 * ratio);
  const rigstream::RigMetrics& r = metrics.rig(0);
  std::printf("check: %llu frames, %zu rigs; %s ran %.0f m, top speed %.2f m/s\n",
              static_cast<unsigned long long>(metrics.frames()), metrics.rig_count(), r.id.c_str(),
              r.distance, r.top_speed);
  return 0;
}
