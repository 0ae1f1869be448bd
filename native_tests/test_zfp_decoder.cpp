// The zfp decoder against libzfp itself: thousands of random fields, every mode, both scalar
// types, 1-4 dimensions, awkward sizes and awkward values, compared bit for bit; then the
// hostile-input contract (truncation, trailing bytes, corrupt headers).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "rigstream/zfp_decoder.h"
#include "support/zfp_cases.h"
#include "support/zfp_oracle.h"

using namespace rigstream;
using oracle::ZfpConfig;

namespace {

using namespace zfpcases;

int inconsistent_cases = 0;  // streams on which libzfp is no oracle (degenerate expert budgets)

template <class T>
std::string hex_bits(T v) {
  uint64_t u = 0;
  std::memcpy(&u, &v, sizeof(T));
  char text[24];
  std::snprintf(text, sizeof text, "0x%llx", static_cast<unsigned long long>(u));
  return text;
}

template <class T>
bool same_bits(T a, T b) { return std::memcmp(&a, &b, sizeof(T)) == 0; }

// Encodes with libzfp, decodes with both; returns "" when equal, else a description.
template <class T>
std::string differential_case(std::mt19937_64& rng, zfp::Kernel kernel) {
  const auto shape = random_shape(rng);
  size_t count = 1;
  for (size_t n : shape) count *= n;
  const auto kind = static_cast<DataKind>(rng() % 8);
  const ZfpConfig config = random_config(rng, sizeof(T) == 4);
  const auto values = make_values<T>(rng, count, kind);
  const auto stream = oracle::compress(values, shape, config);
  std::vector<size_t> oracle_shape;
  size_t consumed = 0;
  const auto expected = oracle::decompress<T>(stream, &oracle_shape, &consumed);
  const std::string what = std::string(zfp::kernel_name(kernel)) + " kernel, " +
                           (sizeof(T) == 4 ? "float " : "double ") + shape_text(shape) +
                           " " + oracle::describe(config) + " kind " + std::to_string(int(kind));

  auto header = zfp::read_header(stream.data(), stream.size(), uint64_t{1} << 40);
  if (!header) return what + ": read_header failed: " + header.error().message;
  const auto& h = header.value();
  if (h.dims != shape.size() || (h.type == zfp::ScalarType::float32) != (sizeof(T) == 4))
    return what + ": header shape or type differs";
  for (size_t d = 0; d < shape.size(); ++d)
    if (h.size[d] != oracle_shape[d]) return what + ": header size differs";

  std::vector<double> ours(count);
  Error e = zfp::decode_to_double(stream.data(), stream.size(), h, ours.data(), count, kernel);
  if (consumed != stream.size()) {
    // libzfp's own encoder and decoder disagree about where this stream ends: its decoder
    // reads past the end, or stops before it. Seen only with expert parameters: reversible
    // blocks with minbits > 1 (padded differently on each side) and maxbits below a block's
    // exponent header (the encoder then overruns maxbits). A bounds-checked decoder must report
    // exactly what the short or long read means.
    ++inconsistent_cases;
    // unread zero padding inside the final 64-bit word is accepted (a 64-bit-word libzfp pads so)
    bool padding = consumed < stream.size() && stream.size() <= (consumed + 7) / 8 * 8;
    for (size_t i = consumed; padding && i < stream.size(); ++i) padding = stream[i] == 0;
    const ErrorCode want = padding ? ErrorCode::ok
                           : consumed > stream.size() ? ErrorCode::zfp_truncated
                                                      : ErrorCode::zfp_trailing_data;
    if (libzfp_is_oracle(h.params, sizeof(T) == 4)) return what + ": libzfp is inconsistent on an ordinary stream";
    if (e.code != want) return what + ": libzfp consumed " + std::to_string(consumed) + " of " +
                               std::to_string(stream.size()) + " bytes, we said: " + e.message;
    return "";
  }
  // On these degenerate expert budgets libzfp misreads its own blocks even when it happens to
  // stop exactly at the end (e.g. -0 read back as +0): it is no oracle there.
  if (!libzfp_is_oracle(h.params, sizeof(T) == 4)) {
    ++inconsistent_cases;
    return "";
  }
  if (e.code != ErrorCode::ok) return what + ": decode failed: " + e.message;
  std::vector<float> ours_f(count);
  e = zfp::decode_to_float(stream.data(), stream.size(), h, ours_f.data(), count, kernel);
  if (e.code != ErrorCode::ok) return what + ": decode_to_float failed: " + e.message;
  // float fields: decode_to_float must reproduce every bit (signalling NaNs included);
  // float64 fields: decode_to_double every bit, and decode_to_float the C++ rounding of it.
  for (size_t i = 0; i < count; ++i) {
    const bool exact = sizeof(T) == 4 ? same_bits(ours_f[i], static_cast<float>(expected[i]))
                                      : same_bits(ours[i], static_cast<double>(expected[i]));
    if (!exact || !same_bits(ours_f[i], static_cast<float>(expected[i]))) {
      const T mine = static_cast<T>(ours[i]);
      return what + ": value " + std::to_string(i) + " is " + hex_bits(mine) + ", libzfp gives " +
             hex_bits(expected[i]) + " (as float: " + hex_bits(ours_f[i]) + ")";
    }
  }
  return "";
}

std::vector<uint8_t> sample_stream(ZfpConfig::Kind kind = ZfpConfig::Kind::accuracy) {
  std::mt19937_64 rng(7);
  ZfpConfig c;
  c.kind = kind;
  return oracle::compress(make_values<float>(rng, 3 * 61, DataKind::smooth), {3, 61}, c);
}

// The kernels a native build holds: both on x86-64 (SSE2 is its baseline) and AArch64 (NEON).
std::vector<zfp::Kernel> native_kernels() {
  std::vector<zfp::Kernel> kernels{zfp::Kernel::scalar};
  if (zfp::kernel_available(zfp::Kernel::simd)) kernels.push_back(zfp::Kernel::simd);
  return kernels;
}

// Decodes with every kernel: they must agree on the error and on every output bit.
Error decode_all(const std::vector<uint8_t>& s) {
  auto h = zfp::read_header(s.data(), s.size(), 1u << 20);
  if (!h) return h.error();
  std::vector<float> first(h.value().value_count()), out(first.size());
  const Error e = zfp::decode_to_float(s.data(), s.size(), h.value(), first.data(), first.size(),
                                       zfp::Kernel::scalar);
  for (const zfp::Kernel kernel : native_kernels()) {
    const Error other = zfp::decode_to_float(s.data(), s.size(), h.value(), out.data(), out.size(), kernel);
    REQUIRE(other.code == e.code);
    if (e.code == ErrorCode::ok) REQUIRE(std::memcmp(first.data(), out.data(), out.size() * sizeof(float)) == 0);
  }
  return e;
}

}  // namespace

TEST_CASE("native builds hold the scalar and the SIMD zfp kernel", "[zfp][kernel]") {
  CHECK(zfp::kernel_available(zfp::Kernel::scalar));
#if defined(__x86_64__) || defined(__aarch64__)
  CHECK(zfp::kernel_available(zfp::Kernel::simd));
#endif
  CHECK(std::string(zfp::kernel_name(zfp::Kernel::scalar)) == "scalar");
#if defined(RIGSTREAM_ZFP_SCALAR)
  CHECK(std::string(zfp::kernel_name(zfp::Kernel::automatic)) == "scalar");
#elif defined(__x86_64__)
  CHECK(std::string(zfp::kernel_name(zfp::Kernel::automatic)) == "sse2");
#endif
}

TEST_CASE("zfp decoder matches libzfp bit for bit on random float32 fields", "[zfp][differential]") {
  for (const zfp::Kernel kernel : native_kernels()) {
    std::mt19937_64 rng(20261213);
    inconsistent_cases = 0;
    for (int i = 0; i < 6000; ++i) {
      const std::string failure = differential_case<float>(rng, kernel);
      INFO("case " << i);
      REQUIRE(failure == "");
    }
    WARN(inconsistent_cases << " of 6000 streams had degenerate expert budgets on which libzfp is no oracle");
    CHECK(inconsistent_cases < 600);
  }
}

TEST_CASE("zfp decoder matches libzfp bit for bit on random float64 fields", "[zfp][differential]") {
  for (const zfp::Kernel kernel : native_kernels()) {
    std::mt19937_64 rng(4242);
    inconsistent_cases = 0;
    for (int i = 0; i < 4000; ++i) {
      const std::string failure = differential_case<double>(rng, kernel);
      INFO("case " << i);
      REQUIRE(failure == "");
    }
    WARN(inconsistent_cases << " of 4000 streams had degenerate expert budgets on which libzfp is no oracle");
    CHECK(inconsistent_cases < 400);
  }
}

TEST_CASE("zfp decoder reads the mode of every short-form header like libzfp writes it", "[zfp][header]") {
  struct Case { ZfpConfig config; zfp::Mode mode; };
  std::vector<Case> cases;
  ZfpConfig c;
  c.kind = ZfpConfig::Kind::rate; c.rate = 16; cases.push_back({c, zfp::Mode::fixed_rate});
  c.kind = ZfpConfig::Kind::precision; c.precision = 17; cases.push_back({c, zfp::Mode::fixed_precision});
  c.kind = ZfpConfig::Kind::accuracy; c.tolerance = 1e-3; cases.push_back({c, zfp::Mode::fixed_accuracy});
  c.kind = ZfpConfig::Kind::reversible; cases.push_back({c, zfp::Mode::reversible});
  c.kind = ZfpConfig::Kind::expert; c.minbits = 5; c.maxbits = 300; c.maxprec = 30; c.minexp = -20;
  cases.push_back({c, zfp::Mode::expert});
  std::mt19937_64 rng(1);
  const auto values = make_values<float>(rng, 40, DataKind::smooth);
  for (const auto& k : cases) {
    const auto s = oracle::compress(values, {40}, k.config);
    auto h = zfp::read_header(s.data(), s.size(), 1000);
    REQUIRE(h.ok());
    CHECK(h.value().mode == k.mode);
  }
  auto h = zfp::read_header(oracle::compress(values, {40}, cases[2].config).data(), 16, 1000);
  REQUIRE(h.ok());
  CHECK(h.value().params.minexp == zfp::minexp_for_tolerance(1e-3));
  CHECK(zfp::maxbits_for_rate(16, 2, zfp::ScalarType::float32) == 256);
}

TEST_CASE("every prefix of a valid zfp stream is rejected", "[zfp][hostile]") {
  for (auto kind : {ZfpConfig::Kind::accuracy, ZfpConfig::Kind::rate, ZfpConfig::Kind::reversible}) {
    const auto s = sample_stream(kind);
    for (size_t n = 0; n < s.size(); ++n) {
      std::vector<uint8_t> prefix(s.begin(), s.begin() + long(n));  // exact-size copy: ASan sees overreads
      const Error e = decode_all(prefix);
      INFO("prefix " << n << " of " << s.size());
      REQUIRE(e.code != ErrorCode::ok);
      if (n < 4) CHECK(e.code == ErrorCode::zfp_bad_magic);
      else CHECK(e.code == ErrorCode::zfp_truncated);
    }
    CHECK(decode_all(s).code == ErrorCode::ok);
  }
}

TEST_CASE("bytes after the final stream word are rejected", "[zfp][hostile]") {
  const auto s = sample_stream();
  for (size_t extra : {1, 7, 8, 64}) {
    auto longer = s;
    longer.resize(s.size() + extra, 0x5a);
    CHECK(decode_all(longer).code == ErrorCode::zfp_trailing_data);
  }
  // zero padding up to the next 64-bit boundary is what a 64-bit-word libzfp build writes
  auto padded = s;
  padded.resize((s.size() + 7) / 8 * 8, 0);
  CHECK(decode_all(padded).code == ErrorCode::ok);
  padded.resize(padded.size() + 8, 0);
  CHECK(decode_all(padded).code == ErrorCode::zfp_trailing_data);
}

TEST_CASE("corrupt zfp header fields are rejected with their own codes", "[zfp][hostile]") {
  const auto s = sample_stream();
  auto with = [&](auto mutate) { auto c = s; mutate(c); return c; };
  auto header_code = [](const std::vector<uint8_t>& c, uint64_t max = 1u << 20) {
    auto h = zfp::read_header(c.data(), c.size(), max);
    return h ? ErrorCode::ok : h.error().code;
  };
  CHECK(header_code(with([](auto& c) { c[0] = 'Z'; })) == ErrorCode::zfp_bad_magic);
  CHECK(header_code(with([](auto& c) { c[3] = 4; })) == ErrorCode::zfp_bad_header);  // codec version
  // scalar type lives in bits 32-33: 0 = int32, 1 = int64
  CHECK(header_code(with([](auto& c) { c[4] = uint8_t(c[4] & ~3u); })) == ErrorCode::zfp_bad_header);
  CHECK(header_code(with([](auto& c) { c[4] = uint8_t((c[4] & ~3u) | 1u); })) == ErrorCode::zfp_bad_header);
  CHECK(header_code(s, 3 * 61 - 1) == ErrorCode::limit_exceeded);
  CHECK(header_code(s, 3 * 61) == ErrorCode::ok);
  // short mode field (bits 84-95): 2048 + 100 asks for precision 101
  auto bad_precision = with([](auto& c) {
    uint64_t bits = 0;
    std::memcpy(&bits, c.data() + 8, 4);
    const uint64_t mode = 2048 + 100;
    bits = (bits & ~(uint64_t{0xfff} << 20)) | (mode << 20);
    std::memcpy(c.data() + 8, &bits, 4);
  });
  CHECK(header_code(bad_precision) == ErrorCode::zfp_bad_header);
}

TEST_CASE("random corruption of zfp streams never crashes and is reported or decoded", "[zfp][hostile]") {
  std::mt19937_64 rng(99);
  const auto base = sample_stream(ZfpConfig::Kind::precision);
  int rejected = 0;
  for (int i = 0; i < 3000; ++i) {
    auto c = base;
    const int flips = 1 + int(rng() % 4);
    for (int f = 0; f < flips; ++f) c[rng() % c.size()] ^= uint8_t(1u << (rng() % 8));
    if (rng() % 4 == 0) c.resize(rng() % c.size());
    const Error e = decode_all(c);
    if (e.code != ErrorCode::ok) ++rejected;
  }
  CHECK(rejected > 0);
}

TEST_CASE("header-less streams decode with parameters given out of band", "[zfp]") {
  std::mt19937_64 rng(5);
  const auto values = make_values<float>(rng, 50, DataKind::smooth);
  ZfpConfig c;
  c.kind = ZfpConfig::Kind::accuracy;
  c.tolerance = 1e-4;
  const auto with_header = oracle::compress(values, {50}, c);
  const auto expected = oracle::decompress<float>(with_header);
  // re-encode the same field without a header
  zfp_field* field = zfp_field_1d(const_cast<float*>(values.data()), zfp_type_float, 50);
  zfp_stream* zfp = zfp_stream_open(nullptr);
  zfp_stream_set_accuracy(zfp, 1e-4);
  std::vector<uint8_t> buf(zfp_stream_maximum_size(zfp, field));
  bitstream* bs = stream_open(buf.data(), buf.size());
  zfp_stream_set_bit_stream(zfp, bs);
  buf.resize(zfp_compress(zfp, field));
  zfp_field_free(field);
  zfp_stream_close(zfp);
  stream_close(bs);

  const auto h = zfp::headerless(zfp::ScalarType::float32, 50,
                                 zfp::accuracy_params(zfp::minexp_for_tolerance(1e-4)));
  std::vector<float> out(50);
  REQUIRE(zfp::decode_to_float(buf.data(), buf.size(), h, out.data(), 50).code == ErrorCode::ok);
  CHECK(std::memcmp(out.data(), expected.data(), 50 * sizeof(float)) == 0);
  CHECK(zfp::decode_to_float(buf.data(), buf.size(), h, out.data(), 49).code == ErrorCode::invalid_argument);
}
