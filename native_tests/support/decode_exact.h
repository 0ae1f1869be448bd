// Test support: decoding a segment from a heap buffer of exactly the text's size, so that any
// read past its end is an AddressSanitizer error (the suites run under ASan too).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigstream/segment.h"

namespace segtest {

inline rigstream::Result<rigstream::Segment> decode(const std::string& text,
                                                    const rigstream::DecodeOptions& options = {}) {
  std::vector<uint8_t> exact(text.begin(), text.end());
  return rigstream::decode_segment(exact.data(), exact.size(), options);
}

}  // namespace segtest
