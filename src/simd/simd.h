// The project's 128-bit vector layer: a few small types and the operations its kernels need
// (the zfp block kernel, src/zfp/block_codec.h; the base64 decoder and the JSON string scan,
// src/base64/, src/segment/), implemented once per instruction set —
//   SimdIsa:   SSE2 (every x86-64), NEON (AArch64 / ARMv7 with NEON), WASM SIMD (-msimd128)
//   ScalarIsa: plain C++ with 64-bit words (every target; the reference the others must equal)
// A kernel is written once against this interface and instantiated for one or both.
//
//   Planes  16 byte lanes collecting up to 8 bit planes of 16 coefficients, one lane per
//           coefficient, the newest plane in bit 0 (push_plane shifts the older ones up).
//           Which lane holds which coefficient is the instruction set's own choice (SimdIsa
//           interleaves them, see kPlaneSelect); store_lanes and widen_lanes give them back in
//           coefficient order.
//   I32x4   four 32-bit integers with wrapping add/sub, shifts, a 4x4 transpose and the
//           conversion to float (round to nearest, as static_cast); where kReordersLanes also
//           reorder_bytes and the bitwise shr, bit_and, bit_xor (the bit transpose of 1D zfp
//           blocks uses them only there).
//   Bytes   16 bytes (SimdIsa only): compares, masks and the sextet packing of base64; the text
//           kernels have their own scalar reference code instead of a ScalarIsa counterpart.
//
// RIGSTREAM_HAVE_SIMD says whether SimdIsa exists for the target.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define RIGSTREAM_SIMD_SSE2 1
#elif defined(__wasm_simd128__)
#include <wasm_simd128.h>
#define RIGSTREAM_SIMD_WASM 1
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#define RIGSTREAM_SIMD_NEON 1
#endif

#if defined(RIGSTREAM_SIMD_SSE2) || defined(RIGSTREAM_SIMD_WASM) || defined(RIGSTREAM_SIMD_NEON)
#define RIGSTREAM_HAVE_SIMD 1
#endif
#if defined(RIGSTREAM_SIMD_WASM) || defined(RIGSTREAM_SIMD_NEON)
#define RIGSTREAM_SIMD_BYTE_LOOKUP 1  // SimdIsa::lookup16 and high_nibbles exist
#endif

#include "simd/inline.h"

namespace rigstream {
namespace simd {

// A byte swap, however the target does it fastest: WebAssembly has no byte swap instruction
// (clang spells bswap as 8 shifts, 6 masks and 7 ORs, as V8 compiled them), but a byte shuffle
// of a vector is a few instructions; elsewhere it is one instruction.
RIGSTREAM_INLINE uint64_t reverse_bytes(uint64_t x) {
#if defined(RIGSTREAM_SIMD_WASM)
  const v128_t v = wasm_i64x2_splat(static_cast<int64_t>(x));
  return static_cast<uint64_t>(
      wasm_i64x2_extract_lane(wasm_i8x16_shuffle(v, v, 7, 6, 5, 4, 3, 2, 1, 0, 15, 14, 13, 12, 11, 10, 9, 8), 0));
#else
  return __builtin_bswap64(x);
#endif
}

// ---------------------------------------------------------------------------------------------
// Scalar: a Planes value is two 64-bit words of 8 byte lanes each, filled through a table that
// moves bit b of a byte to bit 8b. Lanes never carry into each other: a lane holds at most 8
// planes, and push_plane is called at most 8 times between flushes.
struct ByteLaneTable {
  uint64_t value[256];
  constexpr ByteLaneTable() : value() {
    for (uint32_t i = 0; i < 256; ++i)
      for (uint32_t b = 0; b < 8; ++b)
        if (i & (1u << b)) value[i] |= uint64_t{1} << (8 * b);
  }
};
constexpr ByteLaneTable kByteLanes{};

struct ScalarIsa {
  static constexpr const char* name = "scalar";
  static constexpr bool kReordersLanes = false;  // no reorder_lanes (see SimdIsa)

  struct Planes {
    uint64_t word[2];
  };
  static RIGSTREAM_INLINE Planes no_planes() { return Planes{{0, 0}}; }
  // Shifts every lane up by one and puts bit i of `bits` (16 bits) into bit 0 of lane i.
  static RIGSTREAM_INLINE Planes push_plane(Planes p, uint32_t bits) {
    p.word[0] = (p.word[0] << 1) | kByteLanes.value[bits & 0xff];
    p.word[1] = (p.word[1] << 1) | kByteLanes.value[(bits >> 8) & 0xff];
    return p;
  }
  static RIGSTREAM_INLINE void store_lanes(Planes p, uint8_t* out) {
    for (int w = 0; w < 2; ++w)
      for (int i = 0; i < 8; ++i) out[8 * w + i] = static_cast<uint8_t>(p.word[w] >> (8 * i));
  }

  struct I32x4 {
    uint32_t lane[4];  // unsigned: wrap-around without undefined behaviour
  };
  static RIGSTREAM_INLINE I32x4 load(const int32_t* p) {
    I32x4 v;
    std::memcpy(v.lane, p, 16);
    return v;
  }
  static RIGSTREAM_INLINE void store(int32_t* p, I32x4 v) { std::memcpy(p, v.lane, 16); }
  static RIGSTREAM_INLINE I32x4 add(I32x4 a, I32x4 b) {
    for (int i = 0; i < 4; ++i) a.lane[i] += b.lane[i];
    return a;
  }
  static RIGSTREAM_INLINE I32x4 sub(I32x4 a, I32x4 b) {
    for (int i = 0; i < 4; ++i) a.lane[i] -= b.lane[i];
    return a;
  }
  static RIGSTREAM_INLINE I32x4 bit_xor(I32x4 a, uint32_t m) {
    for (int i = 0; i < 4; ++i) a.lane[i] ^= m;
    return a;
  }
  static RIGSTREAM_INLINE I32x4 bit_or(I32x4 a, I32x4 b) {
    for (int i = 0; i < 4; ++i) a.lane[i] |= b.lane[i];
    return a;
  }
  static RIGSTREAM_INLINE I32x4 splat(uint32_t x) { return I32x4{{x, x, x, x}}; }
  static RIGSTREAM_INLINE I32x4 shl(I32x4 a, uint32_t n) {
    for (int i = 0; i < 4; ++i) a.lane[i] <<= n;
    return a;
  }
  static RIGSTREAM_INLINE I32x4 sar1(I32x4 a) {  // arithmetic shift right by one
    for (int i = 0; i < 4; ++i) a.lane[i] = static_cast<uint32_t>(static_cast<int32_t>(a.lane[i]) >> 1);
    return a;
  }
  // Lanes i..i+3 of 16 byte lanes widened to 32 bits and shifted left by k.
  static RIGSTREAM_INLINE void widen_lanes(Planes p, uint32_t k, I32x4 out[4]) {
    uint8_t bytes[16];
    store_lanes(p, bytes);
    for (int v = 0; v < 4; ++v)
      for (int i = 0; i < 4; ++i) out[v].lane[i] = static_cast<uint32_t>(bytes[4 * v + i]) << k;
  }
  static RIGSTREAM_INLINE void transpose(I32x4& a, I32x4& b, I32x4& c, I32x4& d) {
    I32x4 r[4] = {a, b, c, d};
    a = I32x4{{r[0].lane[0], r[1].lane[0], r[2].lane[0], r[3].lane[0]}};
    b = I32x4{{r[0].lane[1], r[1].lane[1], r[2].lane[1], r[3].lane[1]}};
    c = I32x4{{r[0].lane[2], r[1].lane[2], r[2].lane[2], r[3].lane[2]}};
    d = I32x4{{r[0].lane[3], r[1].lane[3], r[2].lane[3], r[3].lane[3]}};
  }
  static RIGSTREAM_INLINE void store_scaled(float* out, I32x4 v, float scale) {
    for (int i = 0; i < 4; ++i) out[i] = scale * static_cast<float>(static_cast<int32_t>(v.lane[i]));
  }
};

#if defined(RIGSTREAM_HAVE_SIMD)
// ---------------------------------------------------------------------------------------------
// One native 128-bit vector type per instruction set; the operations below are one or a few
// instructions each.
struct SimdIsa {
#if defined(RIGSTREAM_SIMD_SSE2)
  static constexpr const char* name = "sse2";
  using V = __m128i;
#elif defined(RIGSTREAM_SIMD_WASM)
  static constexpr const char* name = "wasm-simd128";
  using V = v128_t;
#else
  static constexpr const char* name = "neon";
  using V = uint32x4_t;
#endif
  struct Planes {
    V v;
  };
  struct I32x4 {
    V v;
  };
  // Masks (results of equal/greater/less) hold all ones or all zeros per lane.
  struct Bytes {
    V v;
  };

  // Planes layout: 16-bit lane j holds coefficient j in its low byte and coefficient 8 + j in
  // its high byte. A plane's 16 bits then reach every lane with one 16-bit broadcast (the low
  // byte of each copy holds bits 0-7, the high byte bits 8-15) and one AND with these selectors
  // (bit j in both bytes of lane j), instead of a byte shuffle per plane; store_lanes and
  // widen_lanes undo the interleave once per 8 planes.
  static constexpr uint16_t kPlaneSelect[8] = {0x0101, 0x0202, 0x0404, 0x0808, 0x1010, 0x2020, 0x4040, 0x8080};
  // The byte lane of coefficient i in that layout.
  static constexpr uint32_t lane_of(uint32_t i) { return i < 8 ? 2 * i : 2 * (i - 8) + 1; }
  // reorder_lanes(p, index): lane i of the result is lane index[i] of p (a byte shuffle), where
  // RIGSTREAM_SIMD_BYTE_LOOKUP has one; kReordersLanes says whether it exists, and with it
  // reorder_bytes, the same on the bytes of an I32x4.
#if defined(RIGSTREAM_SIMD_BYTE_LOOKUP)
  static constexpr bool kReordersLanes = true;
  static RIGSTREAM_INLINE Planes reorder_lanes(Planes p, Bytes index) {
    return Planes{lookup16(Bytes{p.v}, index).v};
  }
  static RIGSTREAM_INLINE I32x4 reorder_bytes(I32x4 v, Bytes index) { return I32x4{lookup16(Bytes{v.v}, index).v}; }
#else
  static constexpr bool kReordersLanes = false;
#endif

  // Bytes operations (same contract for every instruction set):
  //   load_bytes, splat_bytes; equal, greater, less (signed bytes) give masks; bit_and, bit_or,
  //   add (wrapping); all_lanes(mask): every lane set; any_lanes(a): some byte not zero (any
  //   bytes, not only masks);
  //   first_lane(mask): index of the first set lane, 16 when none;
  //   where RIGSTREAM_SIMD_BYTE_LOOKUP is defined (WASM SIMD, NEON; SSE2 has no byte shuffle):
  //   high_nibbles(a): each byte shifted right by 4; lookup16(table, index): lane i is
  //   table[index[i]] for indices 0-15 (0 for larger ones);
  //   store_sextet_groups(s, out): lanes 4g..4g+3 hold the four 6-bit values of base64 group g
  //   (first value first); writes the group's 3 bytes to out[3g..3g+2] for g = 0..3, and may
  //   write anything to out[12..15]: the caller leaves 16 bytes of room.
#if defined(RIGSTREAM_SIMD_SSE2)
  static RIGSTREAM_INLINE Planes no_planes() { return Planes{_mm_setzero_si128()}; }
  static RIGSTREAM_INLINE Planes push_plane(Planes p, uint32_t bits) {
    const __m128i b = _mm_set1_epi16(static_cast<short>(bits));
    const __m128i select = _mm_setr_epi16(kPlaneSelect[0], kPlaneSelect[1], kPlaneSelect[2], kPlaneSelect[3],
                                          kPlaneSelect[4], kPlaneSelect[5], kPlaneSelect[6],
                                          static_cast<short>(kPlaneSelect[7]));
    const __m128i set = _mm_cmpeq_epi8(_mm_and_si128(b, select), select);  // all ones where set
    return Planes{_mm_sub_epi8(_mm_add_epi8(p.v, p.v), set)};  // 2 * lane + bit (set is -1)
  }
  // The coefficients as bytes 0-7 (low bytes of the 16-bit lanes) and 8-15 (high bytes), each
  // zero-extended to 16 bits.
  static RIGSTREAM_INLINE void split_lanes(Planes p, __m128i& low, __m128i& high) {
    low = _mm_and_si128(p.v, _mm_set1_epi16(0xff));
    high = _mm_srli_epi16(p.v, 8);
  }
  static RIGSTREAM_INLINE void store_lanes(Planes p, uint8_t* out) {
    __m128i low, high;
    split_lanes(p, low, high);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_packus_epi16(low, high));
  }
  static RIGSTREAM_INLINE I32x4 load(const int32_t* p) {
    return I32x4{_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))};
  }
  static RIGSTREAM_INLINE void store(int32_t* p, I32x4 v) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v.v);
  }
  static RIGSTREAM_INLINE I32x4 add(I32x4 a, I32x4 b) { return I32x4{_mm_add_epi32(a.v, b.v)}; }
  static RIGSTREAM_INLINE I32x4 sub(I32x4 a, I32x4 b) { return I32x4{_mm_sub_epi32(a.v, b.v)}; }
  static RIGSTREAM_INLINE I32x4 bit_xor(I32x4 a, uint32_t m) {
    return I32x4{_mm_xor_si128(a.v, _mm_set1_epi32(static_cast<int>(m)))};
  }
  static RIGSTREAM_INLINE I32x4 bit_or(I32x4 a, I32x4 b) { return I32x4{_mm_or_si128(a.v, b.v)}; }
  static RIGSTREAM_INLINE I32x4 splat(uint32_t x) { return I32x4{_mm_set1_epi32(static_cast<int>(x))}; }
  static RIGSTREAM_INLINE I32x4 shl(I32x4 a, uint32_t n) {
    return I32x4{_mm_sll_epi32(a.v, _mm_cvtsi32_si128(static_cast<int>(n)))};
  }
  static RIGSTREAM_INLINE I32x4 sar1(I32x4 a) { return I32x4{_mm_srai_epi32(a.v, 1)}; }
  static RIGSTREAM_INLINE void widen_lanes(Planes p, uint32_t k, I32x4 out[4]) {
    const __m128i zero = _mm_setzero_si128();
    const __m128i count = _mm_cvtsi32_si128(static_cast<int>(k));
    __m128i lo, hi;
    split_lanes(p, lo, hi);
    out[0].v = _mm_sll_epi32(_mm_unpacklo_epi16(lo, zero), count);
    out[1].v = _mm_sll_epi32(_mm_unpackhi_epi16(lo, zero), count);
    out[2].v = _mm_sll_epi32(_mm_unpacklo_epi16(hi, zero), count);
    out[3].v = _mm_sll_epi32(_mm_unpackhi_epi16(hi, zero), count);
  }
  static RIGSTREAM_INLINE void transpose(I32x4& a, I32x4& b, I32x4& c, I32x4& d) {
    const __m128i t0 = _mm_unpacklo_epi32(a.v, b.v), t1 = _mm_unpacklo_epi32(c.v, d.v);
    const __m128i t2 = _mm_unpackhi_epi32(a.v, b.v), t3 = _mm_unpackhi_epi32(c.v, d.v);
    a.v = _mm_unpacklo_epi64(t0, t1);
    b.v = _mm_unpackhi_epi64(t0, t1);
    c.v = _mm_unpacklo_epi64(t2, t3);
    d.v = _mm_unpackhi_epi64(t2, t3);
  }
  static RIGSTREAM_INLINE void store_scaled(float* out, I32x4 v, float scale) {
    _mm_storeu_ps(out, _mm_mul_ps(_mm_set1_ps(scale), _mm_cvtepi32_ps(v.v)));
  }

  static RIGSTREAM_INLINE Bytes load_bytes(const void* p) {
    return Bytes{_mm_loadu_si128(static_cast<const __m128i*>(p))};
  }
  static RIGSTREAM_INLINE Bytes splat_bytes(uint8_t x) { return Bytes{_mm_set1_epi8(static_cast<char>(x))}; }
  static RIGSTREAM_INLINE Bytes equal(Bytes a, Bytes b) { return Bytes{_mm_cmpeq_epi8(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes greater(Bytes a, Bytes b) { return Bytes{_mm_cmpgt_epi8(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes less(Bytes a, Bytes b) { return Bytes{_mm_cmplt_epi8(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes bit_and(Bytes a, Bytes b) { return Bytes{_mm_and_si128(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes bit_or(Bytes a, Bytes b) { return Bytes{_mm_or_si128(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes add(Bytes a, Bytes b) { return Bytes{_mm_add_epi8(a.v, b.v)}; }
  static RIGSTREAM_INLINE bool all_lanes(Bytes mask) { return _mm_movemask_epi8(mask.v) == 0xffff; }
  static RIGSTREAM_INLINE uint32_t first_lane(Bytes mask) {
    const auto bits = static_cast<uint32_t>(_mm_movemask_epi8(mask.v));
    return bits ? static_cast<uint32_t>(__builtin_ctz(bits)) : 16;
  }
  static RIGSTREAM_INLINE void store_sextet_groups(Bytes sextets, uint8_t* out) {
    const __m128i s = sextets.v;
    const __m128i pairs = _mm_or_si128(_mm_slli_epi16(_mm_and_si128(s, _mm_set1_epi16(0xff)), 6),
                                       _mm_srli_epi16(s, 8));
    const __m128i lanes = _mm_or_si128(_mm_slli_epi32(_mm_and_si128(pairs, _mm_set1_epi32(0xffff)), 12),
                                       _mm_srli_epi32(pairs, 16));
    // Lane value b0 << 16 | b1 << 8 | b2 is [b2 b1 b0 0] in memory. No byte shuffle in SSE2:
    // byte-swap each lane to [0 b0 b1 b2], then close the gap in each 64-bit half.
    __m128i swapped = _mm_or_si128(_mm_slli_epi16(lanes, 8), _mm_srli_epi16(lanes, 8));
    swapped = _mm_shufflehi_epi16(_mm_shufflelo_epi16(swapped, 0xb1), 0xb1);
    const __m128i low = _mm_and_si128(_mm_srli_epi64(swapped, 8), _mm_set1_epi64x(0xffffff));
    const __m128i packed = _mm_or_si128(low, _mm_slli_epi64(_mm_srli_epi64(swapped, 40), 24));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out), packed);  // [b0 b1 b2 c0 c1 c2 0 0]
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + 6), _mm_unpackhi_epi64(packed, packed));
  }

#elif defined(RIGSTREAM_SIMD_WASM)
  static RIGSTREAM_INLINE Planes no_planes() { return Planes{wasm_i32x4_splat(0)}; }
  static RIGSTREAM_INLINE Planes push_plane(Planes p, uint32_t bits) {
    const v128_t b = wasm_i16x8_splat(static_cast<int16_t>(bits));
    const v128_t select = wasm_u16x8_make(kPlaneSelect[0], kPlaneSelect[1], kPlaneSelect[2], kPlaneSelect[3],
                                          kPlaneSelect[4], kPlaneSelect[5], kPlaneSelect[6], kPlaneSelect[7]);
    // 1 where the lane's bit is set, ORed into the lanes shifted up by one. The shift is a
    // 16-bit one, which x86 has (V8 emulates WASM byte shifts with a shift and a mask; clang had
    // turned the doubling of 2 * lane - mask into such a byte shift); it is exact because before
    // the eighth push a lane holds at most 7 planes, so its top bit is 0.
    const v128_t bit = wasm_u8x16_min(wasm_v128_and(b, select), wasm_u8x16_splat(1));
    return Planes{wasm_v128_or(wasm_i16x8_shl(p.v, 1), bit)};
  }
  static RIGSTREAM_INLINE void store_lanes(Planes p, uint8_t* out) {
    wasm_v128_store(out, wasm_i8x16_shuffle(p.v, p.v, 0, 2, 4, 6, 8, 10, 12, 14, 1, 3, 5, 7, 9, 11, 13, 15));
  }
  static RIGSTREAM_INLINE I32x4 load(const int32_t* p) { return I32x4{wasm_v128_load(p)}; }
  static RIGSTREAM_INLINE void store(int32_t* p, I32x4 v) { wasm_v128_store(p, v.v); }
  static RIGSTREAM_INLINE I32x4 add(I32x4 a, I32x4 b) { return I32x4{wasm_i32x4_add(a.v, b.v)}; }
  static RIGSTREAM_INLINE I32x4 sub(I32x4 a, I32x4 b) { return I32x4{wasm_i32x4_sub(a.v, b.v)}; }
  static RIGSTREAM_INLINE I32x4 bit_xor(I32x4 a, uint32_t m) {
    return I32x4{wasm_v128_xor(a.v, wasm_i32x4_splat(static_cast<int32_t>(m)))};
  }
  static RIGSTREAM_INLINE I32x4 bit_or(I32x4 a, I32x4 b) { return I32x4{wasm_v128_or(a.v, b.v)}; }
  static RIGSTREAM_INLINE I32x4 splat(uint32_t x) { return I32x4{wasm_i32x4_splat(static_cast<int32_t>(x))}; }
  static RIGSTREAM_INLINE I32x4 shl(I32x4 a, uint32_t n) { return I32x4{wasm_i32x4_shl(a.v, n)}; }
  static RIGSTREAM_INLINE I32x4 sar1(I32x4 a) { return I32x4{wasm_i32x4_shr(a.v, 1)}; }
  static RIGSTREAM_INLINE I32x4 shr(I32x4 a, uint32_t n) { return I32x4{wasm_u32x4_shr(a.v, n)}; }
  static RIGSTREAM_INLINE I32x4 bit_and(I32x4 a, uint32_t m) {
    return I32x4{wasm_v128_and(a.v, wasm_i32x4_splat(static_cast<int32_t>(m)))};
  }
  static RIGSTREAM_INLINE I32x4 bit_xor(I32x4 a, I32x4 b) { return I32x4{wasm_v128_xor(a.v, b.v)}; }
  static RIGSTREAM_INLINE void widen_lanes(Planes p, uint32_t k, I32x4 out[4]) {
    const v128_t lo = wasm_v128_and(p.v, wasm_i16x8_splat(0xff)), hi = wasm_u16x8_shr(p.v, 8);
    out[0].v = wasm_i32x4_shl(wasm_u32x4_extend_low_u16x8(lo), k);
    out[1].v = wasm_i32x4_shl(wasm_u32x4_extend_high_u16x8(lo), k);
    out[2].v = wasm_i32x4_shl(wasm_u32x4_extend_low_u16x8(hi), k);
    out[3].v = wasm_i32x4_shl(wasm_u32x4_extend_high_u16x8(hi), k);
  }
  static RIGSTREAM_INLINE void transpose(I32x4& a, I32x4& b, I32x4& c, I32x4& d) {
    const v128_t t0 = wasm_i32x4_shuffle(a.v, b.v, 0, 4, 1, 5), t1 = wasm_i32x4_shuffle(c.v, d.v, 0, 4, 1, 5);
    const v128_t t2 = wasm_i32x4_shuffle(a.v, b.v, 2, 6, 3, 7), t3 = wasm_i32x4_shuffle(c.v, d.v, 2, 6, 3, 7);
    a.v = wasm_i64x2_shuffle(t0, t1, 0, 2);
    b.v = wasm_i64x2_shuffle(t0, t1, 1, 3);
    c.v = wasm_i64x2_shuffle(t2, t3, 0, 2);
    d.v = wasm_i64x2_shuffle(t2, t3, 1, 3);
  }
  static RIGSTREAM_INLINE void store_scaled(float* out, I32x4 v, float scale) {
    wasm_v128_store(out, wasm_f32x4_mul(wasm_f32x4_splat(scale), wasm_f32x4_convert_i32x4(v.v)));
  }

  static RIGSTREAM_INLINE Bytes load_bytes(const void* p) { return Bytes{wasm_v128_load(p)}; }
  static RIGSTREAM_INLINE Bytes splat_bytes(uint8_t x) { return Bytes{wasm_u8x16_splat(x)}; }
  static RIGSTREAM_INLINE Bytes equal(Bytes a, Bytes b) { return Bytes{wasm_i8x16_eq(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes greater(Bytes a, Bytes b) { return Bytes{wasm_i8x16_gt(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes less(Bytes a, Bytes b) { return Bytes{wasm_i8x16_lt(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes bit_and(Bytes a, Bytes b) { return Bytes{wasm_v128_and(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes bit_or(Bytes a, Bytes b) { return Bytes{wasm_v128_or(a.v, b.v)}; }
  static RIGSTREAM_INLINE Bytes add(Bytes a, Bytes b) { return Bytes{wasm_i8x16_add(a.v, b.v)}; }
  static RIGSTREAM_INLINE bool all_lanes(Bytes mask) { return wasm_i8x16_all_true(mask.v); }
  static RIGSTREAM_INLINE uint32_t first_lane(Bytes mask) {
    const uint32_t bits = wasm_i8x16_bitmask(mask.v);
    return bits ? static_cast<uint32_t>(__builtin_ctz(bits)) : 16;
  }
  static RIGSTREAM_INLINE bool any_lanes(Bytes mask) { return wasm_v128_any_true(mask.v); }
  static RIGSTREAM_INLINE Bytes high_nibbles(Bytes a) { return Bytes{wasm_u8x16_shr(a.v, 4)}; }
  static RIGSTREAM_INLINE Bytes lookup16(Bytes table, Bytes index) {
    return Bytes{wasm_i8x16_swizzle(table.v, index.v)};
  }
  static RIGSTREAM_INLINE void store_sextet_groups(Bytes sextets, uint8_t* out) {
    const v128_t s = sextets.v;
    const v128_t pairs = wasm_v128_or(wasm_i16x8_shl(wasm_v128_and(s, wasm_i16x8_splat(0xff)), 6),
                                      wasm_u16x8_shr(s, 8));
    // x << 12 | y for the 16-bit pairs [x, y] of each 32-bit lane: one dot product.
    const v128_t lanes = wasm_i32x4_dot_i16x8(pairs, wasm_i32x4_splat(0x00011000));
    // Lane value b0 << 16 | b1 << 8 | b2 is [b2 b1 b0 0] in memory; the 12 bytes in order first.
    wasm_v128_store(out, wasm_i8x16_shuffle(lanes, lanes, 2, 1, 0, 6, 5, 4, 10, 9, 8, 14, 13, 12, 3, 7, 11, 15));
  }

#else  // NEON
  static RIGSTREAM_INLINE Planes no_planes() { return Planes{vdupq_n_u32(0)}; }
  static RIGSTREAM_INLINE Planes push_plane(Planes p, uint32_t bits) {
    const uint8x16_t b = vreinterpretq_u8_u16(vdupq_n_u16(static_cast<uint16_t>(bits)));
    const uint8x16_t select = vreinterpretq_u8_u16(vld1q_u16(kPlaneSelect));
    const uint8x16_t set = vtstq_u8(b, select);
    const uint8x16_t lanes = vreinterpretq_u8_u32(p.v);
    return Planes{vreinterpretq_u32_u8(vsubq_u8(vaddq_u8(lanes, lanes), set))};
  }
  static RIGSTREAM_INLINE void store_lanes(Planes p, uint8_t* out) {
    const uint16x8_t v = vreinterpretq_u16_u32(p.v);
    vst1q_u8(out, vcombine_u8(vmovn_u16(v), vshrn_n_u16(v, 8)));
  }
  static RIGSTREAM_INLINE I32x4 load(const int32_t* p) { return I32x4{vreinterpretq_u32_s32(vld1q_s32(p))}; }
  static RIGSTREAM_INLINE void store(int32_t* p, I32x4 v) { vst1q_s32(p, vreinterpretq_s32_u32(v.v)); }
  static RIGSTREAM_INLINE I32x4 add(I32x4 a, I32x4 b) { return I32x4{vaddq_u32(a.v, b.v)}; }
  static RIGSTREAM_INLINE I32x4 sub(I32x4 a, I32x4 b) { return I32x4{vsubq_u32(a.v, b.v)}; }
  static RIGSTREAM_INLINE I32x4 bit_xor(I32x4 a, uint32_t m) { return I32x4{veorq_u32(a.v, vdupq_n_u32(m))}; }
  static RIGSTREAM_INLINE I32x4 bit_or(I32x4 a, I32x4 b) { return I32x4{vorrq_u32(a.v, b.v)}; }
  static RIGSTREAM_INLINE I32x4 splat(uint32_t x) { return I32x4{vdupq_n_u32(x)}; }
  static RIGSTREAM_INLINE I32x4 shl(I32x4 a, uint32_t n) {
    return I32x4{vshlq_u32(a.v, vdupq_n_s32(static_cast<int32_t>(n)))};
  }
  static RIGSTREAM_INLINE I32x4 sar1(I32x4 a) {
    return I32x4{vreinterpretq_u32_s32(vshrq_n_s32(vreinterpretq_s32_u32(a.v), 1))};
  }
  static RIGSTREAM_INLINE I32x4 shr(I32x4 a, uint32_t n) {
    return I32x4{vshlq_u32(a.v, vdupq_n_s32(-static_cast<int32_t>(n)))};
  }
  static RIGSTREAM_INLINE I32x4 bit_and(I32x4 a, uint32_t m) { return I32x4{vandq_u32(a.v, vdupq_n_u32(m))}; }
  static RIGSTREAM_INLINE I32x4 bit_xor(I32x4 a, I32x4 b) { return I32x4{veorq_u32(a.v, b.v)}; }
  static RIGSTREAM_INLINE void widen_lanes(Planes p, uint32_t k, I32x4 out[4]) {
    const uint16x8_t v = vreinterpretq_u16_u32(p.v);
    const uint16x8_t lo = vandq_u16(v, vdupq_n_u16(0xff)), hi = vshrq_n_u16(v, 8);
    const int32x4_t count = vdupq_n_s32(static_cast<int32_t>(k));
    out[0].v = vshlq_u32(vmovl_u16(vget_low_u16(lo)), count);
    out[1].v = vshlq_u32(vmovl_u16(vget_high_u16(lo)), count);
    out[2].v = vshlq_u32(vmovl_u16(vget_low_u16(hi)), count);
    out[3].v = vshlq_u32(vmovl_u16(vget_high_u16(hi)), count);
  }
  static RIGSTREAM_INLINE void transpose(I32x4& a, I32x4& b, I32x4& c, I32x4& d) {
    const uint32x4x2_t ab = vtrnq_u32(a.v, b.v), cd = vtrnq_u32(c.v, d.v);
    a.v = vcombine_u32(vget_low_u32(ab.val[0]), vget_low_u32(cd.val[0]));
    b.v = vcombine_u32(vget_low_u32(ab.val[1]), vget_low_u32(cd.val[1]));
    c.v = vcombine_u32(vget_high_u32(ab.val[0]), vget_high_u32(cd.val[0]));
    d.v = vcombine_u32(vget_high_u32(ab.val[1]), vget_high_u32(cd.val[1]));
  }
  static RIGSTREAM_INLINE void store_scaled(float* out, I32x4 v, float scale) {
#if defined(__aarch64__)
    vst1q_f32(out, vmulq_f32(vdupq_n_f32(scale), vcvtq_f32_s32(vreinterpretq_s32_u32(v.v))));
#else
    // ARMv7 NEON arithmetic always flushes subnormals to zero; the scalar unit does not.
    int32_t lanes[4];
    store(lanes, v);
    ScalarIsa::store_scaled(out, ScalarIsa::load(lanes), scale);
#endif
  }

  static RIGSTREAM_INLINE uint8x16_t u8(Bytes b) { return vreinterpretq_u8_u32(b.v); }
  static RIGSTREAM_INLINE int8x16_t s8(Bytes b) { return vreinterpretq_s8_u32(b.v); }
  static RIGSTREAM_INLINE Bytes bytes(uint8x16_t v) { return Bytes{vreinterpretq_u32_u8(v)}; }
  static RIGSTREAM_INLINE Bytes load_bytes(const void* p) { return bytes(vld1q_u8(static_cast<const uint8_t*>(p))); }
  static RIGSTREAM_INLINE Bytes splat_bytes(uint8_t x) { return bytes(vdupq_n_u8(x)); }
  static RIGSTREAM_INLINE Bytes equal(Bytes a, Bytes b) { return bytes(vceqq_u8(u8(a), u8(b))); }
  static RIGSTREAM_INLINE Bytes greater(Bytes a, Bytes b) { return bytes(vcgtq_s8(s8(a), s8(b))); }
  static RIGSTREAM_INLINE Bytes less(Bytes a, Bytes b) { return bytes(vcltq_s8(s8(a), s8(b))); }
  static RIGSTREAM_INLINE Bytes bit_and(Bytes a, Bytes b) { return bytes(vandq_u8(u8(a), u8(b))); }
  static RIGSTREAM_INLINE Bytes bit_or(Bytes a, Bytes b) { return bytes(vorrq_u8(u8(a), u8(b))); }
  static RIGSTREAM_INLINE Bytes add(Bytes a, Bytes b) { return bytes(vaddq_u8(u8(a), u8(b))); }
  // Four bits per lane of a mask (NEON has no byte movemask): lane i in bits 4i..4i+3.
  static RIGSTREAM_INLINE uint64_t nibble_mask(Bytes mask) {
    return vget_lane_u64(vreinterpret_u64_u8(vshrn_n_u16(vreinterpretq_u16_u32(mask.v), 4)), 0);
  }
  static RIGSTREAM_INLINE bool all_lanes(Bytes mask) { return nibble_mask(mask) == ~uint64_t{0}; }
  static RIGSTREAM_INLINE bool any_lanes(Bytes a) {  // any bytes, not only masks: fold, then test
    const uint8x8_t folded = vorr_u8(vget_low_u8(u8(a)), vget_high_u8(u8(a)));
    return vget_lane_u64(vreinterpret_u64_u8(folded), 0) != 0;
  }
  static RIGSTREAM_INLINE Bytes high_nibbles(Bytes a) { return bytes(vshrq_n_u8(u8(a), 4)); }
  static RIGSTREAM_INLINE Bytes lookup16(Bytes table, Bytes index) {
#if defined(__aarch64__)
    return bytes(vqtbl1q_u8(u8(table), u8(index)));
#else
    const uint8x16_t t = u8(table), i = u8(index);
    const uint8x8x2_t halves = {{vget_low_u8(t), vget_high_u8(t)}};
    return bytes(vcombine_u8(vtbl2_u8(halves, vget_low_u8(i)), vtbl2_u8(halves, vget_high_u8(i))));
#endif
  }
  static RIGSTREAM_INLINE uint32_t first_lane(Bytes mask) {
    const uint64_t bits = nibble_mask(mask);
    return bits ? static_cast<uint32_t>(__builtin_ctzll(bits)) / 4 : 16;
  }
  static RIGSTREAM_INLINE void store_sextet_groups(Bytes sextets, uint8_t* out) {
    const uint16x8_t s = vreinterpretq_u16_u32(sextets.v);
    const uint16x8_t pairs = vorrq_u16(vshlq_n_u16(vandq_u16(s, vdupq_n_u16(0xff)), 6), vshrq_n_u16(s, 8));
    const uint32x4_t p = vreinterpretq_u32_u16(pairs);
    const uint32x4_t lanes = vorrq_u32(vshlq_n_u32(vandq_u32(p, vdupq_n_u32(0xffff)), 12), vshrq_n_u32(p, 16));
    // Lane value b0 << 16 | b1 << 8 | b2 is [b2 b1 b0 0] in memory; the 12 bytes in order first.
    const uint8x16_t b = vreinterpretq_u8_u32(lanes);
    const uint8x8x2_t table = {{vget_low_u8(b), vget_high_u8(b)}};
    static const uint8_t kLow[8] = {2, 1, 0, 6, 5, 4, 10, 9}, kHigh[8] = {8, 14, 13, 12, 3, 7, 11, 15};
    vst1_u8(out, vtbl2_u8(table, vld1_u8(kLow)));
    vst1_u8(out + 8, vtbl2_u8(table, vld1_u8(kHigh)));
  }
#endif
};
#endif  // RIGSTREAM_HAVE_SIMD

}  // namespace simd
}  // namespace rigstream
