// rigstream_bench — decode throughput of rigstream's own zfp decoder (its default kernel, SIMD on
// x86-64, and its scalar kernel) against libzfp on the same streams, and of the whole segment
// decoder (JSON + base64 + zfp). Not a test: it prints tables.
//
// Data: match-like segments (10 s and 1 s at 30 fps) of 20-joint rigs whose quaternions are sums
// of sines, normalised, and whose root locations follow smooth paths; each field is a 2D float32
// zfp stream (components x frames). Each timing is the best of --runs runs; a run repeats its
// work until it lasts at least --min-ms milliseconds; the runs of the compared passes alternate.
#include <zfp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "encoder.h"
#include "rigstream/segment.h"
#include "rigstream/zfp_decoder.h"

namespace {

using rigstream::tools::RawRig;
using rigstream::tools::RawSegment;
using rigstream::tools::ZfpSettings;

struct Options {
  int rigs = 23;
  std::vector<int> frames = {300, 30};
  int runs = 7;
  double min_ms = 100;
};

// Smooth motion: per component a sum of three sines of random phase and frequency.
std::vector<float> smooth_curves(std::mt19937& rng, int components, int frames, float scale) {
  std::uniform_real_distribution<float> phase(0, 6.2832f), speed(0.01f, 0.15f);
  std::vector<float> out(static_cast<size_t>(components) * frames);
  for (int c = 0; c < components; ++c) {
    const float p[3] = {phase(rng), phase(rng), phase(rng)};
    const float w[3] = {speed(rng), 2.3f * speed(rng), 5.1f * speed(rng)};
    for (int f = 0; f < frames; ++f) {
      out[static_cast<size_t>(f) * components + c] =
          scale * (std::sin(w[0] * f + p[0]) + 0.4f * std::sin(w[1] * f + p[1]) +
                   0.1f * std::sin(w[2] * f + p[2]));
    }
  }
  return out;
}

RawSegment make_match(const Options& options, int frames) {
  std::mt19937 rng(2026);
  RawSegment segment;
  segment.startFrame = 1000;
  segment.endFrame = 1000 + frames - 1;
  for (int r = 0; r < options.rigs; ++r) {
    RawRig rig;
    rig.id = "player" + std::to_string(r);
    rig.type = "humanoid";
    rig.name = rig.id;
    rig.numRot = 20;
    rig.numOff = 4;
    rig.numLen = 20;
    rig.loc = smooth_curves(rng, 3, frames, 20);
    rig.boneRot = smooth_curves(rng, 80, frames, 1);
    for (size_t q = 0; q + 3 < rig.boneRot.size(); q += 4) {  // unit quaternions
      float* v = &rig.boneRot[q];
      const float norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
      for (int k = 0; k < 4; ++k) v[k] /= norm > 0 ? norm : 1;
    }
    rig.boneOff = smooth_curves(rng, 12, frames, 0.15f);
    rig.boneLen = smooth_curves(rng, 20, 1, 0.3f);
    for (float& len : rig.boneLen) len = 0.35f + 0.1f * len;
    segment.rigs.push_back(std::move(rig));
  }
  return segment;
}

struct Stream {
  std::vector<uint8_t> bytes;
  uint64_t values = 0;
};

// Every per-frame field of the match as a 2D stream (boneLen, one value per joint, is 1D).
std::vector<Stream> compress_match(const RawSegment& segment, ZfpSettings settings) {
  settings.layout = rigstream::tools::Layout::frames_2d;
  std::vector<Stream> streams;
  auto add = [&](const std::vector<float>& values, uint64_t components, uint64_t frames) {
    streams.push_back({rigstream::tools::compress_field(values.data(), values.size(), components,
                                                        frames, settings),
                       values.size()});
  };
  const uint64_t frames = static_cast<uint64_t>(segment.endFrame - segment.startFrame + 1);
  for (const RawRig& rig : segment.rigs) {
    add(rig.loc, 3, frames);
    add(rig.boneRot, 80, frames);
    add(rig.boneOff, 12, frames);
    add(rig.boneLen, 20, 1);
  }
  return streams;
}

// Seconds of one pass of `pass`, over a run of at least min_ms.
template <class Pass>
double run_seconds(const Options& options, Pass&& pass) {
  using clock = std::chrono::steady_clock;
  int passes = 0;
  const auto start = clock::now();
  double elapsed = 0;
  do {
    pass();
    ++passes;
    elapsed = std::chrono::duration<double>(clock::now() - start).count();
  } while (elapsed * 1000 < options.min_ms);
  return elapsed / passes;
}

// Best seconds per pass of each pass; their runs alternate so that a change of machine load
// between runs hits all alike.
std::vector<double> best_seconds(const Options& options, const std::vector<std::function<void()>>& passes) {
  std::vector<double> best(passes.size(), 1e300);
  for (int run = 0; run < options.runs; ++run)
    for (size_t i = 0; i < passes.size(); ++i) best[i] = std::min(best[i], run_seconds(options, passes[i]));
  return best;
}

bool ours_decode(const std::vector<Stream>& streams, std::vector<std::vector<float>>& out,
                 rigstream::zfp::Kernel kernel = rigstream::zfp::Kernel::automatic) {
  for (size_t i = 0; i < streams.size(); ++i) {
    const Stream& s = streams[i];
    auto header = rigstream::zfp::read_header(s.bytes.data(), s.bytes.size(), s.values);
    if (!header) return false;
    const rigstream::Error error = rigstream::zfp::decode_to_float(
        s.bytes.data(), s.bytes.size(), header.value(), out[i].data(), out[i].size(), kernel);
    if (error.code != rigstream::ErrorCode::ok) return false;
  }
  return true;
}

bool libzfp_decode(std::vector<Stream>& streams, std::vector<std::vector<float>>& out) {
  bool ok = true;
  zfp_stream* zfp = zfp_stream_open(nullptr);
  zfp_field* field = zfp_field_alloc();
  for (size_t i = 0; i < streams.size(); ++i) {
    bitstream* bits = stream_open(streams[i].bytes.data(), streams[i].bytes.size());
    zfp_stream_set_bit_stream(zfp, bits);
    zfp_stream_rewind(zfp);
    ok = ok && zfp_read_header(zfp, field, ZFP_HEADER_FULL) != 0;
    zfp_field_set_pointer(field, out[i].data());
    ok = ok && zfp_decompress(zfp, field) != 0;
    stream_close(bits);
  }
  zfp_field_free(field);
  zfp_stream_close(zfp);
  return ok;
}

struct Row {
  std::string name;
  uint64_t values = 0, compressed = 0;
  double ours = 0, scalar = 0, libzfp = 0;  // seconds per pass: default kernel, scalar kernel, libzfp
  bool identical = false;                   // both kernels give libzfp's bits
};

bool same_outputs(const std::vector<std::vector<float>>& a, const std::vector<std::vector<float>>& b) {
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(a[i].data(), b[i].data(), 4 * a[i].size()) != 0) return false;
  return true;
}

Row bench_streams(const Options& options, const std::string& name, const RawSegment& match,
                  const ZfpSettings& settings) {
  std::vector<Stream> streams = compress_match(match, settings);
  std::vector<std::vector<float>> ours(streams.size()), scalar(streams.size()), theirs(streams.size());
  Row row;
  row.name = name;
  for (size_t i = 0; i < streams.size(); ++i) {
    ours[i].resize(streams[i].values);
    scalar[i].resize(streams[i].values);
    theirs[i].resize(streams[i].values);
    row.values += streams[i].values;
    row.compressed += streams[i].bytes.size();
  }
  const auto scalar_kernel = rigstream::zfp::Kernel::scalar;
  row.identical = ours_decode(streams, ours) && ours_decode(streams, scalar, scalar_kernel) &&
                  libzfp_decode(streams, theirs) && same_outputs(ours, theirs) &&
                  same_outputs(scalar, theirs);
  const auto best = best_seconds(options, {[&] { ours_decode(streams, ours); },
                                           [&] { ours_decode(streams, scalar, scalar_kernel); },
                                           [&] { libzfp_decode(streams, theirs); }});
  row.ours = best[0];
  row.scalar = best[1];
  row.libzfp = best[2];
  return row;
}

struct SegmentRow {
  std::string name;
  uint64_t values = 0, json_bytes = 0;
  double fresh_seconds = 0;   // decode_segment: a new parser and input copy each call
  double reused_seconds = 0;  // one SegmentDecoder kept across calls, as a stream player does
  double zfp_ours = 0, zfp_libzfp = 0;  // its zfp streams alone, timed in the same alternation
  bool ok = false;
};

SegmentRow bench_segment(const Options& options, const std::string& name, const RawSegment& match,
                         ZfpSettings settings) {
  settings.layout = rigstream::tools::Layout::frames_2d;
  const std::string json = rigstream::tools::encode_segment(match, settings);
  SegmentRow row;
  row.name = name;
  row.json_bytes = json.size();
  const auto* bytes = reinterpret_cast<const uint8_t*>(json.data());
  auto first = rigstream::decode_segment(bytes, json.size());
  row.ok = first.ok();
  if (!row.ok) {
    std::fprintf(stderr, "rigstream_bench: %s\n", first.error().to_string().c_str());
    return row;
  }
  row.values = first.value().arena.size();
  rigstream::SegmentDecoder decoder;
  std::vector<Stream> streams = compress_match(match, settings);
  std::vector<std::vector<float>> ours(streams.size()), theirs(streams.size());
  for (size_t i = 0; i < streams.size(); ++i) ours[i].resize(streams[i].values), theirs[i].resize(streams[i].values);
  const auto best = best_seconds(options, {[&] { (void)rigstream::decode_segment(bytes, json.size()); },
                                           [&] { (void)decoder.decode(bytes, json.size()); },
                                           [&] { ours_decode(streams, ours); },
                                           [&] { libzfp_decode(streams, theirs); }});
  row.fresh_seconds = best[0];
  row.reused_seconds = best[1];
  row.zfp_ours = best[2];
  row.zfp_libzfp = best[3];
  return row;
}

// The Markdown rule under a table header: one run of dashes per column, of the given widths.
void print_rule(std::initializer_list<int> widths) {
  for (int width : widths) std::printf("|%s", std::string(static_cast<size_t>(width), '-').c_str());
  std::printf("|\n");
}

bool parse_args(int argc, char** argv, Options& options) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : nullptr;
    if (arg == "--rigs" && value) options.rigs = std::atoi(argv[++i]);
    else if (arg == "--frames" && value) options.frames = {std::atoi(argv[++i])};
    else if (arg == "--runs" && value) options.runs = std::atoi(argv[++i]);
    else if (arg == "--min-ms" && value) options.min_ms = std::atof(argv[++i]);
    else return false;
  }
  return options.rigs > 0 && options.frames[0] > 1 && options.runs > 0 && options.min_ms >= 0;
}

struct Config {
  std::string name;
  ZfpSettings settings;
  int frames = 0;
};

std::vector<Config> configs_of(const Options& options) {
  std::vector<Config> configs;
  for (int frames : options.frames) {
    const std::string suffix = ", " + std::to_string(frames) + " f";
    Config c;
    c.frames = frames;
    c.name = "acc 1e-4" + suffix;
    c.settings.tolerance = 1e-4;
    configs.push_back(c);
    c.name = "acc 1e-3" + suffix;
    c.settings.tolerance = 1e-3;
    configs.push_back(c);
    c = Config{};
    c.frames = frames;
    c.name = "rate 16" + suffix;
    c.settings.mode = rigstream::tools::ZfpMode::rate;
    c.settings.rate = 16;
    configs.push_back(c);
  }
  return configs;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (!parse_args(argc, argv, options)) {
    std::fprintf(stderr, "usage: rigstream_bench [--rigs N] [--frames N] [--runs N] [--min-ms MS]\n");
    return 2;
  }
  std::string sizes;
  for (int frames : options.frames) sizes += (sizes.empty() ? "" : " and ") + std::to_string(frames);
  std::printf("data: %d rigs x %s frames (20 joints: loc, boneRot, boneOff, boneLen), float32, "
              "2D layout; best of %d runs; default zfp kernel: %s\n\n", options.rigs, sizes.c_str(),
              options.runs, rigstream::zfp::kernel_name(rigstream::zfp::Kernel::automatic));
  const std::vector<Config> configs = configs_of(options);

  std::printf("zfp decode (values/s of float32 output): ours = default kernel, scalar = scalar kernel\n");
  std::printf("| %-18s | %7s | %6s | %13s | %13s | %13s | %11s | %13s | %9s |\n", "streams", "values",
              "bits/v", "ours values/s", "scalar vals/s", "libzfp vals/s", "ours/libzfp",
              "ours/scalar", "identical");
  print_rule({20, 9, 8, 15, 15, 15, 13, 15, 11});
  bool all_identical = true;
  for (const Config& config : configs) {
    const Row row = bench_streams(options, config.name, make_match(options, config.frames), config.settings);
    all_identical = all_identical && row.identical;
    const double values = static_cast<double>(row.values);
    std::printf("| %-18s | %7llu | %6.2f | %13.4g | %13.4g | %13.4g | %10.2fx | %12.2fx | %9s |\n",
                row.name.c_str(), static_cast<unsigned long long>(row.values),
                8.0 * static_cast<double>(row.compressed) / values, values / row.ours,
                values / row.scalar, values / row.libzfp, row.libzfp / row.ours,
                row.scalar / row.ours, row.identical ? "yes" : "NO");
  }

  // End to end with libzfp would need a segment decoder built on libzfp; its time is estimated
  // as ours minus our zfp time plus libzfp's on the same streams, all three timed in one
  // alternation (the segment's fields are these streams: same settings, same 2D layout).
  std::printf("\nend-to-end segment decode (JSON + base64 + zfp): fresh = decode_segment, "
              "reused = one SegmentDecoder;\nwith libzfp (est.) = reused - ours zfp + libzfp zfp\n");
  std::printf("| %-18s | %10s | %7s | %12s | %11s | %11s | %12s | %21s | %15s |\n", "segment",
              "JSON bytes", "values", "fresh vals/s", "fresh MB/s", "reused MB/s", "reused seg/s",
              "w/ libzfp (est.) MB/s", "ours/libzfp e2e");
  print_rule({20, 12, 9, 14, 13, 13, 14, 23, 16});
  bool all_ok = true;
  for (const Config& config : configs) {
    const SegmentRow row = bench_segment(options, config.name, make_match(options, config.frames), config.settings);
    all_ok = all_ok && row.ok;
    if (!row.ok) continue;
    const double with_libzfp = row.reused_seconds - row.zfp_ours + row.zfp_libzfp;
    std::printf("| %-18s | %10llu | %7llu | %12.4g | %11.1f | %11.1f | %12.1f | %21.1f | %15.2fx |\n",
                row.name.c_str(), static_cast<unsigned long long>(row.json_bytes),
                static_cast<unsigned long long>(row.values), row.values / row.fresh_seconds,
                row.json_bytes / row.fresh_seconds / 1e6, row.json_bytes / row.reused_seconds / 1e6,
                1.0 / row.reused_seconds, row.json_bytes / with_libzfp / 1e6,
                with_libzfp / row.reused_seconds);
  }
  return all_identical && all_ok ? 0 : 1;
}
