// fuzz/fuzz_input.h — helpers shared by the fuzz targets (header-only, no libFuzzer dependency,
// so every target also builds with the replay main under GCC).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "rigstream/error.h"

namespace fuzz {

// Reads integers from the front of the fuzzer's bytes; once they run out every read gives 0, so
// a short input is still a valid (small) choice of parameters.
class Input {
 public:
  Input(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint32_t u16() { return uint32_t{byte()} | uint32_t{byte()} << 8; }
  uint32_t u32() { return u16() | u16() << 16; }
  uint64_t u64() { return uint64_t{u32()} | uint64_t{u32()} << 32; }
  // A value in [lo, hi] (hi - lo < 2^32).
  uint32_t range(uint32_t lo, uint32_t hi) {
    const uint64_t span = uint64_t{hi} - lo + 1;
    return lo + static_cast<uint32_t>(u32() % span);
  }
  bool flag() { return byte() & 1; }
  size_t remaining() const { return size_ - pos_; }
  const uint8_t* rest() const { return data_ + pos_; }
  void skip(size_t n) { pos_ = n > remaining() ? size_ : pos_ + n; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

// A broken invariant: print why and abort, which libFuzzer and ctest both report as a failure.
[[noreturn]] inline void fail(const char* what, const char* detail = "") {
  std::fprintf(stderr, "fuzz invariant broken: %s %s\n", what, detail);
  std::abort();
}

inline void require(bool condition, const char* what, const char* detail = "") {
  if (!condition) fail(what, detail);
}

// Every error a decoder returns must carry one of the documented codes and a message.
inline void require_documented(const rigstream::Error& e) {
  const auto code = static_cast<int32_t>(e.code);
  require(code >= 1 && code < rigstream::kErrorCodeCount, "error code outside the enum",
          e.message.c_str());
  require(!e.message.empty(), "error without a message");
}

}  // namespace fuzz
