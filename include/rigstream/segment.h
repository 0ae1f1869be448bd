// rigstream/segment.h — decoding a rig JSON v0.3.0 segment into float32 arrays.
//
// A Segment keeps every decoded float of every rig in one contiguous arena, so a wrapper (the
// WASM build) can hand out typed-array views without copying: each rig names its fields as
// (offset, count) ranges into Segment::arena.
//
// decode_segment() is safe for untrusted input: sizes, counts and frame ranges are checked
// against Limits with overflow-safe arithmetic before any allocation, and every error names the
// JSON path where it was found ("rigs[1].boneRot").
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rigstream/buffer.h"
#include "rigstream/codes.h"
#include "rigstream/error.h"
#include "rigstream/limits.h"
#include "rigstream/zfp_decoder.h"

namespace rigstream {

// A range of floats inside Segment::arena. count == 0 for an absent field.
struct FieldRange {
  uint64_t offset = 0;
  uint64_t count = 0;
};

// What the zfp stream of one field looked like (for `rigstream info` and diagnostics).
struct FieldInfo {
  bool present = false;
  uint64_t compressed_bytes = 0;  // after base64 decoding
  zfp::Header header;
};

// The entries of RIGSTREAM_FIELDS (rigstream/codes.h), in arena order.
enum class Field : uint8_t {
#define RIGSTREAM_X_ENUMERATOR(index, name, upper) name = index,
  RIGSTREAM_FIELDS(RIGSTREAM_X_ENUMERATOR)
#undef RIGSTREAM_X_ENUMERATOR
};
#define RIGSTREAM_X_COUNT(index, name, upper) +1
constexpr int kFieldCount = 0 RIGSTREAM_FIELDS(RIGSTREAM_X_COUNT);
#undef RIGSTREAM_X_COUNT
const char* field_name(Field field) noexcept;  // "loc", "boneRot", "boneOff", "boneLen"

// How many values a field must hold (docs/format.md, format decision 3): loc frames*3, boneRot
// frames*numRot*4, boneOff frames*numOff*3, boneLen numLen (once, not per frame). Stores it in
// `count` and returns true, or returns false when the product does not fit 64 bits (no such
// field can exist). The only statement of this rule: decoder, dump reader and fuzz checks use it.
constexpr bool expected_value_count(Field field, uint64_t frames, uint32_t numRot, uint32_t numOff,
                                    uint32_t numLen, uint64_t& count) noexcept {
  uint64_t per_frame = 0;
  switch (field) {
    case Field::loc: per_frame = 3; break;
    case Field::boneRot: per_frame = uint64_t{numRot} * 4; break;
    case Field::boneOff: per_frame = uint64_t{numOff} * 3; break;
    case Field::boneLen: count = numLen; return true;
  }
  if (per_frame != 0 && frames > UINT64_MAX / per_frame) return false;
  count = frames * per_frame;
  return true;
}

struct Rig {
  std::string id, type, name;
  int64_t startFrame = 0, endFrame = 0;  // inclusive; the header's unless the rig overrides
  uint32_t numRot = 0, numOff = 0, numLen = 0;
  FieldRange fields[kFieldCount];
  FieldInfo info[kFieldCount];
  // Bit (1 << Field) set for each field decoded (DecodeOptions::fields): a clear bit means the
  // field was not asked for, so its range is empty whatever the JSON holds; a set bit with
  // count 0 means the rig has no such values (numRot 0, ...).
  uint32_t decoded_fields = 0;

  // Unsigned arithmetic: exact for every range decode_segment accepts, even one spanning most of
  // the int64 range (a signed difference would overflow).
  uint64_t frame_count() const {
    return static_cast<uint64_t>(endFrame) - static_cast<uint64_t>(startFrame) + 1;
  }
  const FieldRange& field(Field f) const { return fields[static_cast<int>(f)]; }
  bool decoded(Field f) const { return (decoded_fields >> static_cast<int>(f)) & 1u; }
};

// expected_value_count() for a decoded rig's frame range and joint counts.
inline bool expected_value_count(Field field, const Rig& rig, uint64_t& count) noexcept {
  return expected_value_count(field, rig.frame_count(), rig.numRot, rig.numOff, rig.numLen, count);
}

// The fields `rig` has values for (a non-zero expected_value_count) that were not decoded: what
// sampling or posing it needs and lacks (bits field_bit(Field)). 0 for a rig decoded whole.
inline uint32_t missing_fields(const Rig& rig) noexcept {
  uint32_t missing = 0;
  for (int f = 0; f < kFieldCount; ++f) {
    uint64_t count = 0;
    const Field field = static_cast<Field>(f);
    if (!rig.decoded(field) && (!expected_value_count(field, rig, count) || count != 0))
      missing |= 1u << f;
  }
  return missing;
}

struct Segment {
  std::string version;
  int64_t startFrame = 0, endFrame = 0;
  double fps = 0;
  std::vector<Rig> rigs;
  FloatBuffer arena;  // every rig's loc, boneRot, boneOff, boneLen
  // Partial decodes only (DecodeOptions::partial): one error per rig left out, in rig order,
  // its path naming the rig ("rigs[1].boneRot"). Always empty after a strict decode.
  std::vector<Error> errors;
  // The id of each errors[i]'s rig as the JSON gave it ("" when it had none), so a player can
  // say which rig is missing.
  std::vector<std::string> error_rig_ids;

  const float* data(const FieldRange& r) const { return arena.data() + r.offset; }
};

// The mask of DecodeOptions::fields naming every field.
constexpr uint32_t kAllFields = (1u << kFieldCount) - 1;
constexpr uint32_t field_bit(Field field) { return 1u << static_cast<int>(field); }

// Which rigs a decode keeps (docs/format.md, "Selecting fields and rigs"): every rig when both
// lists are empty, otherwise the rigs whose id is in `ids` or whose type is in `types`. Rigs left
// out are checked like the others as far as the JSON goes, but their payloads are not decoded
// and they are not in Segment::rigs.
struct RigSelection {
  std::vector<std::string> ids, types;

  bool all() const { return ids.empty() && types.empty(); }
  bool selects(std::string_view id, std::string_view type) const;
};

struct DecodeOptions {
  Limits limits;
  bool strict_version = true;  // false: accept any version string (docs/format.md, decision 5)
  // The fields to decode (bits field_bit(Field)); the others skip base64 and zfp and read as
  // empty with Rig::decoded() false. Every JSON check still applies to them.
  uint32_t fields = kAllFields;
  RigSelection rigs;
  // true: a rig whose own data is bad (docs/format.md, "Partial decodes") is left out and its
  // error added to Segment::errors instead of failing the whole segment.
  bool partial = false;
  // For tests and fuzzing only: false hands the JSON parser the whole text instead of a copy
  // with the payload strings cut out (docs/format.md, "How a segment is parsed"). Results and
  // errors are the same either way; true is faster.
  bool cut_payloads = true;
};

// Parses and decodes a whole segment. `json` need not be NUL-terminated or padded.
// Safe for untrusted input. Allocates its JSON parser afresh: to decode many segments, use a
// SegmentDecoder (same results, same errors).
Result<Segment> decode_segment(const uint8_t* json, size_t size, const DecodeOptions& options = {});

// Decodes segment after segment, keeping its scratch memory (the input buffer of input_buffer(),
// the compact text the JSON parser reads and its buffers, the decoded payloads: about 2.9 bytes
// per input byte of a segment) between calls instead of allocating and faulting it in again each
// time; only each Segment's arena is new. Scratch is kept for
// inputs up to kMaxRetainedInputBytes; a larger input gets temporary buffers for that call, so
// one huge segment does not pin its memory. Not thread-safe: one decoder per thread.
class SegmentDecoder {
 public:
  static constexpr size_t kMaxRetainedInputBytes = size_t{4} << 20;

  SegmentDecoder();
  explicit SegmentDecoder(const DecodeOptions& options);
  ~SegmentDecoder();
  SegmentDecoder(SegmentDecoder&&) noexcept;
  SegmentDecoder& operator=(SegmentDecoder&&) noexcept;
  SegmentDecoder(const SegmentDecoder&) = delete;
  SegmentDecoder& operator=(const SegmentDecoder&) = delete;

  // Same contract as decode_segment() with options().
  Result<Segment> decode(const uint8_t* json, size_t size);

  // The input without a copy: input_buffer(capacity) returns this decoder's own buffer of at
  // least `capacity` bytes followed by the JSON parser's padding (kInputPadding), or nullptr when
  // out of memory; write the JSON into its first bytes, then decode_in_place(size) with size <=
  // capacity parses it where it lies (as decode() parses the caller's bytes). The buffer stays
  // valid until the next input_buffer(), decode(), release_memory() or destruction; after
  // decode_in_place() its contents are unspecified. A buffer larger than
  // kMaxRetainedInputBytes is freed by decode_in_place(). Errors: invalid_argument when size
  // exceeds the capacity asked for (or no buffer was asked for), otherwise as decode().
  static constexpr size_t kInputPadding = 64;  // SIMDJSON_PADDING (checked in segment.cpp)
  uint8_t* input_buffer(size_t capacity);
  Result<Segment> decode_in_place(size_t size);

  DecodeOptions& options() noexcept { return options_; }
  const DecodeOptions& options() const noexcept { return options_; }

  // Frees the retained scratch memory (the next decode allocates it again).
  void release_memory() noexcept;

  struct Scratch;  // opaque: the buffers (src/segment/segment.cpp), shared with decode_segment

 private:
  DecodeOptions options_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace rigstream
