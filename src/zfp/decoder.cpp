// Decoding the blocks of a zfp stream into a contiguous array (x fastest), block by block in
// zfp's raster order, with partial blocks at the edges.
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

#include "rigstream/zfp_decoder.h"
#include "zfp/bit_reader.h"
#include "zfp/block_codec.h"

namespace rigstream {
namespace zfp {
namespace {

// Bits a block may still use after `used` bits: libzfp computes this in unsigned arithmetic, so a
// budget smaller than the block header wraps to "unlimited"; keeping that keeps bit-exactness.
inline uint32_t remaining(uint32_t budget, uint32_t used) { return budget - used; }

// 2^e exactly as std::ldexp(1, e) gives it (a normal number, a subnormal one, 0 below the
// smallest subnormal, infinity above the largest normal), from the exponent bits: ldexp is a
// library call per block. IEEE 754 binary32/binary64 layout.
template <class Scalar>
Scalar power_of_two(int e) {
  using UInt = typename Traits<Scalar>::UInt;
  constexpr int mantissa_bits = std::numeric_limits<Scalar>::digits - 1;  // 23, 52
  constexpr int max_exponent = std::numeric_limits<Scalar>::max_exponent - 1;  // 127, 1023
  constexpr int min_normal = 1 - max_exponent;  // -126, -1022
  UInt bits;
  if (e > max_exponent) {
    bits = static_cast<UInt>(UInt{2} * max_exponent + 1) << mantissa_bits;  // infinity
  } else if (e >= min_normal) {
    bits = static_cast<UInt>(e + max_exponent) << mantissa_bits;
  } else if (e >= min_normal - mantissa_bits) {
    bits = UInt{1} << (e - (min_normal - mantissa_bits));
  } else {
    bits = 0;
  }
  Scalar value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

template <class Scalar>
Scalar dequantize_unit(int emax) {
  // 2^(emax - (bits of the integer type - 2)): the weight of a coefficient's lowest bit
  constexpr int shift = static_cast<int>(8 * sizeof(Scalar)) - 2;
  return power_of_two<Scalar>(emax - shift);
}

// The SIMD kernel covers 32-bit integer blocks of 2 and 3 dimensions (rig fields are float32
// 2D, components x frames); the other blocks use the same scalar code in every build.
template <class Scalar, int Dims>
constexpr bool kVectorBlock = sizeof(Scalar) == 4 && (Dims == 2 || Dims == 3);

template <class Isa, class Scalar, int Dims>
class BlockDecoder {
  using T = Traits<Scalar>;
  using Int = typename T::Int;
  using UInt = typename T::UInt;
  static constexpr uint32_t kSize = 1u << (2 * Dims);

 public:
  explicit BlockDecoder(const Params& p) : p_(p), reversible_(p.minexp < -1074) {}

  // Decodes one block into `out` (kSize values in block order).
  void decode(BitReader& in, Scalar* out) {
    if (reversible_) {
      decode_reversible(in, out);
    } else {
      decode_lossy(in, out);
    }
  }

  // Lossy 1D float blocks can be decoded four at a time (decode_four).
  static constexpr bool kFourAtOnce = std::is_same_v<Scalar, float> && Dims == 1;
  bool lossy() const { return !reversible_; }

  // Four consecutive lossy 1D blocks into `out` (16 values): each block's bit planes on their
  // own, then the negabinary map, the lift and the scaling of all four at once, a block a vector
  // lane (the lift of one 4-value line was scalar code per block, and in fixed-rate 1D fields,
  // 64 bits a block, what a block costs besides its planes is much of the decode).
  // Returns false, with `out` untouched, when the blocks end past the input. The same steps as
  // finish_int_block + cast for one block (which the blocks of a partial group take): a change
  // to either is a change to both, and the differential tests decode fields of every length.
  bool decode_four(BitReader& in, float* out) {
    static_assert(kFourAtOnce, "four blocks at a time are 1D float blocks");
    using V = typename Isa::I32x4;
    alignas(16) UInt coded[16];
    float scale[4];
    for (uint32_t b = 0; b < 4; ++b) {
      int emax;
      if (read_lossy(in, coded + 4 * b, emax)) {
        scale[b] = dequantize_unit<float>(emax);
      } else {
        for (uint32_t i = 0; i < 4; ++i) coded[4 * b + i] = 0;  // negabinary 0 is 0
        scale[b] = 0;
      }
    }
    if (in.past_end()) return false;
    V v[4];
    for (uint32_t b = 0; b < 4; ++b) v[b] = from_negabinary_lanes<Isa>(Isa::load(reinterpret_cast<const int32_t*>(coded) + 4 * b));
    Isa::transpose(v[0], v[1], v[2], v[3]);  // vector i: coefficient i of the four blocks
    InverseLift::apply<Isa>(v[0], v[1], v[2], v[3]);
    Isa::transpose(v[0], v[1], v[2], v[3]);
    for (uint32_t b = 0; b < 4; ++b) Isa::store_scaled(out + 4 * b, v[b], scale[b]);
    return true;
  }

 private:
  void decode_lossy(BitReader& in, Scalar* out) {
    UInt ublock[kSize];
    int emax;
    if (!read_lossy(in, ublock, emax)) {
      for (uint32_t i = 0; i < kSize; ++i) out[i] = 0;
      return;
    }
    Int iblock[kSize];
    finish_int_block(ublock, iblock, false);
    cast(iblock, out, emax);
  }

  // A lossy block's flag, exponent and bit planes (negabinary, in coding order). Returns false
  // for an all-zero block, whose `ublock` is left as it was.
  RIGSTREAM_INLINE bool read_lossy(BitReader& in, UInt* ublock, int& emax) {
    uint32_t bits = 1;
    // The flag bit and the exponent from one window (1 + ebits <= 12 bits).
    const uint64_t head = in.peek();
    if (!(head & 1)) {
      in.advance(1);
      if (p_.minbits > bits) in.skip(p_.minbits - bits);
      return false;
    }
    bits += T::ebits;
    in.advance(1 + T::ebits);
    emax = static_cast<int>((head >> 1) & BitReader::low_mask(T::ebits)) - T::ebias;
    read_coefficients(in, static_cast<int32_t>(remaining(p_.minbits, bits)), remaining(p_.maxbits, bits),
                      precision(emax), ublock);
    return true;
  }

  // Reversible blocks start with two flag bits: 0 = all zeros; 10 = block-floating-point with
  // an exponent; 11 = the float bit patterns themselves, as integers.
  // libzfp 1.0's decoder pads an all-zero block to minbits although its encoder does not (only
  // expert streams with minbits > 1 notice); we follow the decoder, bit for bit.
  void decode_reversible(BitReader& in, Scalar* out) {
    uint32_t bits = 1;
    if (!in.read_bit()) {
      for (uint32_t i = 0; i < kSize; ++i) out[i] = 0;
      if (p_.minbits > bits) in.skip(p_.minbits - bits);
      return;
    }
    Int iblock[kSize];
    ++bits;
    if (!in.read_bit()) {
      bits += T::ebits;
      const int emax = static_cast<int>(in.read_bits(T::ebits)) - T::ebias;
      rev_decode_int_block(in, bits, iblock);
      cast(iblock, out, emax);
    } else {
      rev_decode_int_block(in, bits, iblock);
      // two's complement back to the sign-magnitude bit pattern of the float
      for (uint32_t i = 0; i < kSize; ++i) {
        UInt u = static_cast<UInt>(iblock[i]);
        if (iblock[i] < 0) u ^= static_cast<UInt>(~UInt{0} >> 1);
        std::memcpy(&out[i], &u, sizeof(Scalar));
      }
    }
  }

  void rev_decode_int_block(BitReader& in, uint32_t bits, Int* iblock) {
    const int32_t minbits = static_cast<int32_t>(remaining(p_.minbits, bits));
    const uint32_t maxbits = remaining(p_.maxbits, bits);
    const uint32_t prec = static_cast<uint32_t>(in.read_bits(T::pbits)) + 1;
    decode_int_block(in, minbits - static_cast<int32_t>(T::pbits), maxbits - T::pbits, prec,
                     iblock, true);
  }

  uint32_t precision(int emax) const {
    const int64_t planes = int64_t{emax} - p_.minexp + 2 * (Dims + 1);
    if (planes <= 0) return 0;
    return planes < p_.maxprec ? static_cast<uint32_t>(planes) : p_.maxprec;
  }

  // Where the kernel can shuffle bytes (WASM SIMD, NEON), a 2D float block's coefficients come
  // out of the bit planes in block order (CoefficientSink); elsewhere they are put in place here.
  static constexpr bool kLanesInBlockOrder = kVectorBlock<Scalar, Dims> && Dims == 2 && Isa::kReordersLanes;

  void decode_int_block(BitReader& in, int32_t minbits, uint32_t maxbits, uint32_t maxprec,
                        Int* iblock, bool reversible) {
    UInt ublock[kSize];
    read_coefficients(in, minbits, maxbits, maxprec, ublock);
    finish_int_block(ublock, iblock, reversible);
  }

  RIGSTREAM_INLINE void read_coefficients(BitReader& in, int32_t minbits, uint32_t maxbits, uint32_t maxprec,
                                          UInt* ublock) {
    const int32_t bits = static_cast<int32_t>(
        decode_coefficients<Isa, UInt, kSize, kLanesInBlockOrder>(in, maxbits, maxprec, ublock));
    if (bits < minbits) in.skip(static_cast<uint64_t>(minbits - bits));
  }

  // Negabinary coefficients in coding order to the block's integers.
  static void finish_int_block(const UInt* ublock, Int* iblock, bool reversible) {
    if constexpr (kLanesInBlockOrder) {
      for (uint32_t i = 0; i < kSize; ++i) iblock[i] = from_negabinary<Scalar>(ublock[i]);
    } else {
      const auto& order = Order<Dims>::value;
      for (uint32_t i = 0; i < kSize; ++i) iblock[order[i]] = from_negabinary<Scalar>(ublock[i]);
    }
    if constexpr (kVectorBlock<Scalar, Dims>) {
      if (reversible) {
        inverse_transform_rows<Isa, Dims, ReversibleInverseLift>(iblock);
      } else {
        inverse_transform_rows<Isa, Dims, InverseLift>(iblock);
      }
    } else if (reversible) {
      inverse_transform<Dims, Int, rev_inv_lift<Int>>(iblock);
    } else {
      inverse_transform<Dims, Int, inv_lift<Int>>(iblock);
    }
  }

  static void cast(const Int* iblock, Scalar* out, int emax) {
    const Scalar scale = dequantize_unit<Scalar>(emax);
    if constexpr (kVectorBlock<Scalar, Dims>) {
      for (uint32_t i = 0; i < kSize; i += 4) Isa::store_scaled(out + i, Isa::load(iblock + i), scale);
    } else {
      for (uint32_t i = 0; i < kSize; ++i) out[i] = scale * static_cast<Scalar>(iblock[i]);
    }
  }

  Params p_;
  bool reversible_;
};

// One row of a block (x fastest) into the output. A whole row is a copy of a fixed size, which
// compilers do inline; a loop of a variable length becomes a memcpy call, a library function in
// WebAssembly (it was 5 % of a decode there).
template <class Scalar, class Out>
inline void copy_row(Out* dst, const Scalar* src, uint64_t count) {
  if constexpr (std::is_same_v<Scalar, Out>) {
    if (count == 4) {
      std::memcpy(dst, src, 4 * sizeof(Out));
      return;
    }
  }
  for (uint64_t x = 0; x < count; ++x) dst[x] = static_cast<Out>(src[x]);
}

// Copies the valid part of a decoded block into the output array.
template <class Scalar, class Out, int Dims>
void scatter(const Scalar* block, Out* out, const uint64_t* size, const uint64_t* origin) {
  uint64_t extent[4] = {1, 1, 1, 1};
  uint64_t stride[4] = {1, 1, 1, 1};
  for (int d = 0; d < Dims; ++d) {
    extent[d] = size[d] - origin[d] < 4 ? size[d] - origin[d] : 4;
    if (d > 0) stride[d] = stride[d - 1] * size[d - 1];
  }
  uint64_t base = 0;
  for (int d = 0; d < Dims; ++d) base += origin[d] * stride[d];
  for (uint64_t w = 0; w < extent[3]; ++w)
    for (uint64_t z = 0; z < extent[2]; ++z)
      for (uint64_t y = 0; y < extent[1]; ++y)
        copy_row(out + base + w * stride[3] + z * stride[2] + y * stride[1],
                 block + 64 * w + 16 * z + 4 * y, extent[0]);
}

Error stream_error(ErrorCode code, const std::string& message) { return make_error(code, "", message); }

Error truncated(const BitReader& in) {
  return stream_error(ErrorCode::zfp_truncated, "zfp stream is truncated: " + std::to_string(in.size_bits() / 8) +
                                                    " bytes end inside block data");
}

template <class Isa, class Scalar, class Out, int Dims>
Error decode_blocks(BitReader& in, const Header& h, Out* out) {
  BlockDecoder<Isa, Scalar, Dims> decoder(h.params);
  Scalar block[1u << (2 * Dims)];
  uint64_t size[4] = {1, 1, 1, 1};
  for (int d = 0; d < Dims; ++d) size[d] = h.size[d];
  uint64_t origin[4] = {0, 0, 0, 0};
  uint64_t first_x = 0;  // where the blocks one at a time begin
  if constexpr (decltype(decoder)::kFourAtOnce && std::is_same_v<Out, float>) {
    // 1D: four whole blocks are 16 consecutive values of the output.
    if (decoder.lossy()) {
      for (; first_x + 16 <= size[0]; first_x += 16) {
        if (!decoder.decode_four(in, out + first_x)) return truncated(in);
      }
    }
  }
  for (origin[3] = 0; origin[3] < size[3]; origin[3] += 4)
    for (origin[2] = 0; origin[2] < size[2]; origin[2] += 4)
      for (origin[1] = 0; origin[1] < size[1]; origin[1] += 4)
        for (origin[0] = first_x; origin[0] < size[0]; origin[0] += 4) {
          decoder.decode(in, block);
          if (in.past_end()) return truncated(in);
          scatter<Scalar, Out, Dims>(block, out, size, origin);
        }
  return Error{};
}

template <class Isa, class Out>
Error decode_any(const uint8_t* data, size_t size, const Header& h, Out* out, uint64_t out_count) {
  if ((!data && size) || (!out && out_count)) {
    return stream_error(ErrorCode::invalid_argument, "null buffer");
  }
  if (out_count != h.value_count()) {
    return stream_error(ErrorCode::invalid_argument,
                        "output holds " + std::to_string(out_count) + " values, the zfp field " +
                            std::to_string(h.value_count()));
  }
  if (h.dims < 1 || h.dims > 4) return stream_error(ErrorCode::zfp_bad_header, "zfp field has bad dimensions");
  if (Error e = check_stream_size(h, size); e.code != ErrorCode::ok) return e;
  BitReader in(data, size);
  in.seek(h.header_bits);
  Error e;
  const bool f32 = h.type == ScalarType::float32;
  switch (h.dims) {
    case 1: e = f32 ? decode_blocks<Isa, float, Out, 1>(in, h, out) : decode_blocks<Isa, double, Out, 1>(in, h, out); break;
    case 2: e = f32 ? decode_blocks<Isa, float, Out, 2>(in, h, out) : decode_blocks<Isa, double, Out, 2>(in, h, out); break;
    case 3: e = f32 ? decode_blocks<Isa, float, Out, 3>(in, h, out) : decode_blocks<Isa, double, Out, 3>(in, h, out); break;
    default: e = f32 ? decode_blocks<Isa, float, Out, 4>(in, h, out) : decode_blocks<Isa, double, Out, 4>(in, h, out); break;
  }
  if (e.code != ErrorCode::ok) return e;
  // libzfp flushes a stream to a whole stream word: a byte in Debian's build, 64 bits in zfp's
  // default build. Accept the zero padding of a 64-bit final word; anything else after the last
  // byte holding stream bits is not zfp's.
  const uint64_t used_bytes = (in.position() + 7) / 8;
  const uint64_t word_end = (in.position() + 63) / 64 * 8;
  if (used_bytes < size) {
    bool padding = size <= word_end;
    for (uint64_t i = used_bytes; padding && i < size; ++i) padding = data[i] == 0;
    if (!padding) {
      return stream_error(ErrorCode::zfp_trailing_data,
                          std::to_string(size - used_bytes) + " bytes follow the end of the zfp stream (" +
                              std::to_string(used_bytes) + " bytes)");
    }
  }
  return Error{};
}

// Which kernels this build holds: the default one always; natively also the other, so that tests
// and fuzz targets compare both (the WebAssembly modules define RIGSTREAM_ZFP_ONE_KERNEL to stay small).
#if defined(RIGSTREAM_HAVE_SIMD) && (!defined(RIGSTREAM_ZFP_ONE_KERNEL) || !defined(RIGSTREAM_ZFP_SCALAR))
#define RIGSTREAM_ZFP_SIMD_KERNEL 1
constexpr const char* kSimdName = SimdIsa::name;
#else
constexpr const char* kSimdName = nullptr;
#endif
#if !defined(RIGSTREAM_ZFP_ONE_KERNEL) || !defined(RIGSTREAM_ZFP_SIMD_KERNEL)
#define RIGSTREAM_ZFP_SCALAR_KERNEL 1
#endif

template <class Out>
Error decode_with(Kernel kernel, const uint8_t* data, size_t size, const Header& header, Out* out,
                  uint64_t out_count) {
  switch (kernel) {
    case Kernel::automatic:
      return decode_any<DefaultIsa>(data, size, header, out, out_count);
    case Kernel::scalar:
#if defined(RIGSTREAM_ZFP_SCALAR_KERNEL)
      return decode_any<ScalarIsa>(data, size, header, out, out_count);
#else
      break;
#endif
    case Kernel::simd:
#if defined(RIGSTREAM_ZFP_SIMD_KERNEL)
      return decode_any<SimdIsa>(data, size, header, out, out_count);
#else
      break;
#endif
  }
  return stream_error(ErrorCode::invalid_argument,
                      std::string("this build has no ") + kernel_name(kernel) + " zfp kernel");
}

}  // namespace

bool kernel_available(Kernel kernel) noexcept {
  switch (kernel) {
    case Kernel::automatic: return true;
#if defined(RIGSTREAM_ZFP_SCALAR_KERNEL)
    case Kernel::scalar: return true;
#endif
    case Kernel::simd: return kSimdName != nullptr;
    default: return false;
  }
}

const char* kernel_name(Kernel kernel) noexcept {
  switch (kernel) {
    case Kernel::automatic: return DefaultIsa::name;
    case Kernel::scalar: return ScalarIsa::name;
    case Kernel::simd: return kSimdName ? kSimdName : "SIMD";
  }
  return "unknown";
}

Error decode_to_float(const uint8_t* data, size_t size, const Header& header, float* out,
                      uint64_t out_count, Kernel kernel) {
  return decode_with(kernel, data, size, header, out, out_count);
}

Error decode_to_double(const uint8_t* data, size_t size, const Header& header, double* out,
                       uint64_t out_count, Kernel kernel) {
  return decode_with(kernel, data, size, header, out, out_count);
}

}  // namespace zfp
}  // namespace rigstream
