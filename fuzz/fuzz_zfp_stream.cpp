// fuzz/fuzz_zfp_stream.cpp — the zfp decoder on raw bytes, as a segment field would hand it over.
//
// The first byte picks the path: even = the bytes are a stream with a full zfp header
// (read_header then decode); odd = a header-less stream (the JSON "zfp" extension) whose type,
// value count and mode parameters come from the next bytes. Both decode entry points run.
// Invariants: errors carry documented codes, a decode never touches memory outside its input
// and output (ASan), decode_to_float and decode_to_double agree on success and on failure, and
// the scalar zfp kernel gives exactly what the default (SIMD) one gives.
#include <cmath>
#include <cstring>
#include <vector>

#include "fuzz_input.h"
#include "rigstream/zfp_decoder.h"

using namespace rigstream;

namespace {

constexpr uint64_t kMaxValues = 1u << 16;  // keeps one run fast; limits are tested elsewhere

zfp::Params chosen_params(fuzz::Input& in, zfp::ScalarType type) {
  switch (in.byte() % 4) {
    case 0: return zfp::rate_params(zfp::maxbits_for_rate(0.25 + in.range(0, 1000) / 8.0, 1, type));
    case 1: return zfp::precision_params(in.range(1, 64));
    case 2: return zfp::accuracy_params(zfp::minexp_for_tolerance(std::ldexp(1.0, int(in.range(0, 200)) - 150)));
    default: return zfp::reversible_params();
  }
}

Result<zfp::Header> chosen_header(fuzz::Input& in, const uint8_t*& stream, size_t& size) {
  if ((in.byte() & 1) == 0) {
    stream = in.rest();
    size = in.remaining();
    return zfp::read_header(stream, size, kMaxValues);
  }
  const zfp::ScalarType type = in.flag() ? zfp::ScalarType::float64 : zfp::ScalarType::float32;
  const uint64_t count = in.range(0, 4096);
  const zfp::Params params = chosen_params(in, type);
  stream = in.rest();
  size = in.remaining();
  return zfp::headerless(type, count, params);
}

bool same_value(float f, double d) {
  const float rounded = static_cast<float>(d);
  return std::memcmp(&f, &rounded, sizeof f) == 0 || (std::isnan(f) && std::isnan(rounded));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Input in(data, size);
  const uint8_t* stream = nullptr;
  size_t stream_size = 0;
  Result<zfp::Header> header = chosen_header(in, stream, stream_size);
  if (!header.ok()) {
    fuzz::require_documented(header.error());
    return 0;
  }
  const zfp::Header& h = header.value();
  const uint64_t count = h.value_count();
  fuzz::require(count <= kMaxValues || h.header_bits == 0, "read_header let a count past its cap");
  fuzz::require(h.dims >= 1 && h.dims <= 4, "header with a bad dimension count");
  std::vector<float> as_float(count);
  std::vector<double> as_double(count);
  const Error ef = zfp::decode_to_float(stream, stream_size, h, as_float.data(), count);
  const Error ed = zfp::decode_to_double(stream, stream_size, h, as_double.data(), count);
  fuzz::require(ef.code == ed.code, "float and double decoding disagree about the stream");
  {  // the scalar kernel must read hostile streams exactly as the default (SIMD) kernel does
    std::vector<float> scalar(count);
    const Error es = zfp::decode_to_float(stream, stream_size, h, scalar.data(), count, zfp::Kernel::scalar);
    fuzz::require(es.code == ef.code, "the scalar and default zfp kernels disagree about the stream");
    fuzz::require(es.code != ErrorCode::ok || count == 0 ||
                      std::memcmp(scalar.data(), as_float.data(), 4 * count) == 0,
                  "the scalar and default zfp kernels decode different floats");
  }
  if (ef.code != ErrorCode::ok) {
    fuzz::require_documented(ef);
    return 0;
  }
  for (uint64_t i = 0; i < count; ++i)
    fuzz::require(same_value(as_float[i], as_double[i]), "float decode is not the rounded double decode");
  // A wrong output size is API misuse, reported and never written.
  if (count > 0) {
    const Error wrong = zfp::decode_to_float(stream, stream_size, h, as_float.data(), count - 1);
    fuzz::require(wrong.code == ErrorCode::invalid_argument, "a short output was not rejected");
  }
  return 0;
}
