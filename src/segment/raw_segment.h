// src/segment/raw_segment.h — the JSON layer of a segment before any checks across keys (internal).
//
// parse_raw_segment() reads the document in one On-Demand pass into these structs: scalars are
// typed and range-checked per key, base64 payloads stay as views into the input (or, escaped,
// into the parser's string buffer), everything else is validated and dropped. Rules that relate keys to each other (frame ranges,
// counts, required fields) are applied afterwards by the decoder, because JSON objects may list
// their keys in any order ("rigs" before "header").
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "rigstream/error.h"
#include "rigstream/limits.h"
#include "rigstream/segment.h"
#include "rigstream/zfp_decoder.h"
#include "segment/payload_cut.h"
#include "simdjson.h"

namespace rigstream {
namespace detail {

// The alias of "boneRot" a rig may use instead (docs/format.md).
inline constexpr std::string_view kBoneRotAlias = "rot";

// The header-less extension's `"zfp": {...}` object, already checked key by key.
struct ZfpSpec {
  bool present = false;
  zfp::ScalarType type = zfp::ScalarType::float32;
  zfp::Params params;
};

struct OptionalInt {
  bool present = false;
  int64_t value = 0;
};

struct RawField {
  bool present = false;
  std::string_view key;   // the key as written ("rot" or "boneRot")
  std::string_view text;  // base64: in the input itself (or the parser's buffer if escaped)
};

struct RawRig {
  bool has_id = false;
  std::string_view id, type, name;
  OptionalInt start_frame, end_frame;
  uint32_t counts[3] = {0, 0, 0};  // numRot, numOff, numLen: RIGSTREAM_RIG_NUMS indices
  RawField fields[kFieldCount];
  ZfpSpec zfp;
};

struct RawSegment {
  bool has_version = false, has_header = false, has_rigs = false;
  std::string_view version;
  OptionalInt start_frame, end_frame;
  bool has_fps = false;
  double fps = 0;
  ZfpSpec zfp;
  std::vector<RawRig> rigs;
};

// Parses `doc` (iterated from the compact text of `cut`) into `out`. Errors of one key at a
// time: wrong_type, bad_value, limit_exceeded, json_syntax; missing keys are left for the caller
// to report. Nothing may follow the root object. `out` must be fresh.
Error parse_raw_segment(simdjson::ondemand::document& doc, const DecodeOptions& options,
                        const json::PayloadCut& cut, RawSegment& out);

}  // namespace detail
}  // namespace rigstream
