// fuzz/fuzz_segment.cpp — decode_segment on raw JSON bytes (dictionary: fuzz/segment.dict).
//
// Invariants (fuzz/segment_checks.h): on failure a documented code and a message; on success every
// rig's frame range lies inside the header's, ids are unique, every field range matches the count
// of expected_value_count() (docs/format.md, decision 3), and the ranges tile the arena without
// overlap. One SegmentDecoder, reused for every input of the run, must give the same outcome as a
// fresh decode_segment (its retained parser and buffers carry nothing over).
#include "segment_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const rigstream::DecodeOptions options = fuzz::fuzz_options();
  static rigstream::SegmentDecoder reused(options);
  const rigstream::Result<rigstream::Segment> fresh = rigstream::decode_segment(data, size, options);
  fuzz::check_result(fresh, options.limits);
  fuzz::check_same_outcome(fresh, reused.decode(data, size));
  return 0;
}
