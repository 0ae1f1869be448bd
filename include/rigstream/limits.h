// rigstream/limits.h — resource caps applied to untrusted input before anything is allocated.
//
// Every count read from a segment (rigs, frames, joints, values, bytes) is checked against these
// with overflow-safe arithmetic before it is used. The members, their types and defaults are the
// entries of RIGSTREAM_LIMITS (rigstream/codes.h), which also numbers them for the C ABI and names
// them for JavaScript; callers may raise or lower any of them.
#pragma once

#include <cstdint>

#include "rigstream/codes.h"

namespace rigstream {

struct Limits {
#define RIGSTREAM_X_MEMBER(index, member, js_name, upper, type, value) type member = value;
  RIGSTREAM_LIMITS(RIGSTREAM_X_MEMBER)
#undef RIGSTREAM_X_MEMBER
};

// Number of caps: indices run from 0 to kLimitCount - 1.
#define RIGSTREAM_X_COUNT(index, member, js_name, upper, type, value) +1
constexpr int kLimitCount = 0 RIGSTREAM_LIMITS(RIGSTREAM_X_COUNT);
#undef RIGSTREAM_X_COUNT

}  // namespace rigstream
