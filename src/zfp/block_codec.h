// Decoding one zfp block (codec 5): embedded bit-plane decoding of the coefficients, the
// negabinary-to-two's-complement map, the coefficient order, and the inverse decorrelating
// transforms (lossy and reversible). Written from zfp's published description of its algorithm.
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

#include "zfp/bit_reader.h"
#include "zfp/permutations.h"
#include "simd/simd.h"

namespace rigstream {
namespace zfp {

// The vector layer's kernels (src/simd/simd.h). The default one is SimdIsa when the target has
// one of its instruction sets, unless RIGSTREAM_ZFP_SCALAR is defined (CMake option
// RIGSTREAM_ZFP_SCALAR).
using simd::ScalarIsa;
#if defined(RIGSTREAM_HAVE_SIMD)
using simd::SimdIsa;
#endif
#if defined(RIGSTREAM_HAVE_SIMD) && !defined(RIGSTREAM_ZFP_SCALAR)
using DefaultIsa = simd::SimdIsa;
#else
using DefaultIsa = simd::ScalarIsa;
#endif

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

// The number of zeros below the lowest one of a window, at most 63: a sentinel bit stands in
// for "no one" (64), which no caller tells apart from 63 since every count is compared with
// limits up to kWindowBits. (ctz of 0 is undefined, so `w ? ctz(w) : 64` costs a test and a
// select per run.)
RIGSTREAM_INLINE uint32_t zeros_before_one(uint64_t w) {
  return static_cast<uint32_t>(__builtin_ctzll(w | (uint64_t{1} << 63)));
}

// Reads the zeros of a run-length code up to and including its terminating one, a window of
// bits at a time: each zero moves to the next coefficient, and the run also ends without a one
// when the last coefficient or the bit budget is reached (the one is then implied, as in zfp).
// Returns the coefficient the run stops at; `bits` is the budget left.
template <uint32_t Size>
RIGSTREAM_INLINE uint32_t skip_zero_run(BitReader& in, uint32_t n, uint32_t& bits) {
  constexpr uint32_t window = BitReader::kWindowBits;
  for (;;) {
    const uint32_t limit = (Size - 1 - n) < bits ? (Size - 1 - n) : bits;
    if (limit == 0) return n;
    const uint32_t zeros = zeros_before_one(in.peek());
    if (zeros >= limit && limit <= window) {  // out of room before any one
      in.advance(limit);
      bits -= limit;
      return n + limit;
    }
    if (zeros < window) {  // a one ends the run (zeros < limit)
      in.advance(zeros + 1);
      bits -= zeros + 1;
      return n + zeros;
    }
    in.advance(window);  // a whole window of zeros: continue after it
    bits -= window;
    n += window;
  }
}

// How a block of up to 16 coefficients reads its bit planes:
//   checked     a window per plane, bounds-tested (BitReader::peek)
//   inside      a window per plane without the test: the caller made sure the block's most bits
//               lie inside the input (BitReader::has_room)
//   one_window  one bounds-tested window for the whole block: its budget (maxbits) fits one,
//               as in fixed-rate float streams of up to 16 bits a value in 1D (4 x 16 - 9 header
//               bits = 55 <= 57) or 4 in 2D
enum class PlaneReads { checked, inside, one_window };

// One bit plane of a block of up to 16 coefficients from the window `w` (the next bit in bit 0):
// the n known coefficients' bits verbatim, then the group tests and runs. A plane takes at most
// n + 2 (Size - n) + 1 <= 2 Size + 1 = 33 bits, so one window always holds it and the loop needs
// no refill. Returns the plane as a mask; `w` is shifted past the plane and `n` updated. With a
// `Budget` the plane's bits are taken from `bits` (the bits left); without one (maxbits no block
// can reach) they are added to `used` instead: one counter, whichever the caller needs.
template <uint32_t Size, bool Budget>
RIGSTREAM_INLINE uint64_t plane_from_window(uint64_t& w, uint32_t& used, uint32_t& n, uint32_t& bits) {
  static_assert(2 * Size + 1 <= BitReader::kWindowBits, "a plane must fit one window");
  const uint32_t m = !Budget || n < bits ? n : bits;
  if (Budget) bits -= m;
  if (!Budget) used += m;
  uint64_t x = w & ((uint64_t{1} << m) - 1);  // m <= Size < 64
  w >>= m;
  while (n < Size && (!Budget || bits)) {
    if (Budget) --bits;
    if (!Budget) ++used;
    const bool significant = w & 1;
    w >>= 1;
    if (!significant) break;
    const uint32_t limit = !Budget || (Size - 1 - n) < bits ? (Size - 1 - n) : bits;
    const uint32_t zeros = zeros_before_one(w);
    const uint32_t run = zeros < limit ? zeros : limit;  // zeros before the next significant one
    const uint32_t consumed = zeros < limit ? zeros + 1 : limit;  // its one, unless implied
    w >>= consumed;
    if (Budget) bits -= consumed;
    if (!Budget) used += consumed;
    n += run;
    x |= uint64_t{1} << n;
    ++n;
  }
  return x;
}

// One bit plane of a block of up to 16 coefficients from a window of its own (`bits` is only
// read and updated with a `Budget`).
template <uint32_t Size, bool Budget, PlaneReads Reads>
RIGSTREAM_INLINE uint64_t decode_small_plane(BitReader& in, uint32_t& n, uint32_t& bits) {
  uint64_t w = Reads == PlaneReads::inside ? in.peek_inside() : in.peek();
  const uint32_t before = bits;
  uint32_t used = 0;
  const uint64_t x = plane_from_window<Size, Budget>(w, used, n, bits);
  in.advance(Budget ? before - bits : used);
  return x;
}

// One bit plane of a larger block, read bit by bit and run by run.
template <uint32_t Size>
RIGSTREAM_INLINE uint64_t decode_large_plane(BitReader& in, uint32_t& n, uint32_t& bits) {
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
  return x;
}

// Where decode_ints adds the planes collected in byte lanes (the lowest of them is plane k):
// 32-bit coefficients stay in vector registers, 64-bit ones (float64 fields) are added lane by lane.
template <class Isa, class UInt, uint32_t Size, bool InBlockOrder = false>
struct CoefficientSink {
  static_assert(!InBlockOrder, "64-bit coefficients are stored in coding order");
  static constexpr uint32_t kChunks = (Size + 15) / 16;
  UInt value[kChunks * 16] = {};
  RIGSTREAM_INLINE void add(const typename Isa::Planes* lanes, uint32_t k) {
    for (uint32_t j = 0; j < kChunks; ++j) {
      uint8_t bytes[16];
      Isa::store_lanes(lanes[j], bytes);
      for (uint32_t i = 0; i < 16; ++i) value[16 * j + i] |= static_cast<UInt>(static_cast<UInt>(bytes[i]) << k);
    }
  }
  RIGSTREAM_INLINE void store(UInt* data) const { std::memcpy(data, value, Size * sizeof(UInt)); }
};

// The byte shuffle (Isa::reorder_lanes) that moves the 16 coefficients of a 2D block from their
// coding order to their block positions (permutations.h), in the Isa's lane layout.
template <class Isa>
struct BlockOrderLanes {
  uint8_t index[16];
  constexpr BlockOrderLanes() : index() {
    for (uint32_t c = 0; c < 16; ++c)
      index[Isa::lane_of(Order<2>::value[c])] = static_cast<uint8_t>(Isa::lane_of(c));
  }
};

// `InBlockOrder` (2D blocks, where Isa::kReordersLanes): the lanes are reordered before they are
// widened, so store() writes the coefficients at their block positions: one shuffle per eight
// planes instead of a scattered store per coefficient and block.
template <class Isa, uint32_t Size, bool InBlockOrder>
struct CoefficientSink<Isa, uint32_t, Size, InBlockOrder> {
  static constexpr uint32_t kChunks = (Size + 15) / 16;
  static_assert(!InBlockOrder || Size == 16, "block order is for 2D blocks");
  typename Isa::I32x4 value[4 * kChunks];
  CoefficientSink() {
    for (auto& v : value) v = Isa::splat(0);
  }
  RIGSTREAM_INLINE void add(const typename Isa::Planes* lanes, uint32_t k) {
    for (uint32_t j = 0; j < kChunks; ++j) {
      typename Isa::I32x4 wide[4];
      if constexpr (InBlockOrder) {
        static constexpr BlockOrderLanes<Isa> order{};
        Isa::widen_lanes(Isa::reorder_lanes(lanes[j], Isa::load_bytes(order.index)), k, wide);
      } else {
        Isa::widen_lanes(lanes[j], k, wide);
      }
      for (uint32_t v = 0; v < 4; ++v) value[4 * j + v] = Isa::bit_or(value[4 * j + v], wide[v]);
    }
  }
  RIGSTREAM_INLINE void store(uint32_t* data) const {
    if constexpr (Size >= 16) {
      for (uint32_t v = 0; v < Size / 4; ++v) Isa::store(reinterpret_cast<int32_t*>(data) + 4 * v, value[v]);
    } else {
      int32_t block[4];
      Isa::store(block, value[0]);
      std::memcpy(data, block, Size * sizeof(uint32_t));
    }
  }
};

// Planes collected in byte lanes (Isa::Planes, 16 coefficients each), for blocks of up to 64
// coefficients: every eighth plane the lanes are widened, shifted to their plane and added to
// the coefficients (CoefficientSink), instead of adding every set bit to its coefficient.
template <class Isa, class UInt, uint32_t Size, bool InBlockOrder>
struct LanePlanes {
  static constexpr uint32_t kChunks = (Size + 15) / 16;
  typename Isa::Planes lanes[kChunks];
  CoefficientSink<Isa, UInt, Size, InBlockOrder> sink;
  LanePlanes() {
    for (auto& l : lanes) l = Isa::no_planes();
  }
  // Plane k. k starts at a multiple of 8 and drops by one a plane, so every eighth plane it is
  // one again: no counter of its own (in WASM every live counter of the plane loop is a stack slot).
  RIGSTREAM_INLINE void push(uint64_t plane, uint32_t k) {
    for (uint32_t j = 0; j < kChunks; ++j) lanes[j] = Isa::push_plane(lanes[j], static_cast<uint32_t>(plane >> (16 * j)) & 0xffff);
    if (k % 8 == 0) {
      sink.add(lanes, k);
      for (auto& l : lanes) l = Isa::no_planes();
    }
  }
  // `count` planes of Size bits from k - 1 down, the first in the lowest bits of `planes`.
  RIGSTREAM_INLINE void push_verbatim(uint64_t planes, uint32_t count, uint32_t& k) {
    for (; count; --count) {
      push(planes & ((uint64_t{1} << Size) - 1), --k);
      planes >>= Size;
    }
  }
  // k: the lowest plane pushed.
  RIGSTREAM_INLINE void store(UInt* data, uint32_t k) {
    if (k % 8 != 0) sink.add(lanes, k);  // the planes since the last add
    sink.store(data);
  }
};

// The planes of a 1D block of 32-bit coefficients (four of them, at most 32 planes) as the
// nibbles of a 128-bit shift register: a plane is two shifts and two ORs of scalar code, where
// a vector push (Isa::push_plane) is a broadcast, constants that V8 builds anew in every
// iteration and a flush every eighth plane. After the last push, nibble q holds plane k + q (k:
// the lowest plane pushed); bit i of a nibble is coefficient i's.
template <class Isa>
struct NibblePlanes {
  uint64_t low = 0, high = 0;
  RIGSTREAM_INLINE void push(uint64_t plane, uint32_t /*k*/) {
    high = (high << 4) | (low >> 60);
    low = (low << 4) | plane;
  }
  // `count` planes of 4 bits from k - 1 down, the first in the lowest nibble of `planes` (as
  // they follow in the stream), all at once: their nibbles reversed (the last lowest, as push
  // leaves them) and shifted in. They come from one window, so count <= 15 and every shift
  // below is under 64.
  RIGSTREAM_INLINE void push_verbatim(uint64_t planes, uint32_t count, uint32_t& k) {
    static_assert((BitReader::kWindowBits + 3) / 4 <= 15, "a window holds at most 15 planes of 4 bits");
    if (count == 0) return;
    k -= count;
    uint64_t x = simd::reverse_bytes(planes);
    x = ((x >> 4) & 0x0f0f0f0f0f0f0f0full) | ((x & 0x0f0f0f0f0f0f0f0full) << 4);  // nibbles reversed
    x >>= 64 - 4 * count;
    const uint32_t shift = 4 * count;  // 4..60
    high = (high << shift) | (low >> (64 - shift));
    low = (low << shift) | x;
  }
  // k: the lowest plane pushed. The 4x4 bit matrix of every 16-bit group is transposed (group
  // g's nibble i: coefficient i's bits of planes 4g .. 4g + 3 above k), then the 4x4 matrix of
  // nibbles of each 64-bit word, which leaves coefficient i's planes k .. k + 15 in 16-bit group
  // i of `low`, in bit order, and its planes k + 16 .. k + 31 in group i of `high`.
  RIGSTREAM_INLINE void store(uint32_t* data, uint32_t k) const {
    if constexpr (Isa::kReordersLanes) {
      // Both words in one vector: the swaps that stay inside 32-bit lanes as vector operations,
      // the last (bytes 1, 3 with 4, 6 of each word) and the gathering of each coefficient's
      // two 16-bit groups as one byte shuffle.
      // The words by value, so that lane 0 holds the low half on any byte order (the byte
      // shuffle indexes register bytes, which are little-endian in every lane layout here).
      const int32_t words[4] = {static_cast<int32_t>(low), static_cast<int32_t>(low >> 32),
                                static_cast<int32_t>(high), static_cast<int32_t>(high >> 32)};
      auto x = Isa::load(words);
      for (const Swap& swap : kInLaneSwaps) {
        const auto t = Isa::bit_and(Isa::bit_xor(x, Isa::shr(x, swap.shift)), swap.mask);
        x = Isa::bit_xor(x, Isa::bit_xor(t, Isa::shl(t, swap.shift)));
      }
      static constexpr uint8_t kGather[16] = {0, 4, 8, 12, 2, 6, 10, 14, 1, 5, 9, 13, 3, 7, 11, 15};
      x = Isa::reorder_bytes(x, Isa::load_bytes(kGather));
      // k + the planes pushed <= 32; k = 32 (no planes) shifts zeros, whatever the lanes do with 32
      Isa::store(reinterpret_cast<int32_t*>(data), Isa::shl(x, k));
    } else {
      const uint64_t lo = transpose_nibbles(low), hi = transpose_nibbles(high);
      for (uint32_t i = 0; i < 4; ++i) {
        const uint32_t planes = static_cast<uint32_t>((lo >> (16 * i)) & 0xffff) | static_cast<uint32_t>(hi >> (16 * i)) << 16;
        data[i] = static_cast<uint32_t>(uint64_t{planes} << k);  // k = 32: no planes, 0
      }
    }
  }
  // The transpose as delta swaps (the bits under `mask` trade places with those `shift` above
  // them). The first three stay inside 32-bit halves: the 4x4 bit matrix of each 16-bit group
  // (1-bit, then 2-bit pairs), then nibble pairs of the nibble matrix; the last swaps byte pairs.
  struct Swap {
    uint32_t shift, mask;  // the mask of a 32-bit half
  };
  static constexpr Swap kInLaneSwaps[3] = {{3, 0x0a0a0a0au}, {6, 0x00cc00ccu}, {12, 0x0000f0f0u}};
  static RIGSTREAM_INLINE uint64_t delta_swap(uint64_t x, uint32_t shift, uint64_t mask) {
    const uint64_t t = (x ^ (x >> shift)) & mask;
    return x ^ t ^ (t << shift);
  }
  static RIGSTREAM_INLINE uint64_t transpose_nibbles(uint64_t x) {
    constexpr uint64_t kBothHalves = 0x0000000100000001ull;
    x = delta_swap(x, kInLaneSwaps[0].shift, kInLaneSwaps[0].mask * kBothHalves);
    x = delta_swap(x, kInLaneSwaps[1].shift, kInLaneSwaps[1].mask * kBothHalves);
    x = delta_swap(x, kInLaneSwaps[2].shift, kInLaneSwaps[2].mask * kBothHalves);
    return delta_swap(x, 24, 0x00000000ff00ff00ull);
  }
};

// Decodes up to `maxbits` bits of bit planes (most significant first, at most `maxprec` of them)
// of `Size` unsigned coefficients. Returns the bits consumed. Plane k holds bit k of every
// coefficient: first the bits of the n coefficients already known to be significant, verbatim,
// then a unary run-length code for where the next significant coefficients are.
template <class Isa, class UInt, uint32_t Size, bool Budget, PlaneReads Reads = PlaneReads::checked,
          bool InBlockOrder = false>
RIGSTREAM_INLINE uint32_t decode_ints(BitReader& stream, uint32_t maxbits, uint32_t maxprec, UInt* data) {
  static_assert(Size <= 64, "use decode_many_ints");
  constexpr uint32_t intprec = 8 * sizeof(UInt);
  // A local copy keeps the reader in registers: stores through `data` could otherwise alias it.
  BitReader in = stream;
  const uint32_t kmin = intprec > maxprec ? intprec - maxprec : 0;
  // Without a budget (only small blocks: decode_coefficients) a block cannot run out of bits,
  // so the loop keeps one counter less and the bits used are the distance moved.
  uint32_t bits = maxbits;
  constexpr bool kNibbles = Size == 4 && intprec == 32;
  std::conditional_t<kNibbles, NibblePlanes<Isa>, LanePlanes<Isa, UInt, Size, InBlockOrder>> planes;
  uint32_t n = 0;
  uint32_t k = intprec;
  static_assert(Reads != PlaneReads::one_window || (Budget && Size <= 16), "one window needs a budget");
  uint64_t window = Reads == PlaneReads::one_window ? in.peek() : 0;
  uint32_t unused = 0;  // one_window has a budget: plane_from_window counts in `bits`
  // One window: once every coefficient is significant, a plane is its Size bits verbatim and
  // nothing else, so the rest of the window is whole planes (the last cut short by the budget).
  constexpr bool kVerbatimTail = Reads == PlaneReads::one_window;
  while ((!Budget || bits) && k > kmin && (!kVerbatimTail || n < Size)) {
    --k;
    uint64_t x;
    if constexpr (Reads == PlaneReads::one_window) {
      x = plane_from_window<Size, Budget>(window, unused, n, bits);
    } else if constexpr (Size <= 16) {
      x = decode_small_plane<Size, Budget, Reads>(in, n, bits);
    } else {
      x = decode_large_plane<Size>(in, n, bits);
    }
    planes.push(x, k);
  }
  if constexpr (kVerbatimTail) {
    const uint32_t tail = bits < Size * (k - kmin) ? bits : Size * (k - kmin);
    bits -= tail;
    planes.push_verbatim(window & BitReader::low_mask(tail), (tail + Size - 1) / Size, k);
  }
  planes.store(data, k);
  if (Reads == PlaneReads::one_window) in.advance(maxbits - bits);
  // Only the position goes back (the caller's reader still holds where the block began): what
  // stays live through the loop is what it uses, one register each (in WASM a spilled one costs
  // a store and a reload per plane).
  const uint32_t used = Budget ? maxbits - bits : static_cast<uint32_t>(in.position() - stream.position());
  stream.seek(in.position());
  return used;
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

// `InBlockOrder`: see CoefficientSink (2D float blocks, where Isa::kReordersLanes); `data` is
// then in block order, else in coding order.
template <class Isa, class UInt, uint32_t Size, bool InBlockOrder = false>
uint32_t decode_coefficients(BitReader& in, uint32_t maxbits, uint32_t maxprec, UInt* data) {
  if constexpr (Size <= 16) {
    // Fixed-accuracy and fixed-precision streams have a budget no block can use up: every plane
    // takes at most 2 Size + 1 bits. Such blocks decode without tracking it.
    // A block that cannot reach the end of the input reads its planes without bounds tests
    // (all but the last few blocks of a stream).
    constexpr uint32_t most_bits = 8 * sizeof(UInt) * (2 * Size + 1);
    constexpr PlaneReads inside = PlaneReads::inside, checked = PlaneReads::checked;
    if (maxbits >= most_bits) {
      if (in.has_room(most_bits))
        return decode_ints<Isa, UInt, Size, false, inside, InBlockOrder>(in, maxbits, maxprec, data);
      return decode_ints<Isa, UInt, Size, false, checked, InBlockOrder>(in, maxbits, maxprec, data);
    }
    if (maxbits <= BitReader::kWindowBits)
      return decode_ints<Isa, UInt, Size, true, PlaneReads::one_window, InBlockOrder>(in, maxbits, maxprec, data);
    if (in.has_room(maxbits))
      return decode_ints<Isa, UInt, Size, true, inside, InBlockOrder>(in, maxbits, maxprec, data);
    return decode_ints<Isa, UInt, Size, true, checked, InBlockOrder>(in, maxbits, maxprec, data);
  } else if constexpr (Size <= 64) {
    static_assert(!InBlockOrder, "block order is for 2D blocks");
    return decode_ints<Isa, UInt, Size, true>(in, maxbits, maxprec, data);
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
// The same for the four 32-bit coefficients of a vector (float blocks).
template <class Isa>
RIGSTREAM_INLINE typename Isa::I32x4 from_negabinary_lanes(typename Isa::I32x4 x) {
  constexpr uint32_t mask = Traits<float>::negabinary_mask;
  return Isa::sub(Isa::bit_xor(x, mask), Isa::splat(mask));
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

// The lifts on four vectors: lane i of x, y, z, w are one 4-value line of the block.
struct InverseLift {
  template <class Isa, class V = typename Isa::I32x4>
  static RIGSTREAM_INLINE void apply(V& x, V& y, V& z, V& w) {
    y = Isa::add(y, Isa::sar1(w));
    w = Isa::sub(w, Isa::sar1(y));
    y = Isa::add(y, w);
    w = Isa::sub(Isa::add(w, w), y);
    z = Isa::add(z, x);
    x = Isa::sub(Isa::add(x, x), z);
    y = Isa::add(y, z);
    z = Isa::sub(Isa::add(z, z), y);
    w = Isa::add(w, x);
    x = Isa::sub(Isa::add(x, x), w);
  }
};
struct ReversibleInverseLift {
  template <class Isa, class V = typename Isa::I32x4>
  static RIGSTREAM_INLINE void apply(V& x, V& y, V& z, V& w) {
    w = Isa::add(w, z);
    z = Isa::add(z, y);
    w = Isa::add(w, z);
    y = Isa::add(y, x);
    z = Isa::add(z, y);
    w = Isa::add(w, z);
  }
};

// Lifts along x of one 4x4 slice held as its rows: transposed, lifted as columns, transposed back.
template <class Isa, class Lift, class V = typename Isa::I32x4>
RIGSTREAM_INLINE void lift_rows(V* row) {
  Isa::transpose(row[0], row[1], row[2], row[3]);
  Lift::template apply<Isa>(row[0], row[1], row[2], row[3]);
  Isa::transpose(row[0], row[1], row[2], row[3]);
}

// inverse_transform for 2D and 3D blocks of 32-bit integers, four lines at a time: a block is
// rows of 4 (x fastest), so lifts along y and z combine whole rows, and lifts along x run on
// transposed 4x4 slices. Same order of axes as inverse_transform, so the same integers.
template <class Isa, int Dims, class Lift>
RIGSTREAM_INLINE void inverse_transform_rows(int32_t* p) {
  static_assert(Dims == 2 || Dims == 3, "rows of 2D and 3D blocks");
  constexpr uint32_t kRows = Dims == 2 ? 4 : 16;
  typename Isa::I32x4 row[kRows];
  for (uint32_t r = 0; r < kRows; ++r) row[r] = Isa::load(p + 4 * r);
  if constexpr (Dims == 3)
    for (uint32_t y = 0; y < 4; ++y) Lift::template apply<Isa>(row[y], row[4 + y], row[8 + y], row[12 + y]);
  for (uint32_t z = 0; z < kRows / 4; ++z)
    Lift::template apply<Isa>(row[4 * z], row[4 * z + 1], row[4 * z + 2], row[4 * z + 3]);
  for (uint32_t z = 0; z < kRows / 4; ++z) lift_rows<Isa, Lift>(row + 4 * z);
  for (uint32_t r = 0; r < kRows; ++r) Isa::store(p + 4 * r, row[r]);
}

}  // namespace zfp
}  // namespace rigstream
