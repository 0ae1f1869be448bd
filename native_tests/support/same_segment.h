// Exact equality of decode results, for checks that two decoding paths agree (SegmentDecoder
// against decode_segment): used by native_tests/test_segment_decoder.cpp and the segment fuzz
// targets (fuzz/segment_checks.h).
#pragma once

#include <cstring>

#include "rigstream/segment.h"

namespace rigstream_test {

// The same segment bit for bit: header, every rig's metadata and arena layout, and the values.
inline bool same_segment(const rigstream::Segment& a, const rigstream::Segment& b) {
  if (a.version != b.version || a.startFrame != b.startFrame || a.endFrame != b.endFrame ||
      std::memcmp(&a.fps, &b.fps, sizeof a.fps) != 0 || a.rigs.size() != b.rigs.size() ||
      a.arena.size() != b.arena.size())
    return false;
  for (size_t r = 0; r < a.rigs.size(); ++r) {
    const rigstream::Rig &x = a.rigs[r], &y = b.rigs[r];
    if (x.id != y.id || x.type != y.type || x.name != y.name || x.startFrame != y.startFrame ||
        x.endFrame != y.endFrame || x.numRot != y.numRot || x.numOff != y.numOff ||
        x.numLen != y.numLen)
      return false;
    for (int f = 0; f < rigstream::kFieldCount; ++f)
      if (x.fields[f].offset != y.fields[f].offset || x.fields[f].count != y.fields[f].count)
        return false;
  }
  return a.arena.empty() ||
         std::memcmp(a.arena.data(), b.arena.data(), a.arena.size() * sizeof(float)) == 0;
}

// The same error: code, path and message.
inline bool same_error(const rigstream::Error& a, const rigstream::Error& b) {
  return a.code == b.code && a.path == b.path && a.message == b.message;
}

}  // namespace rigstream_test
