// tools/lib/encoder.h — writing rig JSON segments with libzfp (native tools only: the CLI's
// `encode`, the BVH converter, the match simulator, tests and benchmarks), and the CLI `dump`
// text format (docs/cli.md, "dump") in both directions.
//
// The encoder is not hardened: it runs on trusted data the tools produce themselves.
// parse_dump_json() is: its input comes from users.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigstream/segment.h"

namespace rigstream {
namespace tools {

enum class ZfpMode { accuracy, precision, rate, reversible };
enum class Layout { automatic, flat_1d, frames_2d, joints_3d };  // automatic: smallest that applies

struct ZfpSettings {
  ZfpMode mode = ZfpMode::accuracy;
  double tolerance = 1e-4;   // accuracy mode: absolute error bound (> 0)
  uint32_t precision = 20;   // precision mode: bit planes (1..64)
  double rate = 16;          // rate mode: bits per value (> 0)
  bool float64 = false;      // compress as double instead of float
  Layout layout = Layout::automatic;
};

// One rig before compression, in the value order of docs/format.md (frame-major).
struct RawRig {
  std::string id, type, name;
  bool has_range = false;          // write startFrame/endFrame on the rig
  int64_t startFrame = 0, endFrame = 0;
  uint32_t numRot = 0, numOff = 0, numLen = 0;
  std::vector<float> loc, boneRot, boneOff, boneLen;
};

struct RawSegment {
  std::string version = "0.3.0";
  int64_t startFrame = 0, endFrame = 0;
  double fps = 30;
  std::vector<RawRig> rigs;
};

// Compresses `count` floats as one zfp stream with a full header (ZFP_HEADER_FULL).
// `components` values form one group (3 for loc, 4*numRot for boneRot...) and `frames` groups
// follow each other; the layout decides how they map onto zfp dimensions (x fastest):
//   flat_1d   nx = count
//   frames_2d nx = components, ny = frames
//   joints_3d nx = joint_width, ny = components / joint_width, nz = frames
// A layout applies only when components * frames == count, its sizes fit zfp's header and it has
// no dimension of size 1 (joints_3d also needs joint_width > 0 dividing components); an explicit
// layout that does not apply falls back to frames_2d, then flat_1d. `automatic` compresses every
// layout that applies and keeps the smallest stream (ties: fewer dimensions).
// Returns an empty vector for count == 0 (absent field) or if libzfp fails.
std::vector<uint8_t> compress_field(const float* values, uint64_t count, uint64_t components,
                                    uint64_t frames, const ZfpSettings& settings,
                                    uint32_t joint_width = 0);

// A whole segment as rig JSON text in the seed's shape (version, header, rigs[] with id, type,
// name, optional startFrame/endFrame, loc, boneRot, boneOff, boneLen, numRot, numOff, numLen),
// every non-empty field compressed and base64-encoded; empty arrays are omitted.
std::string encode_segment(const RawSegment& segment, const ZfpSettings& settings);

// The CLI `dump` format (docs/cli.md) of a decoded segment: one JSON object, every rig with its
// resolved frame range and all four arrays ([] when absent). Every finite float is printed as
// the shortest text that parses back to the identical float32 (-0 as "-0"); JSON has no NaN or
// infinity, so those print as the strings "NaN", "Infinity" and "-Infinity".
std::string dump_json(const Segment& segment);
// The same text for a raw segment (rig ranges resolved against the header when has_range is false).
std::string dump_json(const RawSegment& segment);

// Parses the `dump` format back (the input of `rigstream encode`). Safe for untrusted text.
// Required: "version" (string), "startFrame", "endFrame" (integers), "fps" (finite number),
// "rigs" (array); per rig "id". Optional per rig, with defaults: "type"/"name" "", the header's
// "startFrame"/"endFrame", "numRot"/"numOff"/"numLen" 0, arrays []. Array items are numbers, the
// strings "NaN"/"Infinity"/"-Infinity", or null (NaN). Unknown keys are ignored.
// Errors (path such as "rigs[1].boneRot[7]"): json_syntax, missing_key, wrong_type, bad_value
// (out-of-range integer or float), bad_frame_range (endFrame < startFrame, a rig outside the
// header), count_mismatch (docs/format.md, decision 3: loc and boneRot must hold exactly frames*3 and
// frames*numRot*4 values; boneOff and boneLen exactly their count or none), limit_exceeded
// (more than `max_values` floats in total).
Result<RawSegment> parse_dump_json(const std::string& text, uint64_t max_values = 128ull << 20);

// Converts a decoded segment into raw form (for re-encoding and tests); has_range is set when a
// rig's range differs from the header's.
RawSegment to_raw(const Segment& segment);

}  // namespace tools
}  // namespace rigstream
