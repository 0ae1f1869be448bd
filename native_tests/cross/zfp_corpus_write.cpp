// rigstream_zfp_corpus_write OUT [--float N] [--double N] [--seed S] [--flip-last-value]
// Writes N random float32 and float64 cases (native_tests/support/zfp_cases.h: every mode,
// shape and kind of values the differential tests use) compressed and decompressed by libzfp,
// for rigstream_zfp_corpus_check to hold another architecture's build to (zfp_corpus.h).
// Streams on which libzfp is no oracle of itself (degenerate expert budgets) are left out.
// --flip-last-value changes the lowest bit of the last value: a corpus the checker must refuse
// (the test that shows the check can fail).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "cross/zfp_corpus.h"
#include "support/zfp_cases.h"

namespace {

template <class T>
bool make_case(std::mt19937_64& rng, zfpcorpus::Case& out) {
  const auto shape = zfpcases::random_shape(rng);
  size_t count = 1;
  for (size_t n : shape) count *= n;
  const auto kind = static_cast<zfpcases::DataKind>(rng() % 8);
  const auto config = zfpcases::random_config(rng, sizeof(T) == 4);
  const auto values = zfpcases::make_values<T>(rng, count, kind);
  auto stream = oracle::compress(values, shape, config);
  size_t consumed = 0;
  const auto decoded = oracle::decompress<T>(stream, nullptr, &consumed);
  const auto header = rigstream::zfp::read_header(stream.data(), stream.size(), uint64_t{1} << 40);
  if (!header || consumed != stream.size() || !zfpcases::libzfp_is_oracle(header.value().params, sizeof(T) == 4))
    return false;
  out.is_float = sizeof(T) == 4;
  out.stream = std::move(stream);
  const auto* bytes = reinterpret_cast<const uint8_t*>(decoded.data());
  out.values.assign(bytes, bytes + decoded.size() * sizeof(T));
  return true;
}

template <class T>
void add_cases(std::mt19937_64& rng, long wanted, std::vector<zfpcorpus::Case>& cases) {
  for (long made = 0; made < wanted;) {
    zfpcorpus::Case c;
    if (make_case<T>(rng, c)) {
      cases.push_back(std::move(c));
      ++made;
    }
  }
}

int usage(const char* program) {
  std::fprintf(stderr, "usage: %s OUT [--float N] [--double N] [--seed S] [--flip-last-value]\n", program);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const char* out_path = nullptr;
  long floats = 3000, doubles = 2000;
  unsigned long long seed = 20261220;
  bool flip_last_value = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--float" && has_value) floats = std::strtol(argv[++i], nullptr, 10);
    else if (arg == "--double" && has_value) doubles = std::strtol(argv[++i], nullptr, 10);
    else if (arg == "--seed" && has_value) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (arg == "--flip-last-value") flip_last_value = true;
    else if (!out_path && arg[0] != '-') out_path = argv[i];
    else return usage(argv[0]);
  }
  if (!out_path || floats < 0 || doubles < 0) return usage(argv[0]);
  std::mt19937_64 rng(seed);
  std::vector<zfpcorpus::Case> cases;
  add_cases<float>(rng, floats, cases);
  add_cases<double>(rng, doubles, cases);
  if (flip_last_value && !cases.empty()) {
    auto& values = cases.back().values;
    values[values.size() - (cases.back().is_float ? 4 : 8)] ^= 1;  // little-endian: the lowest bit
  }
  const auto bytes = zfpcorpus::serialize(cases);
  std::FILE* f = std::fopen(out_path, "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() || std::fclose(f) != 0) {
    std::fprintf(stderr, "rigstream_zfp_corpus_write: cannot write %s\n", out_path);
    return 1;
  }
  std::printf("%zu cases (%ld float32, %ld float64), %zu bytes, seed %llu -> %s\n", cases.size(),
              floats, doubles, bytes.size(), seed, out_path);
  return 0;
}
