// native_tests/support/producer_segment.h — segments written the way the reference producer
// writes them (docs/format.md, "Reference producer conventions"), with libzfp called directly:
//  - every field one 1D zfp stream of doubles, fixed accuracy 1e-4, full zfp header;
//  - compact JSON with every object's keys in sorted (byte) order, as nlohmann::json dumps a
//    std::map: {"header":{"endFrame":..,"fps":30.0,"startFrame":..},"rigs":[..],"version":"0.3.0"};
//  - a rig's "name" equal to its "id", its startFrame/endFrame only where they differ from the
//    header's, numLen counting joint and offset lengths (20 + 4 = 24 for a humanoid);
//  - "rigs": null for a window without rigs;
//  - optionally the NUL-terminated variant: every base64 string ends in "\u0000" (or several).
// The expected values are libzfp's own decompression of each stream, its doubles rounded to
// float32 by static_cast, as the decoder promises. Also used by fuzz/make_seeds.cpp.
#pragma once

#include <zfp.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rigstream/base64.h"

namespace producer {

constexpr double kTolerance = 1e-4;

// One field: the producer's doubles, libzfp's stream of them, and what libzfp decompresses.
struct Stream {
  std::vector<double> values;
  std::vector<uint8_t> bytes;
  std::vector<float> expected;  // libzfp's doubles, each static_cast to float
};

// libzfp, 1D doubles, accuracy mode, ZFP_HEADER_FULL: the producer's only stream kind.
inline std::vector<uint8_t> compress_doubles(const std::vector<double>& values,
                                             double tolerance = kTolerance) {
  std::vector<double> copy(values);
  zfp_field* field = zfp_field_1d(copy.data(), zfp_type_double, copy.size());
  zfp_stream* zfp = zfp_stream_open(nullptr);
  zfp_stream_set_accuracy(zfp, tolerance);
  std::vector<uint8_t> buffer(zfp_stream_maximum_size(zfp, field));
  bitstream* bits = stream_open(buffer.data(), buffer.size());
  zfp_stream_set_bit_stream(zfp, bits);
  zfp_stream_rewind(zfp);
  const bool header = zfp_write_header(zfp, field, ZFP_HEADER_FULL) != 0;
  const size_t size = header ? zfp_compress(zfp, field) : 0;
  zfp_field_free(field);
  zfp_stream_close(zfp);
  stream_close(bits);
  if (size == 0) throw std::runtime_error("libzfp could not compress the producer's doubles");
  buffer.resize(size);
  return buffer;
}

// libzfp's zfp_decompress of a stream made by compress_doubles(), rounded to float32.
inline std::vector<float> libzfp_floats(const std::vector<uint8_t>& bytes) {
  std::vector<uint8_t> copy(bytes);
  copy.resize(copy.size() + 16);  // libzfp reads whole words without bounds checks
  bitstream* bits = stream_open(copy.data(), copy.size());
  zfp_stream* zfp = zfp_stream_open(bits);
  zfp_field* field = zfp_field_alloc();
  if (zfp_read_header(zfp, field, ZFP_HEADER_FULL) == 0 || field->type != zfp_type_double)
    throw std::runtime_error("not a producer stream (1D doubles with a full header)");
  std::vector<double> doubles(zfp_field_size(field, nullptr));
  zfp_field_set_pointer(field, doubles.data());
  const size_t done = zfp_decompress(zfp, field);
  zfp_field_free(field);
  zfp_stream_close(zfp);
  stream_close(bits);
  if (done == 0) throw std::runtime_error("zfp_decompress failed");
  std::vector<float> floats;
  for (double d : doubles) floats.push_back(static_cast<float>(d));
  return floats;
}

// Game-like doubles: smooth, with detail below float32 precision, so that the rounding of
// decoded doubles to float32 is exercised.
inline std::vector<double> game_values(size_t count, uint32_t seed, double scale = 1.0) {
  std::vector<double> values(count);
  for (size_t i = 0; i < count; ++i)
    values[i] = scale * std::sin(0.037 * static_cast<double>(i) + 0.7 * seed) +
                1e-9 * static_cast<double>((i * 7919 + seed) % 1000);
  return values;
}

inline Stream make_stream(std::vector<double> values) {
  Stream s;
  s.values = std::move(values);
  s.bytes = compress_doubles(s.values);
  s.expected = libzfp_floats(s.bytes);
  return s;
}

// A rig as the producer holds it; fields with no values are not written.
struct Rig {
  std::string id, type;
  int64_t startFrame = 0, endFrame = 0;  // its own frames (the producer compares with the header)
  uint32_t numRot = 0, numOff = 0, numLen = 0;
  Stream loc, boneRot, boneOff, boneLen;
};

// A humanoid over startFrame..endFrame: 20 rotations, 4 offsets, 24 lengths.
inline Rig humanoid(const std::string& id, int64_t startFrame, int64_t endFrame, uint32_t seed) {
  const auto frames = static_cast<size_t>(endFrame - startFrame + 1);
  Rig rig;
  rig.id = id;
  rig.type = "athelete";
  rig.startFrame = startFrame;
  rig.endFrame = endFrame;
  rig.numRot = 20;
  rig.numOff = 4;
  rig.numLen = 24;
  rig.loc = make_stream(game_values(frames * 3, seed, 30.0));
  rig.boneRot = make_stream(game_values(frames * 20 * 4, seed + 1, 0.7));
  rig.boneOff = make_stream(game_values(frames * 4 * 3, seed + 2, 0.2));
  rig.boneLen = make_stream(game_values(24, seed + 3, 0.4));
  return rig;
}

inline Rig ball(int64_t startFrame, int64_t endFrame, uint32_t seed) {
  const auto frames = static_cast<size_t>(endFrame - startFrame + 1);
  Rig rig;
  rig.id = "ball";
  rig.type = "ball";
  rig.startFrame = startFrame;
  rig.endFrame = endFrame;
  rig.numRot = 1;
  rig.loc = make_stream(game_values(frames * 3, seed, 20.0));
  rig.boneRot = make_stream(game_values(frames * 4, seed + 1, 0.9));
  return rig;
}

// A window of the producer's output and how it is written.
struct Segment {
  int64_t startFrame = 0, endFrame = 0;
  std::vector<Rig> rigs;      // empty: written as "rigs": null, as the producer does
  size_t nul_terminators = 0;  // 1: the APR build ("...=\u0000"); more for tests

  std::string payload(const Stream& s) const {
    std::string text = "\"" + rigstream::base64::encode(s.bytes.data(), s.bytes.size());
    for (size_t i = 0; i < nul_terminators; ++i) text += "\\u0000";
    return text + "\"";
  }

  // One object with sorted keys: std::map orders them as nlohmann::json does.
  static std::string object(const std::map<std::string, std::string>& members) {
    std::string text = "{";
    for (const auto& [key, raw] : members) text += (text.size() > 1 ? ",\"" : "\"") + key + "\":" + raw;
    return text + "}";
  }

  std::string rig_json(const Rig& rig) const {
    std::map<std::string, std::string> m{
        {"id", "\"" + rig.id + "\""},           {"name", "\"" + rig.id + "\""},
        {"type", "\"" + rig.type + "\""},       {"numRot", std::to_string(rig.numRot)},
        {"numOff", std::to_string(rig.numOff)}, {"numLen", std::to_string(rig.numLen)},
        {"loc", payload(rig.loc)}};
    if (!rig.boneRot.bytes.empty()) m["boneRot"] = payload(rig.boneRot);
    if (!rig.boneOff.bytes.empty()) m["boneOff"] = payload(rig.boneOff);
    if (!rig.boneLen.bytes.empty()) m["boneLen"] = payload(rig.boneLen);
    if (rig.startFrame != startFrame) m["startFrame"] = std::to_string(rig.startFrame);
    if (rig.endFrame != endFrame) m["endFrame"] = std::to_string(rig.endFrame);
    return object(m);
  }

  std::string json() const {
    std::string rigs_text = rigs.empty() ? "null" : "[";
    for (size_t i = 0; i < rigs.size(); ++i) rigs_text += (i ? "," : "") + rig_json(rigs[i]);
    if (!rigs.empty()) rigs_text += "]";
    const std::string header = object({{"startFrame", std::to_string(startFrame)},
                                       {"endFrame", std::to_string(endFrame)},
                                       {"fps", "30.0"}});
    return object({{"header", header}, {"rigs", rigs_text}, {"version", "\"0.3.0\""}});
  }
};

// The usual window: two humanoids (the second joins late and leaves early, so it has its own
// range; only in windows of more than 5 frames) and the ball, `frames` (>= 1) frames from
// `startFrame`.
inline Segment match_window(int64_t startFrame, int64_t frames, size_t nul_terminators = 0) {
  if (frames < 1) throw std::invalid_argument("a window has at least one frame");
  Segment seg;
  seg.startFrame = startFrame;
  seg.endFrame = startFrame + frames - 1;
  seg.nul_terminators = nul_terminators;
  seg.rigs.push_back(humanoid("7", seg.startFrame, seg.endFrame, 1));
  if (frames > 5) seg.rigs.push_back(humanoid("11", seg.startFrame + 2, seg.endFrame - 3, 10));
  seg.rigs.push_back(ball(seg.startFrame, seg.endFrame, 20));
  return seg;
}

// A window in which no rig had frames.
inline Segment empty_window(int64_t startFrame, int64_t frames, size_t nul_terminators = 0) {
  Segment seg;
  seg.startFrame = startFrame;
  seg.endFrame = startFrame + frames - 1;
  seg.nul_terminators = nul_terminators;
  return seg;
}

}  // namespace producer
