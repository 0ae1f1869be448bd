// Decoding one zfp block (codec 5): embedded bit-plane decoding of the coefficients, the
// negabinary-to-two's-complement map, the coefficient order, and the inverse decorrelating
// transforms (lossy and reversible). Written from zfp's published description of its algorithm.
#pragma once

#include <cstdint>
#include <cstring>

#include "zfp/bit_reader.h"
#include "zfp/permutations.h"

namespace rigstream {
namespace zfp {

template <class Scalar>
struct Traits;
template <>
struct Traits<float> {
  using Int = int32_t;
  using UInt = uint32_t;
  static constexpr uint32_t ebits = 8;     // exponent bits of a block header
  static constexpr int ebias = 127;
  static constexpr uint32_t pbits = 5;     // reversible mode: bits of the precision field
  static constexpr UInt negabinary_mask = 0xaaaaaaaau;
};
template <>
struct Traits<double> {
  using Int = int64_t;
  using UInt = uint64_t;
  static constexpr uint32_t ebits = 11;
  static constexpr int ebias = 1023;
  static constexpr uint32_t pbits = 6;
  static constexpr UInt negabinary_mask = 0xaaaaaaaaaaaaaaaaull;
};

// Reads the zeros of a run-length code up to and including its terminating one, a buffered
// word at a time: each zero moves to the next coefficient, and the run also ends without a one
// when the last coefficient or the bit budget is reached (the one is then implied, as in zfp).
// Returns the coefficient the run stops at; `bits` is the budget left.
template <uint32_t Size>
RIGSTREAM_INLINE uint32_t skip_zero_run(BitReader& in, uint32_t n, uint32_t& bits) {
  for (;;) {
    const uint32_t limit = (Size - 1 - n) < bits ? (Size - 1 - n) : bits;
    if (limit == 0) return n;
    if (in.available() == 0) in.refill();
    const uint64_t buffer = in.peek_buffer();
    const uint32_t available = in.available();
    uint32_t zeros = buffer ? static_cast<uint32_t>(__builtin_ctzll(buffer)) : 64;
    if (zeros > available) zeros = available;
    if (zeros >= limit) {  // out of room before any one: the zeros read so far are all there is
      in.consume(limit);
      bits -= limit;
      return n + limit;
    }
    if (zeros < available) {  // a one ends the run
      in.consume(zeros + 1);
      bits -= zeros + 1;
      return n + zeros;
    }
    in.consume(zeros);  // the whole buffer was zeros: continue with the next word
    bits -= zeros;
    n += zeros;
  }
}

// Bit b of an index moved to bit 8b: spreads 8 coefficients' bits of one plane into byte lanes.
struct ByteLaneTable {
  uint64_t value[256];
  constexpr ByteLaneTable() : value() {
    for (uint32_t i = 0; i < 256; ++i)
      for (uint32_t b = 0; b < 8; ++b)
        if (i & (1u << b)) value[i] |= uint64_t{1} << (8 * b);
  }
};
constexpr ByteLaneTable kByteLanes{};

// Adds the planes collected in byte lanes (the lowest of them is plane k) to the coefficients
// and clears the lanes.
template <class UInt, uint32_t Size>
RIGSTREAM_INLINE void flush_lanes(uint64_t* lanes, uint32_t k, UInt* data) {
  for (uint32_t i = 0; i < Size; ++i) {
    const uint64_t byte = (lanes[i / 8] >> (8 * (i % 8))) & 0xff;
    data[i] |= static_cast<UInt>(static_cast<UInt>(byte) << k);
  }
  for (uint32_t j = 0; j < (Size + 7) / 8; ++j) lanes[j] = 0;
}

// Decodes up to `maxbits` bits of bit planes (most significant first, at most `maxprec` of them)
// of `Size` unsigned coefficients. Returns the bits consumed. Plane k holds bit k of every
// coefficient: first the bits of the n coefficients already known to be significant, verbatim,
// then a unary run-length code for where the next significant coefficients are.
//
// Blocks of up to 64 coefficients collect each plane as a mask and transpose eight planes at a
// time through byte lanes, instead of adding every set bit to its coefficient one by one.
template <class UInt, uint32_t Size>
uint32_t decode_ints(BitReader& stream, uint32_t maxbits, uint32_t maxprec, UInt* data) {
  static_assert(Size <= 64, "use decode_many_ints");
  constexpr uint32_t intprec = 8 * sizeof(UInt);
  constexpr uint32_t kLanes = (Size + 7) / 8;
  // A local copy keeps the reader in registers: stores through `data` could otherwise alias it.
  BitReader in = stream;
  const uint32_t kmin = intprec > maxprec ? intprec - maxprec : 0;
  uint32_t bits = maxbits;
  std::memset(data, 0, Size * sizeof(UInt));
  uint64_t lanes[kLanes] = {};
  uint32_t pending = 0;  // planes collected in `lanes`
  uint32_t n = 0;
  uint32_t k = intprec;
  while (bits && k > kmin) {
    --k;
    const uint32_t m = n < bits ? n : bits;
    bits -= m;
    uint64_t x = in.read_bits(m);
    while (n < Size && bits) {
      --bits;
      if (!in.read_bit()) break;
      n = skip_zero_run<Size>(in, n, bits);
      x |= uint64_t{1} << n;
      ++n;
    }
    for (uint32_t j = 0; j < kLanes; ++j) lanes[j] = (lanes[j] << 1) | kByteLanes.value[(x >> (8 * j)) & 0xff];
    if (++pending == 8) {
      flush_lanes<UInt, Size>(lanes, k, data);
      pending = 0;
    }
  }
  if (pending) flush_lanes<UInt, Size>(lanes, k, data);
  stream = in;
  return maxbits - bits;
}

// The same for 4D blocks (256 coefficients), depositing each bit as it is read.
template <class UInt, uint32_t Size>
uint32_t decode_many_ints(BitReader& stream, uint32_t maxbits, uint32_t maxprec, UInt* data) {
  constexpr uint32_t intprec = 8 * sizeof(UInt);
  BitReader in = stream;
  const uint32_t kmin = intprec > maxprec ? intprec - maxprec : 0;
  uint32_t bits = maxbits;
  std::memset(data, 0, Size * sizeof(UInt));
  uint32_t n = 0;
  for (uint32_t k = intprec; bits && k-- > kmin;) {
    const UInt plane_bit = static_cast<UInt>(UInt{1} << k);
    uint32_t m = n < bits ? n : bits;
    bits -= m;
    for (uint32_t i = 0; m;) {
      const uint32_t take = m < 64 ? m : 64;
      uint64_t x = in.read_bits(take);
      m -= take;
      for (; x; x &= x - 1) data[i + static_cast<uint32_t>(__builtin_ctzll(x))] += plane_bit;
      i += take;
    }
    while (n < Size && bits) {
      --bits;
      if (!in.read_bit()) break;
      n = skip_zero_run<Size>(in, n, bits);
      data[n] += plane_bit;
      ++n;
    }
  }
  stream = in;
  return maxbits - bits;
}

template <class UInt, uint32_t Size>
uint32_t decode_coefficients(BitReader& in, uint32_t maxbits, uint32_t maxprec, UInt* data) {
  if constexpr (Size <= 64) {
    return decode_ints<UInt, Size>(in, maxbits, maxprec, data);
  } else {
    return decode_many_ints<UInt, Size>(in, maxbits, maxprec, data);
  }
}

// Negabinary to two's complement.
template <class Scalar>
typename Traits<Scalar>::Int from_negabinary(typename Traits<Scalar>::UInt x) {
  using T = Traits<Scalar>;
  return static_cast<typename T::Int>((x ^ T::negabinary_mask) - T::negabinary_mask);
}

// Inverse of zfp's non-orthogonal decorrelating transform on 4 values spaced `s` apart.
// Unsigned arithmetic gives the wrap-around of libzfp without undefined behaviour; right shifts
// are arithmetic, as on every platform libzfp and Emscripten target.
template <class Int>
inline void inv_lift(Int* p, uint32_t s) {
  using U = typename std::make_unsigned<Int>::type;
  U x = static_cast<U>(p[0]), y = static_cast<U>(p[s]), z = static_cast<U>(p[2 * s]),
    w = static_cast<U>(p[3 * s]);
  auto sar1 = [](U v) { return static_cast<U>(static_cast<Int>(v) >> 1); };
  y += sar1(w);
  w -= sar1(y);
  y += w;
  w <<= 1;
  w -= y;
  z += x;
  x <<= 1;
  x -= z;
  y += z;
  z <<= 1;
  z -= y;
  w += x;
  x <<= 1;
  x -= w;
  p[0] = static_cast<Int>(x);
  p[s] = static_cast<Int>(y);
  p[2 * s] = static_cast<Int>(z);
  p[3 * s] = static_cast<Int>(w);
}

// Inverse of the reversible (Lorenzo / Pascal-matrix) transform: running sums.
template <class Int>
inline void rev_inv_lift(Int* p, uint32_t s) {
  using U = typename std::make_unsigned<Int>::type;
  U x = static_cast<U>(p[0]), y = static_cast<U>(p[s]), z = static_cast<U>(p[2 * s]),
    w = static_cast<U>(p[3 * s]);
  w += z;
  z += y;
  w += z;
  y += x;
  z += y;
  w += z;
  p[0] = static_cast<Int>(x);
  p[s] = static_cast<Int>(y);
  p[2 * s] = static_cast<Int>(z);
  p[3 * s] = static_cast<Int>(w);
}

// Applies a lift along every axis, last axis first (the forward transform runs x first).
template <int Dims, class Int, void (*Lift)(Int*, uint32_t)>
inline void inverse_transform(Int* p) {
  if (Dims == 4)
    for (uint32_t i = 0; i < 64; ++i) Lift(p + i, 64);
  if (Dims >= 3)
    for (uint32_t w = 0; w < (Dims == 4 ? 4u : 1u); ++w)
      for (uint32_t i = 0; i < 16; ++i) Lift(p + 64 * w + i, 16);
  if (Dims >= 2)
    for (uint32_t i = 0; i < (1u << (2 * Dims)) / 16; ++i)
      for (uint32_t x = 0; x < 4; ++x) Lift(p + 16 * i + x, 4);
  for (uint32_t i = 0; i < (1u << (2 * Dims)) / 4; ++i) Lift(p + 4 * i, 1);
}

}  // namespace zfp
}  // namespace rigstream
