// tools/lib/encoder.h — writing rig JSON segments with libzfp (native tools only: the CLI's
// `encode`, the BVH converter, the match simulator, tests and benchmarks).
//
// Not hardened: the encoder runs on trusted data the tools produce themselves.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigstream/segment.h"

namespace rigstream {
namespace tools {

enum class ZfpMode { accuracy, precision, rate, reversible };
enum class Layout { automatic, flat_1d, frames_2d, joints_3d };  // automatic: smallest of the three

struct ZfpSettings {
  ZfpMode mode = ZfpMode::accuracy;
  double tolerance = 1e-4;   // accuracy mode: absolute error bound
  uint32_t precision = 20;   // precision mode: bit planes
  double rate = 16;          // rate mode: bits per value
  bool float64 = false;      // compress as double instead of float
  Layout layout = Layout::automatic;
};

// One rig before compression, in the value order of DESIGN.md (frame-major).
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

// Compresses `count` floats as one zfp stream with a full header. `components` values form one
// group (3 for loc, 4*numRot for boneRot...) and `frames` groups follow each other; the layout
// decides how they map onto zfp dimensions.
std::vector<uint8_t> compress_field(const float* values, uint64_t count, uint64_t components,
                                    uint64_t frames, const ZfpSettings& settings);

// A whole segment as rig JSON text, every field compressed and base64-encoded.
std::string encode_segment(const RawSegment& segment, const ZfpSettings& settings);

// The CLI `dump` format (DESIGN.md) of a decoded segment, every float printed so that it parses
// back to the identical float32.
std::string dump_json(const Segment& segment);

// Parses the `dump` format back (the input of `rigstream encode`).
Result<RawSegment> parse_dump_json(const std::string& text);

// Converts a decoded segment into raw form (for re-encoding and tests).
RawSegment to_raw(const Segment& segment);

}  // namespace tools
}  // namespace rigstream
