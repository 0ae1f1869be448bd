// A bounds-checked reader of zfp's bit stream: 64-bit little-endian words, bits taken from the
// least significant end first (zfp's default stream word). Reads past the end never touch memory
// outside the input: they yield zero bits, and callers compare position() with size_bits() after
// each block (every read is bounded, so a block cannot run away before that check). The reader
// is a bit position over the bytes; every read is an unaligned 8-byte load at that position.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "simd/inline.h"

namespace rigstream {
namespace zfp {

class BitReader {
 public:
  // Bits peek() always holds: a load of 8 bytes at the byte of the position, shifted by up to 7.
  static constexpr uint32_t kWindowBits = 57;

  BitReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  // Position in bits from the start of the input.
  uint64_t position() const { return position_; }
  bool past_end() const { return position() > size_bits(); }
  uint64_t size_bits() const { return static_cast<uint64_t>(size_) * 8; }

  // The next kWindowBits (or more) bits without consuming them, the next bit in bit 0; bits past
  // the end of the input are zeros. One unaligned load: the block kernel decodes a whole bit
  // plane of a 2D block from one window instead of refilling a buffer bit by bit.
  RIGSTREAM_INLINE uint64_t peek() const {
    const uint64_t byte = position_ >> 3;
    uint64_t w;
    if (byte + 8 <= size_) {
      std::memcpy(&w, data_ + byte, 8);
      w = from_little_endian(w);
    } else {
      w = partial_word(byte);
    }
    return w >> (position_ & 7);
  }
  RIGSTREAM_INLINE void advance(uint64_t n) { position_ += n; }

  // Whether the next `bits` bits and the 8-byte loads that read them lie inside the input: a
  // caller that checks this once for a block's most bits may then use peek_inside() throughout.
  bool has_room(uint64_t bits) const { return (position_ + bits) / 8 + 8 <= size_; }
  // peek() without the bounds test, for positions has_room() vouched for.
  RIGSTREAM_INLINE uint64_t peek_inside() const {
    uint64_t w;
    std::memcpy(&w, data_ + (position_ >> 3), 8);
    return from_little_endian(w) >> (position_ & 7);
  }

  RIGSTREAM_INLINE uint32_t read_bit() {
    const uint32_t bit = static_cast<uint32_t>(peek() & 1u);
    ++position_;
    return bit;
  }

  // Reads n <= 64 bits; the first bit read is the least significant of the result.
  RIGSTREAM_INLINE uint64_t read_bits(uint32_t n) {
    if (n < kWindowBits) {
      const uint64_t value = peek() & low_mask(n);
      position_ += n;
      return value;
    }
    const uint64_t low = peek() & low_mask(32);
    position_ += 32;
    const uint64_t high = peek() & low_mask(n - 32);
    position_ += n - 32;
    return low | (high << 32);
  }

  // Skips n bits (n may be large: zfp pads blocks to minbits). Past the end is allowed: the
  // caller checks past_end() after each block.
  void skip(uint64_t n) { position_ += n; }
  void seek(uint64_t bit) { position_ = bit; }

  static uint64_t low_mask(uint32_t n) { return n >= 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1; }

 private:
  static uint64_t from_little_endian(uint64_t w) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    return __builtin_bswap64(w);
#else
    return w;
#endif
  }

  // The 8 bytes at `byte` where they reach past the end of the input (missing bytes are zeros).
  uint64_t partial_word(uint64_t byte) const {
    uint64_t w = 0;
    for (uint64_t i = 0; i < 8; ++i) {
      if (byte + i < size_) w |= static_cast<uint64_t>(data_[byte + i]) << (8 * i);
    }
    return w;
  }

  const uint8_t* data_;
  size_t size_;
  uint64_t position_ = 0;
};

}  // namespace zfp
}  // namespace rigstream
