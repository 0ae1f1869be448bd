// Parsing and validating the zfp 1.0 stream header (ZFP_HEADER_FULL): 32 bits of magic, 52 bits
// of field metadata, then a 12-bit short or 64-bit long compression mode.
#include <cmath>
#include <string>

#include "rigstream/zfp_decoder.h"
#include "zfp/bit_reader.h"

namespace rigstream {
namespace zfp {
namespace {

constexpr uint32_t kCodecVersion = 5;  // zfp 1.0
constexpr uint32_t kMaxPrec = 64;
constexpr uint32_t kMinBits = 1;
constexpr uint32_t kMaxBits = 16658;
constexpr int32_t kMinExp = -1074;
constexpr uint32_t kShortModeBits = 12;
constexpr uint64_t kLongModeMarker = 0xfff;
// Short mode values: [0, 2048) fixed rate, [2048, 2176) fixed precision, 2176 reversible,
// (2176, 4094] fixed accuracy.
constexpr uint64_t kShortPrecisionBase = 2048;
constexpr uint64_t kShortReversible = 2048 + 128;
constexpr int64_t kShortAccuracyOffset = kShortReversible + 1 - kMinExp;  // value = minexp + this
constexpr int32_t kLongMinExpBias = 16495;

Error header_error(ErrorCode code, const std::string& message) {
  return make_error(code, "", message);
}

Mode classify(const Params& p) {
  if (p.minexp < kMinExp) return Mode::reversible;
  if (p.minbits == p.maxbits && p.maxprec >= kMaxPrec && p.minexp <= kMinExp) return Mode::fixed_rate;
  if (p.minbits <= kMinBits && p.maxbits >= kMaxBits) {
    if (p.maxprec < kMaxPrec && p.minexp <= kMinExp) return Mode::fixed_precision;
    if (p.maxprec >= kMaxPrec && p.minexp > kMinExp) return Mode::fixed_accuracy;
  }
  return Mode::expert;
}

// Reads the 12-bit short or 64-bit long mode field; validation waits until the caller knows
// the header was not cut short.
uint64_t read_mode_bits(BitReader& in) {
  const uint64_t short_mode = in.read_bits(kShortModeBits);
  if (short_mode != kLongModeMarker) return short_mode;
  return short_mode | (in.read_bits(64 - kShortModeBits) << kShortModeBits);
}

Result<Params> decode_mode(uint64_t mode) {
  const uint64_t short_mode = mode & kLongModeMarker;
  Params p;
  if (short_mode < kShortPrecisionBase) {
    p = rate_params(static_cast<uint32_t>(short_mode + 1));
  } else if (short_mode < kShortReversible) {
    const uint64_t prec = short_mode - kShortPrecisionBase + 1;
    if (prec > kMaxPrec) {
      return header_error(ErrorCode::zfp_bad_header,
                          "zfp header asks for precision " + std::to_string(prec) + " (at most 64)");
    }
    p = precision_params(static_cast<uint32_t>(prec));
  } else if (short_mode == kShortReversible) {
    p = reversible_params();
  } else if (short_mode < kLongModeMarker) {
    p = accuracy_params(static_cast<int32_t>(static_cast<int64_t>(short_mode) - kShortAccuracyOffset));
  } else {
    const uint64_t long_mode = mode >> kShortModeBits;
    p.minbits = static_cast<uint32_t>(long_mode & 0x7fff) + 1;
    p.maxbits = static_cast<uint32_t>((long_mode >> 15) & 0x7fff) + 1;
    p.maxprec = static_cast<uint32_t>((long_mode >> 30) & 0x7f) + 1;
    p.minexp = static_cast<int32_t>((long_mode >> 37) & 0x7fff) - kLongMinExpBias;
    if (p.minbits > p.maxbits) {
      return header_error(ErrorCode::zfp_bad_header,
                          "zfp header has minbits " + std::to_string(p.minbits) + " > maxbits " +
                              std::to_string(p.maxbits));
    }
    if (p.maxprec > kMaxPrec) {
      return header_error(ErrorCode::zfp_bad_header, "zfp header asks for precision " +
                                                         std::to_string(p.maxprec) + " (at most 64)");
    }
  }
  return p;
}

}  // namespace

const char* mode_name(Mode mode) noexcept {
  switch (mode) {
    case Mode::fixed_rate: return "fixed-rate";
    case Mode::fixed_precision: return "fixed-precision";
    case Mode::fixed_accuracy: return "fixed-accuracy";
    case Mode::reversible: return "reversible";
    case Mode::expert: return "expert";
  }
  return "unknown";
}

uint64_t Header::value_count() const {
  uint64_t count = 1;
  for (uint32_t d = 0; d < dims && d < 4; ++d) count *= size[d];
  return count;
}

uint64_t minimum_stream_bits(const Header& h) {
  uint64_t blocks = 1;
  for (uint32_t d = 0; d < h.dims && d < 4; ++d) blocks *= (h.size[d] + 3) / 4;  // <= 2^46
  const uint64_t per_block = h.params.minbits > 1 ? h.params.minbits : 1;      // <= 2^15
  return h.header_bits + blocks * per_block;
}

Error check_stream_size(const Header& h, size_t size) {
  const uint64_t need = minimum_stream_bits(h);
  if (need <= static_cast<uint64_t>(size) * 8) return Error{};
  return header_error(ErrorCode::zfp_truncated,
                      "zfp stream is truncated: " + std::to_string(size) + " bytes cannot hold " +
                          std::to_string(h.value_count()) + " values (at least " +
                          std::to_string((need + 7) / 8) + " bytes)");
}

Params rate_params(uint32_t maxbits) { return Params{maxbits, maxbits, kMaxPrec, kMinExp}; }
Params precision_params(uint32_t maxprec) { return Params{kMinBits, kMaxBits, maxprec, kMinExp}; }
Params accuracy_params(int32_t minexp) { return Params{kMinBits, kMaxBits, kMaxPrec, minexp}; }
Params reversible_params() { return Params{kMinBits, kMaxBits, kMaxPrec, kMinExp - 1}; }

int32_t minexp_for_tolerance(double tolerance) {
  if (!(tolerance > 0) || !std::isfinite(tolerance)) return kMinExp;
  int e = 0;
  std::frexp(tolerance, &e);  // tolerance = f * 2^e, 0.5 <= f < 1: the bit plane below is 2^(e-1)
  const int minexp = e - 1;
  return minexp < kMinExp ? kMinExp : minexp;
}

uint32_t maxbits_for_rate(double rate, uint32_t dims, ScalarType type) {
  const double values_per_block = std::ldexp(1.0, static_cast<int>(2 * dims));
  const double bits = std::floor(values_per_block * rate + 0.5);
  const uint32_t least = type == ScalarType::float32 ? 1 + 8 : 1 + 11;  // a bit plus an exponent
  if (!(bits >= least)) return least;
  return bits > kMaxBits ? kMaxBits : static_cast<uint32_t>(bits);
}

Header headerless(ScalarType type, uint64_t count, const Params& params) {
  Header h;
  h.type = type;
  h.dims = 1;
  h.size[0] = count;
  h.params = params;
  h.mode = classify(params);
  h.header_bits = 0;
  return h;
}

Result<Header> read_header(const uint8_t* data, size_t size, uint64_t max_values) {
  if (size < 4 || data[0] != 'z' || data[1] != 'f' || data[2] != 'p') {
    return header_error(ErrorCode::zfp_bad_magic, "not a zfp stream (no \"zfp\" magic)");
  }
  if (data[3] != kCodecVersion) {
    return header_error(ErrorCode::zfp_bad_header,
                        "zfp codec version " + std::to_string(data[3]) + " (only 5, zfp 1.0, is supported)");
  }
  BitReader in(data, size);
  in.skip(32);
  const uint64_t meta = in.read_bits(52);
  const uint64_t mode = read_mode_bits(in);
  if (in.past_end()) {
    return header_error(ErrorCode::zfp_truncated, "zfp stream ends inside its header (" +
                                                      std::to_string(size) + " bytes)");
  }
  Header h;
  const uint32_t scalar = static_cast<uint32_t>(meta & 3u);
  if (scalar < 2) {
    return header_error(ErrorCode::zfp_bad_header,
                        std::string("zfp field holds ") + (scalar == 0 ? "int32" : "int64") +
                            " values; rig fields must be float or double");
  }
  h.type = scalar == 2 ? ScalarType::float32 : ScalarType::float64;
  h.dims = static_cast<uint32_t>((meta >> 2) & 3u) + 1;
  const uint32_t size_bits = 48 / h.dims;
  const uint64_t size_mask = (uint64_t{1} << size_bits) - 1;
  for (uint32_t d = 0; d < h.dims; ++d) h.size[d] = ((meta >> (4 + d * size_bits)) & size_mask) + 1;

  Result<Params> params = decode_mode(mode);
  if (!params) return params.error();
  h.params = params.value();
  h.mode = classify(h.params);
  h.header_bits = static_cast<uint32_t>(in.position());

  const uint64_t count = h.value_count();  // at most 2^48: cannot overflow
  if (count > max_values) {
    return header_error(ErrorCode::limit_exceeded,
                        "zfp field declares " + std::to_string(count) + " values (limit " +
                            std::to_string(max_values) + ")");
  }
  return h;
}

}  // namespace zfp
}  // namespace rigstream
