// Benchmark (not a test): what decoding only `loc` saves against a full decode, natively, on the
// segments of a folder (default examples/data/recorded, made by tools/make-examples.sh). Both
// selections run in the same process, alternating round by round so machine load hits both alike;
// the figure is the median over rounds of the time to decode every file once.
//
// Usage: rigstream_bench_fields [DIR] [--rounds N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "rigstream/segment.h"

namespace {

using Clock = std::chrono::steady_clock;

std::vector<std::string> read_segments(const std::string& dir) {
  std::vector<std::filesystem::path> paths;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("seg-", 0) == 0 && entry.path().extension() == ".json") paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  std::vector<std::string> texts;
  for (const auto& path : paths) {
    std::ifstream in(path, std::ios::binary);
    texts.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return texts;
}

// Seconds to decode every text once with `decoder`; exits on a decode error.
double decode_all(rigstream::SegmentDecoder& decoder, const std::vector<std::string>& texts) {
  const auto start = Clock::now();
  for (const std::string& text : texts) {
    auto result = decoder.decode(reinterpret_cast<const uint8_t*>(text.data()), text.size());
    if (!result.ok()) {
      std::fprintf(stderr, "bench_fields: %s\n", result.error().to_string().c_str());
      std::exit(1);
    }
  }
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "examples/data/recorded";
  int rounds = 15;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--rounds" && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else {
      dir = arg;
    }
  }
  const std::vector<std::string> texts = read_segments(dir);
  if (texts.empty()) {
    std::fprintf(stderr, "bench_fields: no seg-*.json in %s (run tools/make-examples.sh)\n", dir.c_str());
    return 1;
  }
  size_t bytes = 0;
  for (const std::string& text : texts) bytes += text.size();
  rigstream::SegmentDecoder full, loc;
  loc.options().fields = rigstream::field_bit(rigstream::Field::loc);
  decode_all(full, texts);  // warm-up: page in the inputs, size the retained scratch
  decode_all(loc, texts);
  std::vector<double> full_times, loc_times;
  for (int r = 0; r < rounds; ++r) {
    full_times.push_back(decode_all(full, texts));
    loc_times.push_back(decode_all(loc, texts));
  }
  const double f = median(full_times), l = median(loc_times);
  std::printf("%zu segments, %.1f MB of JSON, %d rounds (median)\n", texts.size(), bytes / 1e6, rounds);
  std::printf("full decode      %8.2f ms  %7.1f MB/s\n", f * 1e3, bytes / f / 1e6);
  std::printf("fields: ['loc']  %8.2f ms  %7.1f MB/s\n", l * 1e3, bytes / l / 1e6);
  std::printf("loc-only speed-up: %.2fx\n", f / l);
  return 0;
}
