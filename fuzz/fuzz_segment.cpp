// fuzz/fuzz_segment.cpp — decode_segment on raw JSON bytes (dictionary: fuzz/segment.dict).
//
// Invariants (fuzz/segment_checks.h): on failure a documented code and a message; on success
// every rig's frame range lies inside the header's, ids are unique, every field range matches
// the count DESIGN.md decision 3 implies, and the ranges tile the arena without overlap.
#include "segment_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const rigstream::DecodeOptions options = fuzz::fuzz_options();
  fuzz::check_result(rigstream::decode_segment(data, size, options), options.limits);
  return 0;
}
