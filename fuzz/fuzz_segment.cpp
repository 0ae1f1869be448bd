// fuzz/fuzz_segment.cpp — decode_segment on raw JSON bytes (dictionary: fuzz/segment.dict).
//
// Invariants (fuzz/segment_checks.h): on failure a documented code and a message; on success every
// rig's frame range lies inside the header's, ids are unique, every field range matches the count
// of expected_value_count() (docs/format.md, decision 3), and the ranges tile the arena without
// overlap. One SegmentDecoder, reused for every input of the run, must give the same outcome as a
// fresh decode_segment (its retained parser and buffers carry nothing over), and a parse of the
// whole text (DecodeOptions::cut_payloads false) the same as the usual one of the cut text.
//
// The same input is also decoded with a field selection and in partial mode (docs/format.md,
// "Selecting fields and rigs", "Partial decodes"), both picked from the input's bytes: neither may
// fail where the strict decode succeeds, and what they keep equals the strict decode bit for bit.
#include <cstring>

#include "segment_checks.h"

namespace {

using namespace rigstream;
using fuzz::require;

bool same_values(const Segment& a, const FieldRange& x, const Segment& b, const FieldRange& y) {
  return x.count == y.count &&
         (x.count == 0 || std::memcmp(a.data(x), b.data(y), x.count * sizeof(float)) == 0);
}

// A selected decode: fails only where the strict one fails; when that succeeds, each selected
// field equals the strict one and each other field is empty and marked undecoded.
void check_selection(const Result<Segment>& strict, const Result<Segment>& selected, uint32_t mask) {
  if (!selected.ok()) {
    fuzz::require_documented(selected.error());
    require(!strict.ok(), "a field selection fails where the whole decode succeeds");
    return;
  }
  if (!strict.ok()) return;  // the bad payload was in a field not decoded
  const Segment &whole = strict.value(), &part = selected.value();
  require(whole.rigs.size() == part.rigs.size(), "a field selection changed the rigs");
  for (size_t r = 0; r < part.rigs.size(); ++r) {
    const Rig &w = whole.rigs[r], &p = part.rigs[r];
    require(p.decoded_fields == mask, "decoded_fields is not the selection");
    for (int f = 0; f < kFieldCount; ++f) {
      const bool selected_field = (mask >> f) & 1u;
      require(selected_field ? same_values(whole, w.fields[f], part, p.fields[f]) : p.fields[f].count == 0,
              "a field selection decoded other values");
    }
  }
}

// A partial decode: fails only where the strict one fails; when that succeeds it is the same
// segment with no errors; otherwise its rigs satisfy the usual invariants and each left-out rig
// has a documented error.
void check_partial(const Result<Segment>& strict, const Result<Segment>& partial) {
  if (!partial.ok()) {
    fuzz::require_documented(partial.error());
    require(!strict.ok(), "a partial decode fails where the strict decode succeeds");
    return;
  }
  const Segment& seg = partial.value();
  fuzz::check_segment(seg, fuzz::fuzz_options().limits);
  for (const Error& e : seg.errors) {
    fuzz::require_documented(e);
    require(e.path.rfind("rigs[", 0) == 0, "a partial decode error names no rig", e.path.c_str());
  }
  if (strict.ok()) {
    require(seg.errors.empty(), "a partial decode reports errors the strict decode does not have");
    require(rigstream_test::same_segment(strict.value(), seg), "a partial decode differs from strict");
  } else {
    require(!seg.errors.empty(), "a partial decode of a failing segment reports nothing");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const rigstream::DecodeOptions options = fuzz::fuzz_options();
  static rigstream::SegmentDecoder reused(options);
  const rigstream::Result<rigstream::Segment> fresh = rigstream::decode_segment(data, size, options);
  fuzz::check_result(fresh, options.limits);
  fuzz::check_same_outcome(fresh, reused.decode(data, size));
  fuzz::check_cut_agrees(data, size, options, size == 0 ? 0 : data[0]);

  rigstream::DecodeOptions selected = options;
  selected.fields = size == 0 ? 0 : data[size / 2] & rigstream::kAllFields;
  check_selection(fresh, rigstream::decode_segment(data, size, selected), selected.fields);
  rigstream::DecodeOptions partial = options;
  partial.partial = true;
  check_partial(fresh, rigstream::decode_segment(data, size, partial));
  return 0;
}
