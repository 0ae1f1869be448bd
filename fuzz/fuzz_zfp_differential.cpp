// fuzz/fuzz_zfp_differential.cpp — our zfp decoder against libzfp on fields the fuzzer designs.
//
// The bytes choose the scalar type, 1-4 dimensions and their sizes, the mode and its parameters
// (rate, precision, accuracy, reversible or any expert set libzfp accepts) and the values (raw
// bit patterns from the input, NaNs and infinities included, or a smooth signal). libzfp
// compresses the field with a full header and decompresses it; our decoder must read the same
// header and give exactly libzfp's values, bit for bit (float fields through decode_to_float,
// float64 fields through decode_to_double, and decode_to_float as their C++ rounding), and the
// scalar kernel exactly what the default (SIMD) kernel gives.
//
// Expected errors: libzfp's encoder and decoder disagree about where some streams end: reversible
// ones with minbits > 1 (native_tests/test_zfp_decoder.cpp) and, found by this target, any whose
// maxbits is below a block's exponent header (docs/fuzzing.md). For those our decoder must report
// what libzfp's over- or under-read means (check_inconsistent).
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "../native_tests/support/zfp_oracle.h"
#include "fuzz_input.h"
#include "rigstream/zfp_decoder.h"

using namespace rigstream;
using oracle::ZfpConfig;

namespace {

std::vector<size_t> chosen_shape(fuzz::Input& in, uint32_t dims) {
  const uint32_t limit[] = {0, 300, 40, 13, 7};
  std::vector<size_t> shape(dims);
  for (auto& n : shape) n = 1 + in.byte() % limit[dims];
  return shape;
}

ZfpConfig chosen_config(fuzz::Input& in, uint32_t kind, bool is_float) {
  ZfpConfig c;
  switch (kind) {
    case 0: c.kind = ZfpConfig::Kind::rate; c.rate = (1 + in.u16() % 2048) / 32.0; break;
    case 1: c.kind = ZfpConfig::Kind::precision; c.precision = in.range(1, 64); break;
    case 2:
      c.kind = ZfpConfig::Kind::accuracy;
      c.tolerance = std::ldexp(1.0 + in.byte() / 256.0, int(in.range(0, 90)) - 70);
      break;
    case 3: c.kind = ZfpConfig::Kind::reversible; break;
    default:
      c.kind = ZfpConfig::Kind::expert;
      c.minbits = 1 + in.u16() % 600;
      c.maxbits = c.minbits + in.u16() % 3000;
      c.maxprec = in.range(1, 64);
      c.minexp = in.byte() % 8 == 0 ? -1075 : int32_t(in.range(0, 80)) - (is_float ? 60 : 70);
      break;
  }
  return c;
}

// Raw bit patterns taken from the input (cycled), or a smooth signal whose shape it sets.
template <class T>
std::vector<T> chosen_values(fuzz::Input& in, size_t count) {
  std::vector<T> v(count);
  const bool raw = in.flag();
  const double phase = in.byte() / 40.0, freq = (1 + in.byte()) / 256.0;
  const double scale = std::ldexp(1.0, int(in.range(0, 60)) - 30);
  const uint8_t* bytes = in.rest();
  const size_t available = in.remaining();
  for (size_t i = 0; i < count; ++i) {
    if (raw && available >= sizeof(T)) {
      const size_t at = (i * sizeof(T)) % (available - available % sizeof(T));
      std::memcpy(&v[i], bytes + at, sizeof(T));
    } else {
      v[i] = static_cast<T>(scale * std::sin(phase + freq * double(i)));
    }
  }
  return v;
}

// libzfp's own compress and decompress (the oracle), with room for its overruns: with tiny
// expert budgets its encoder writes past zfp_stream_maximum_size and its decoder reads past the
// stream's end (docs/fuzzing.md), so both buffers get a zeroed slack per block as large as a
// block can ever be (every bit plane of every value, plus the run-length bits). libzfp is not
// instrumented: a smaller slack let its overrun corrupt ASan's heap metadata unseen.
template <class T>
size_t slack_bytes(const std::vector<size_t>& shape) {
  size_t blocks = 1;
  for (size_t n : shape) blocks *= (n + 3) / 4;
  const size_t block_values = size_t{1} << (2 * shape.size());
  return 1024 + blocks * (2 * block_values * sizeof(T) + 16);
}

template <class T>
bool libzfp_compress(const std::vector<T>& values, const std::vector<size_t>& shape,
                     const ZfpConfig& config, std::vector<uint8_t>& out) {
  const zfp_type type = sizeof(T) == 4 ? zfp_type_float : zfp_type_double;
  zfp_field* field = oracle::make_field(type, const_cast<T*>(values.data()), shape);
  zfp_stream* zfp = zfp_stream_open(nullptr);
  bool ok = true;
  try {
    oracle::configure(zfp, config, type, static_cast<uint32_t>(shape.size()));
  } catch (const std::runtime_error&) {
    ok = false;  // libzfp rejected the parameter set: nothing to compare
  }
  if (ok) {
    out.assign(zfp_stream_maximum_size(zfp, field) + slack_bytes<T>(shape), 0);
    bitstream* stream = stream_open(out.data(), out.size());
    zfp_stream_set_bit_stream(zfp, stream);
    zfp_stream_rewind(zfp);
    ok = zfp_write_header(zfp, field, ZFP_HEADER_FULL) != 0;
    const size_t size = ok ? zfp_compress(zfp, field) : 0;
    ok = ok && size > 0;
    out.resize(size);
    stream_close(stream);
  }
  zfp_field_free(field);
  zfp_stream_close(zfp);
  return ok;
}

// libzfp's values and the number of bytes its decoder consumed.
template <class T>
std::vector<T> libzfp_decompress(const std::vector<uint8_t>& bytes, const std::vector<size_t>& shape,
                                 size_t& consumed) {
  std::vector<uint8_t> copy(bytes);
  copy.resize(copy.size() + slack_bytes<T>(shape), 0);
  bitstream* stream = stream_open(copy.data(), copy.size());
  zfp_stream* zfp = zfp_stream_open(stream);
  zfp_field* field = zfp_field_alloc();
  fuzz::require(zfp_read_header(zfp, field, ZFP_HEADER_FULL) != 0, "libzfp cannot read its own header");
  std::vector<T> out(zfp_field_size(field, nullptr));
  zfp_field_set_pointer(field, out.data());
  consumed = zfp_decompress(zfp, field);
  fuzz::require(consumed > 0, "libzfp cannot decompress its own stream");
  zfp_field_free(field);
  zfp_stream_close(zfp);
  stream_close(stream);
  return out;
}

template <class T>
bool same_bits(T a, T b) { return std::memcmp(&a, &b, sizeof(T)) == 0; }

// libzfp's decoder read `consumed` bytes of a stream its encoder wrote with another length.
// Only streams with the budgets below may do that (see the file comment). Reading past the end, libzfp
// used bytes that are not the stream's: ours must say zfp_truncated. Stopping short, it left
// bytes unread: ours must say zfp_trailing_data on the whole stream (or accept it when the unread
// bytes are zero padding of the final 64-bit word).
template <class T>
void check_inconsistent(const std::vector<uint8_t>& stream, const zfp::Header& h, size_t consumed,
                        const Error& ed, const Error& ef, const std::vector<T>& expected) {
  // The budgets where libzfp disagrees with itself: reversible with minbits > 1 (the native
  // test's case), and maxbits below the 1 + 8 (float) or 1 + 11 (double) bits of a block's
  // exponent header, which libzfp's encoder writes anyway. Rate mode never gets there (libzfp
  // clamps its maxbits to at least that header).
  const uint32_t header_bits = h.type == zfp::ScalarType::float32 ? 9 : 12;
  const bool expert_budget = (h.mode == zfp::Mode::reversible && h.params.minbits > 1) ||
                             h.params.maxbits < header_bits;
  const std::string detail = "libzfp read " + std::to_string(consumed) + " of " +
                             std::to_string(stream.size()) + " bytes; ours: " + ed.message;
  fuzz::require(expert_budget, "libzfp over- or under-reads a stream with an ordinary budget:", detail.c_str());
  // Unread bytes that are zero padding inside the final 64-bit word are accepted (a 64-bit-word
  // libzfp pads so).
  bool padding = consumed < stream.size() && stream.size() <= (consumed + 7) / 8 * 8;
  for (size_t i = consumed; padding && i < stream.size(); ++i) padding = stream[i] == 0;
  const ErrorCode want = padding ? ErrorCode::ok
                         : consumed > stream.size() ? ErrorCode::zfp_truncated
                                                    : ErrorCode::zfp_trailing_data;
  fuzz::require(ed.code == want && ef.code == want, "wrong error for libzfp's inconsistent stream",
                detail.c_str());
  // Not checked (open question, docs/fuzzing.md): on some of these degenerate streams the
  // values of libzfp's short read differ from ours decoding the same bytes. libzfp's encoder
  // and decoder already disagree there, so it is no oracle for them.
  (void)expected;
}

// The default kernel (SIMD on x86-64) decoded the stream; the scalar one must give the same
// errors and the same bits, so every stream of this target runs through both.
void check_scalar_kernel_agrees(const uint8_t* stream, size_t size, const zfp::Header& h, const Error& ed,
                                const Error& ef, const std::vector<double>& ours, const std::vector<float>& ours_f) {
  std::vector<double> scalar(ours.size());
  std::vector<float> scalar_f(ours.size());
  const Error sd = zfp::decode_to_double(stream, size, h, scalar.data(), scalar.size(), zfp::Kernel::scalar);
  const Error sf = zfp::decode_to_float(stream, size, h, scalar_f.data(), scalar_f.size(), zfp::Kernel::scalar);
  fuzz::require(sd.code == ed.code && sf.code == ef.code, "the scalar and default zfp kernels disagree on an error");
  if (ed.code == ErrorCode::ok)
    fuzz::require(std::memcmp(scalar.data(), ours.data(), 8 * ours.size()) == 0, "scalar kernel's doubles differ");
  if (ef.code == ErrorCode::ok)
    fuzz::require(std::memcmp(scalar_f.data(), ours_f.data(), 4 * ours_f.size()) == 0, "scalar kernel's floats differ");
}

template <class T>
void check_field(const std::vector<T>& values, const std::vector<size_t>& shape, const ZfpConfig& config) {
  std::vector<uint8_t> stream;
  if (!libzfp_compress(values, shape, config, stream)) return;
  size_t consumed = 0;
  const std::vector<T> expected = libzfp_decompress<T>(stream, shape, consumed);

  Result<zfp::Header> header = zfp::read_header(stream.data(), stream.size(), uint64_t{1} << 40);
  fuzz::require(header.ok(), "read_header failed on a libzfp stream", header.error().message.c_str());
  const zfp::Header& h = header.value();
  fuzz::require(h.dims == shape.size(), "dimension count differs from libzfp's");
  fuzz::require((h.type == zfp::ScalarType::float32) == (sizeof(T) == 4), "scalar type differs");
  for (size_t d = 0; d < shape.size(); ++d) fuzz::require(h.size[d] == shape[d], "size differs");

  const size_t count = expected.size();
  std::vector<double> ours(count);
  std::vector<float> ours_f(count);
  const Error ed = zfp::decode_to_double(stream.data(), stream.size(), h, ours.data(), count);
  const Error ef = zfp::decode_to_float(stream.data(), stream.size(), h, ours_f.data(), count);
  check_scalar_kernel_agrees(stream.data(), stream.size(), h, ed, ef, ours, ours_f);
  if (consumed != stream.size()) {
    check_inconsistent(stream, h, consumed, ed, ef, expected);
    return;
  }
  // On the degenerate budgets libzfp's decoder misreads its encoder's blocks even when it
  // happens to stop exactly at the end (e.g. -0 read back as +0): no oracle there.
  const uint32_t exponent_header = h.type == zfp::ScalarType::float32 ? 9 : 12;
  if ((h.mode == zfp::Mode::reversible && h.params.minbits > 1) || h.params.maxbits < exponent_header)
    return;
  fuzz::require(ed.code == ErrorCode::ok, "decode_to_double failed", ed.message.c_str());
  fuzz::require(ef.code == ErrorCode::ok, "decode_to_float failed", ef.message.c_str());
  for (size_t i = 0; i < count; ++i) {
    if (sizeof(T) == 8) fuzz::require(same_bits(ours[i], double(expected[i])), "double value differs from libzfp");
    fuzz::require(same_bits(ours_f[i], static_cast<float>(expected[i])), "float value differs from libzfp");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Input in(data, size);
  const uint8_t choice = in.byte();
  const bool is_float = (choice & 1) == 0;
  const uint32_t dims = 1 + (choice >> 1) % 4;
  const uint32_t kind = (choice >> 3) % 5;
  const std::vector<size_t> shape = chosen_shape(in, dims);
  const ZfpConfig config = chosen_config(in, kind, is_float);
  size_t count = 1;
  for (size_t n : shape) count *= n;
  if (is_float)
    check_field(chosen_values<float>(in, count), shape, config);
  else
    check_field(chosen_values<double>(in, count), shape, config);
  return 0;
}
