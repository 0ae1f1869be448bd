// A bounds-checked reader of zfp's bit stream: 64-bit little-endian words, bits taken from the
// least significant end first (zfp's default stream word). Reads past the end never touch memory
// outside the input: they yield zero bits, and callers compare position() with size_bits() after
// each block (every read is bounded, so a block cannot run away before that check).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__GNUC__)
#define RIGSTREAM_INLINE inline __attribute__((always_inline))
#else
#define RIGSTREAM_INLINE inline
#endif

namespace rigstream {
namespace zfp {

class BitReader {
 public:
  BitReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  // Position in bits from the start of the input.
  uint64_t position() const { return consumed_words_ * 64 - available_; }
  bool past_end() const { return position() > size_bits(); }
  uint64_t size_bits() const { return static_cast<uint64_t>(size_) * 8; }

  RIGSTREAM_INLINE uint32_t read_bit() {
    if (available_ == 0) refill();
    const uint32_t bit = static_cast<uint32_t>(buffer_ & 1u);
    buffer_ >>= 1;
    --available_;
    return bit;
  }

  // Reads n <= 64 bits; the first bit read is the least significant of the result.
  RIGSTREAM_INLINE uint64_t read_bits(uint32_t n) {
    if (n <= available_) {
      if (n == 0) return 0;
      const uint64_t value = buffer_ & low_mask(n);
      buffer_ = n == 64 ? 0 : buffer_ >> n;
      available_ -= n;
      return value;
    }
    const uint32_t have = available_;
    uint64_t value = buffer_;  // `have` valid low bits (have < n <= 64)
    refill();
    const uint32_t need = n - have;  // 1..64
    value |= (buffer_ & low_mask(need)) << have;
    buffer_ = need == 64 ? 0 : buffer_ >> need;
    available_ = 64 - need;
    return value;
  }

  // Skips n bits (n may be large: zfp pads blocks to minbits).
  void skip(uint64_t n) { seek(position() + n); }

  void seek(uint64_t bit) {
    const uint64_t word = bit / 64;
    const uint32_t offset = static_cast<uint32_t>(bit % 64);
    consumed_words_ = word;
    available_ = 0;
    buffer_ = 0;
    if (offset) {
      refill();
      buffer_ >>= offset;
      available_ = 64 - offset;
    }
  }

  // Direct access to the buffered bits: lets the run-length decoder scan runs of zeros a word
  // at a time instead of bit by bit.
  uint32_t available() const { return available_; }
  uint64_t peek_buffer() const { return buffer_; }
  RIGSTREAM_INLINE void consume(uint32_t n) {  // n <= available()
    buffer_ = n == 64 ? 0 : buffer_ >> n;
    available_ -= n;
  }
  RIGSTREAM_INLINE void refill() {
    const uint64_t offset = consumed_words_ * 8;
    ++consumed_words_;
    available_ = 64;
    if (offset + 8 <= size_) {
      uint64_t w;
      std::memcpy(&w, data_ + offset, 8);
      buffer_ = from_little_endian(w);
    } else {
      buffer_ = partial_word(offset);
    }
  }

 private:
  static uint64_t low_mask(uint32_t n) { return n >= 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1; }

  static uint64_t from_little_endian(uint64_t w) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    return __builtin_bswap64(w);
#else
    return w;
#endif
  }

  // The last word of an input whose size is not a multiple of 8, or a word past the end.
  uint64_t partial_word(uint64_t offset) const {
    uint64_t w = 0;
    for (uint64_t i = 0; i < 8; ++i) {
      if (offset + i < size_) {
        w |= static_cast<uint64_t>(data_[offset + i]) << (8 * i);
      }
    }
    return w;
  }

  const uint8_t* data_;
  size_t size_;
  uint64_t consumed_words_ = 0;  // words loaded so far
  uint64_t buffer_ = 0;
  uint32_t available_ = 0;       // valid bits left in buffer_
};

}  // namespace zfp
}  // namespace rigstream
