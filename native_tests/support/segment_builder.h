// Test support for segment decoding: rig JSON documents built key by key (so a test can drop,
// retype or duplicate any key) with field payloads compressed by libzfp itself, and libzfp's own
// decompression of those payloads as the expected values. Nothing of rigstream's decoder is used.
#pragma once

#include <zfp.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rigstream/base64.h"

namespace segtest {

// How libzfp compresses a test field.
struct Zfp {
  enum class Mode { accuracy, precision, rate, reversible };
  Mode mode = Mode::accuracy;
  double tolerance = 1e-3;
  uint32_t precision = 18;
  double rate = 16;
  bool float64 = false;      // compress doubles instead of floats
  bool write_header = true;  // false: the header-less extension
};

// zfp dimensions, x fastest; their product is the value count.
using Shape = std::vector<size_t>;

namespace detail {

inline zfp_field* make_field(zfp_type type, void* data, const Shape& shape) {
  switch (shape.size()) {
    case 1: return zfp_field_1d(data, type, shape[0]);
    case 2: return zfp_field_2d(data, type, shape[0], shape[1]);
    case 3: return zfp_field_3d(data, type, shape[0], shape[1], shape[2]);
    case 4: return zfp_field_4d(data, type, shape[0], shape[1], shape[2], shape[3]);
    default: throw std::invalid_argument("zfp shapes have 1 to 4 dimensions");
  }
}

inline void set_mode(zfp_stream* stream, const Zfp& z, zfp_type type, uint32_t dims) {
  switch (z.mode) {
    case Zfp::Mode::accuracy: zfp_stream_set_accuracy(stream, z.tolerance); break;
    case Zfp::Mode::precision: zfp_stream_set_precision(stream, z.precision); break;
    case Zfp::Mode::rate: zfp_stream_set_rate(stream, z.rate, type, dims, zfp_false); break;
    case Zfp::Mode::reversible: zfp_stream_set_reversible(stream); break;
  }
}

inline size_t product(const Shape& shape) {
  size_t n = 1;
  for (size_t s : shape) n *= s;
  return n;
}

}  // namespace detail

// Compresses `values` with libzfp in the given shape; the stream starts with ZFP_HEADER_FULL
// unless z.write_header is false.
inline std::vector<uint8_t> compress(const std::vector<float>& values, const Shape& shape,
                                     const Zfp& z = {}) {
  if (detail::product(shape) != values.size()) throw std::invalid_argument("shape/value mismatch");
  std::vector<double> doubles(values.begin(), values.end());
  std::vector<float> floats(values);
  const zfp_type type = z.float64 ? zfp_type_double : zfp_type_float;
  void* data = z.float64 ? static_cast<void*>(doubles.data()) : static_cast<void*>(floats.data());
  zfp_field* field = detail::make_field(type, data, shape);
  zfp_stream* stream = zfp_stream_open(nullptr);
  detail::set_mode(stream, z, type, static_cast<uint32_t>(shape.size()));
  std::vector<uint8_t> buffer(zfp_stream_maximum_size(stream, field));
  bitstream* bits = stream_open(buffer.data(), buffer.size());
  zfp_stream_set_bit_stream(stream, bits);
  zfp_stream_rewind(stream);
  if (z.write_header && zfp_write_header(stream, field, ZFP_HEADER_FULL) == 0)
    throw std::runtime_error("zfp_write_header failed");
  const size_t bytes = zfp_compress(stream, field);
  zfp_field_free(field);
  zfp_stream_close(stream);
  stream_close(bits);
  if (bytes == 0) throw std::runtime_error("zfp_compress failed");
  buffer.resize(bytes);
  return buffer;
}

// libzfp's decompression of a stream made by compress(), as float32 (doubles rounded by
// static_cast, which is what rigstream promises for float64 streams).
inline std::vector<float> reference_decompress(const std::vector<uint8_t>& bytes, const Shape& shape,
                                               const Zfp& z = {}) {
  std::vector<uint8_t> copy(bytes);
  bitstream* bits = stream_open(copy.data(), copy.size());
  zfp_stream* stream = zfp_stream_open(bits);
  const zfp_type type = z.float64 ? zfp_type_double : zfp_type_float;
  std::vector<double> doubles(detail::product(shape));
  std::vector<float> floats(detail::product(shape));
  void* data = z.float64 ? static_cast<void*>(doubles.data()) : static_cast<void*>(floats.data());
  zfp_field* field = detail::make_field(type, data, shape);
  if (z.write_header) {
    if (zfp_read_header(stream, field, ZFP_HEADER_FULL) == 0)
      throw std::runtime_error("zfp_read_header failed");
  } else {
    detail::set_mode(stream, z, type, static_cast<uint32_t>(shape.size()));
  }
  const size_t done = zfp_decompress(stream, field);
  zfp_field_free(field);
  zfp_stream_close(stream);
  stream_close(bits);
  if (done == 0) throw std::runtime_error("zfp_decompress failed");
  if (z.float64) return std::vector<float>(doubles.begin(), doubles.end());
  return floats;
}

inline std::string to_base64(const std::vector<uint8_t>& bytes) {
  return rigstream::base64::encode(bytes.data(), bytes.size());
}

inline std::string quoted(const std::string& text) { return "\"" + text + "\""; }

// A JSON object as an ordered list of (key, raw JSON value): tests can write any value,
// malformed ones included, and repeat keys.
class Object {
 public:
  // Replaces the first member named `key`, or appends it.
  Object& set(const std::string& key, std::string raw) {
    for (auto& member : members_)
      if (member.first == key) {
        member.second = std::move(raw);
        return *this;
      }
    members_.emplace_back(key, std::move(raw));
    return *this;
  }
  Object& set(const std::string& key, const Object& object) { return set(key, object.str()); }
  Object& append(const std::string& key, std::string raw) {  // duplicates allowed
    members_.emplace_back(key, std::move(raw));
    return *this;
  }
  Object& remove(const std::string& key) {
    for (size_t i = 0; i < members_.size(); ++i)
      if (members_[i].first == key) members_.erase(members_.begin() + static_cast<long>(i--));
    return *this;
  }
  bool has(const std::string& key) const {
    for (const auto& member : members_)
      if (member.first == key) return true;
    return false;
  }
  std::string str() const {
    std::string text = "{";
    for (size_t i = 0; i < members_.size(); ++i) {
      if (i) text += ", ";
      text += quoted(members_[i].first) + ": " + members_[i].second;
    }
    return text + "}";
  }

 private:
  std::vector<std::pair<std::string, std::string>> members_;
};

// One compressed field of a test rig: source values, libzfp's stream and its decompression.
struct Field {
  std::vector<float> values;
  std::vector<uint8_t> bytes;
  std::vector<float> expected;  // what zfp_decompress returns for `bytes`
  Shape shape;
};

// Smooth motion-like values with a little noise so every bit plane carries data.
inline std::vector<float> motion_values(size_t count, uint32_t seed) {
  std::vector<float> values(count);
  uint32_t state = seed * 2654435761u + 1;
  for (size_t i = 0; i < count; ++i) {
    state = state * 1664525u + 1013904223u;
    const double noise = static_cast<double>(state >> 8) / 16777216.0 - 0.5;
    values[i] = static_cast<float>(std::sin(0.05 * static_cast<double>(i) + seed) +
                                   0.01 * noise);
  }
  return values;
}

inline Field make_field(const Shape& shape, uint32_t seed, const Zfp& z = {}) {
  Field f;
  f.shape = shape;
  f.values = motion_values(detail::product(shape), seed);
  f.bytes = compress(f.values, shape, z);
  f.expected = reference_decompress(f.bytes, shape, z);
  return f;
}

// The seed's example structure (generated-rigs.txt): a header 120..149 at 30 fps, two athletes
// with 20 rotations, 4 offsets and 20 lengths (the second overriding its range to 121..146) and a
// ball with one rotation. Fields use 1D, 2D, 3D and 4D layouts.
struct SeedExample {
  Field p1_loc, p1_rot, p1_off, p1_len;
  Field p2_loc, p2_rot, p2_off, p2_len;
  Field ball_loc, ball_rot;
  Object header, player1, player2, ball, root;
  std::vector<Object> extra_rigs;
  bool include_header = true, include_rigs = true;

  explicit SeedExample(const Zfp& z = {})
      : p1_loc(make_field({90}, 1, z)),
        p1_rot(make_field({80, 30}, 2, z)),
        p1_off(make_field({3, 4, 30}, 3, z)),
        p1_len(make_field({20}, 4, z)),
        p2_loc(make_field({3, 26}, 5, z)),
        p2_rot(make_field({4, 5, 4, 26}, 6, z)),
        p2_off(make_field({12, 26}, 7, z)),
        p2_len(make_field({20}, 8, z)),
        ball_loc(make_field({3, 30}, 9, z)),
        ball_rot(make_field({4, 30}, 10, z)) {
    header.set("startFrame", "120").set("endFrame", "149").set("fps", "30.0");
    player1.set("id", quoted("player1")).set("type", quoted("athelete"))
        .set("name", quoted("johnny-boy")).set("loc", quoted(to_base64(p1_loc.bytes)))
        .set("boneLen", quoted(to_base64(p1_len.bytes)))
        .set("boneRot", quoted(to_base64(p1_rot.bytes)))
        .set("boneOff", quoted(to_base64(p1_off.bytes)))
        .set("numRot", "20").set("numOff", "4").set("numLen", "20");
    player2.set("id", quoted("player2")).set("type", quoted("athelete"))
        .set("name", quoted("johnny-appleseed")).set("startFrame", "121").set("endFrame", "146")
        .set("loc", quoted(to_base64(p2_loc.bytes)))
        .set("boneLen", quoted(to_base64(p2_len.bytes)))
        .set("boneRot", quoted(to_base64(p2_rot.bytes)))
        .set("boneOff", quoted(to_base64(p2_off.bytes)))
        .set("numRot", "20").set("numOff", "4").set("numLen", "20");
    ball.set("id", quoted("ball")).set("type", quoted("ball")).set("name", quoted("ball"))
        .set("loc", quoted(to_base64(ball_loc.bytes))).set("numRot", "1")
        .set("boneRot", quoted(to_base64(ball_rot.bytes)));
    root.set("version", quoted("0.3.0"));
  }

  // The document as text, from the current state of every object. A "header" or "rigs" member
  // already set on `root` is kept as it is (tests give those keys malformed values).
  std::string json() const {
    Object doc = root;
    if (include_header && !doc.has("header")) doc.set("header", header.str());
    if (include_rigs && !doc.has("rigs")) doc.set("rigs", rigs_json());
    return doc.str();
  }

  std::string rigs_json() const {
    std::string rigs = "[" + player1.str() + ", " + player2.str() + ", " + ball.str();
    for (const Object& extra : extra_rigs) rigs += ", " + extra.str();
    return rigs + "]";
  }
};

}  // namespace segtest
