// fuzz/segment_checks.h — the fuzzing limits, the success invariants of decode_segment and the
// reused-decoder and payload-cut checks, shared by fuzz_segment.cpp and fuzz_segment_mutation.cpp.
#pragma once

#include <set>
#include <string>

#include "../native_tests/support/json_kernels.h"
#include "../native_tests/support/same_segment.h"
#include "fuzz_input.h"
#include "rigstream/segment.h"

namespace fuzz {

using namespace rigstream;

// Limits lowered so that one run stays fast (the limit logic itself is what is fuzzed).
inline DecodeOptions fuzz_options() {
  DecodeOptions options;
  options.limits.max_input_bytes = 1u << 20;
  options.limits.max_rigs = 1000;
  options.limits.max_frames = 1u << 12;
  options.limits.max_joints = 64;
  options.limits.max_values_per_field = 1u << 16;
  options.limits.max_total_values = 1u << 18;
  return options;
}

// What every decoded segment must satisfy: ranges inside the header's, unique ids, each field's
// count as expected_value_count() (docs/format.md, "Frames and counts") requires it, and field
// ranges tiling the arena in rig order.
inline void check_segment(const Segment& seg, const Limits& limits) {
  require(seg.startFrame <= seg.endFrame, "header range reversed");
  require(seg.rigs.size() <= limits.max_rigs, "more rigs than the limit");
  require(seg.arena.size() <= limits.max_total_values, "arena above the total limit");
  std::set<std::string> ids;
  uint64_t next_offset = 0;
  for (const Rig& rig : seg.rigs) {
    require(ids.insert(rig.id).second, "duplicate rig id accepted", rig.id.c_str());
    require(rig.startFrame >= seg.startFrame && rig.endFrame <= seg.endFrame &&
                rig.startFrame <= rig.endFrame,
            "rig range outside the header's");
    for (int f = 0; f < kFieldCount; ++f) {
      const FieldRange& r = rig.fields[f];
      if (r.count == 0) continue;
      uint64_t expected = 0;
      require(expected_value_count(static_cast<Field>(f), rig, expected) && r.count == expected,
              "field count mismatch accepted");
      require(r.count <= limits.max_values_per_field, "field above the per-field limit");
      require(r.offset == next_offset, "field ranges do not tile the arena");
      next_offset = r.offset + r.count;
    }
    if (rig.numRot > 0) require(rig.fields[1].count > 0, "numRot > 0 without boneRot");
  }
  require(next_offset == seg.arena.size(), "arena has values no rig owns");
}

// The common end of both segment targets: a failure must be documented, a success consistent.
inline void check_result(const Result<Segment>& result, const Limits& limits) {
  if (!result.ok()) {
    require_documented(result.error());
    return;
  }
  check_segment(result.value(), limits);
}

// A SegmentDecoder reused across inputs must give exactly what a fresh decode_segment gives:
// the same error (code, path, message), or the same segment bit for bit.
inline void check_same_outcome(const Result<Segment>& fresh, const Result<Segment>& reused) {
  require(fresh.ok() == reused.ok(), "a reused SegmentDecoder disagrees on success");
  if (fresh.ok()) {
    require(rigstream_test::same_segment(fresh.value(), reused.value()),
            "a reused SegmentDecoder decodes another segment");
  } else {
    require(rigstream_test::same_error(fresh.error(), reused.error()),
            "a reused SegmentDecoder reports another error");
  }
}

// The decoder parses a copy of the text with the payload strings cut out (docs/format.md, "How a
// segment is parsed"); parsing the whole text instead must give the same outcome, under the JSON
// kernel this machine picks and under the fallback one the WebAssembly modules run (chosen by
// `which`, a byte of the input).
inline void check_cut_agrees(const uint8_t* data, size_t size, DecodeOptions options, uint8_t which) {
  static const auto kernels = rigstream_test::json_kernels();
  rigstream_test::with_json_kernel(kernels[which % kernels.size()], [&] {
    options.cut_payloads = true;
    const Result<Segment> cut = decode_segment(data, size, options);
    options.cut_payloads = false;
    const Result<Segment> whole = decode_segment(data, size, options);
    require(cut.ok() == whole.ok(), "cutting payloads changes whether a segment decodes");
    if (cut.ok()) {
      require(rigstream_test::same_segment(cut.value(), whole.value()), "cutting payloads changes the segment");
    } else {
      require(rigstream_test::same_error(cut.error(), whole.error()), "cutting payloads changes the error",
              cut.error().message.c_str());
    }
  });
}

}  // namespace fuzz
