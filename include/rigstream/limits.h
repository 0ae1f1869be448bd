// rigstream/limits.h — resource caps applied to untrusted input before anything is allocated.
//
// Every count read from a segment (rigs, frames, joints, values, bytes) is checked against these
// with overflow-safe arithmetic before it is used. Defaults suit a live sports feed (23 rigs,
// a few seconds per segment) with generous headroom; callers may raise or lower any of them.
#pragma once

#include <cstdint>

namespace rigstream {

struct Limits {
  uint64_t max_input_bytes = 256ull << 20;       // whole segment JSON
  uint32_t max_rigs = 100000;                     // rigs in one segment
  uint64_t max_frames = 1ull << 20;               // frames in one segment (about 9.7 h at 30 fps)
  uint32_t max_joints = 1024;                     // numRot, numOff, numLen each
  uint64_t max_values_per_field = 64ull << 20;    // decoded floats in one field
  uint64_t max_total_values = 128ull << 20;       // decoded floats in one segment (512 MiB)
  uint32_t max_json_depth = 64;                   // nesting of objects/arrays (root object = 1)
};

}  // namespace rigstream
