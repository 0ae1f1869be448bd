// native_tests/support/random_segment.h — an independent generator of rig JSON segments for the
// CLI tests: every field is compressed by calling libzfp directly (not through the project's
// encoder), in a random scalar type, mode and shape, and its expected values are what libzfp's
// own zfp_decompress returns for that stream (float64 streams: libzfp's doubles cast to float).
// The JSON text and its base64 are written here too, so nothing of the code under test is used.
#pragma once

#include <zfp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigstream_test {

inline std::string random_segment_base64(const std::vector<uint8_t>& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = bytes[i];
    const uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const uint32_t triple = b0 << 16 | b1 << 8 | b2;
    out += kAlphabet[triple >> 18 & 63];
    out += kAlphabet[triple >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[triple >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[triple & 63] : '=';
  }
  return out;
}

// How one field was compressed (for failure messages).
struct RandomFieldRecipe {
  bool float64 = false;
  uint32_t dims = 1;
  size_t size[4] = {1, 1, 1, 1};
  std::string mode;  // "accuracy 1e-3", "rate 12.5", "expert 0 300 20 -12", ...
  std::string describe() const {
    std::string out = float64 ? "double " : "float ";
    for (uint32_t d = 0; d < dims; ++d) out += (d ? "x" : "") + std::to_string(size[d]);
    return out + " " + mode;
  }
};

struct RandomField {
  std::vector<float> expected;   // what a decoder must return, bit for bit
  std::vector<uint8_t> stream;   // the zfp stream (full header)
  RandomFieldRecipe recipe;
};

struct RandomRig {
  std::string id, type, name;
  int64_t startFrame = 0, endFrame = 0;  // resolved (the header's unless overridden)
  bool has_range = false;
  uint32_t numRot = 0, numOff = 0, numLen = 0;
  RandomField fields[4];  // loc, boneRot, boneOff, boneLen (empty expected: absent)
};

struct RandomSegment {
  std::string version, json;
  int64_t startFrame = 0, endFrame = 0;
  double fps = 30;
  std::vector<RandomRig> rigs;
};

namespace random_segment_detail {

using Rng = std::mt19937_64;

inline int64_t uniform_int(Rng& rng, int64_t low, int64_t high) {
  return std::uniform_int_distribution<int64_t>(low, high)(rng);
}
inline double uniform_real(Rng& rng, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(rng);
}
template <class T>
const T& pick(Rng& rng, const std::vector<T>& items) {
  return items[static_cast<size_t>(uniform_int(rng, 0, static_cast<int64_t>(items.size()) - 1))];
}

// Motion-like data: sums of sines per component, sometimes noisy, sometimes with extreme values.
inline std::vector<float> make_values(Rng& rng, uint64_t components, uint64_t frames) {
  const double scale = std::pow(10.0, uniform_real(rng, -3, 3));
  const int flavour = static_cast<int>(uniform_int(rng, 0, 9));
  std::vector<float> values;
  values.reserve(components * frames);
  std::vector<double> phase(components), speed(components);
  for (uint64_t c = 0; c < components; ++c) {
    phase[c] = uniform_real(rng, 0, 6.283);
    speed[c] = uniform_real(rng, 0.01, 0.5);
  }
  for (uint64_t f = 0; f < frames; ++f) {
    for (uint64_t c = 0; c < components; ++c) {
      double v = scale * (std::sin(speed[c] * f + phase[c]) + 0.3 * std::sin(3.1 * speed[c] * f));
      if (flavour == 1) v += scale * uniform_real(rng, -0.5, 0.5);           // noisy
      if (flavour == 2 && uniform_int(rng, 0, 7) == 0) v = 0;                // exact zeros
      if (flavour == 3 && uniform_int(rng, 0, 5) == 0) v *= 1e-41 / scale;   // float denormals
      if (flavour == 4 && uniform_int(rng, 0, 9) == 0) v *= 1e30 / scale;    // huge values
      values.push_back(static_cast<float>(v));
    }
  }
  return values;
}

// A random factorisation of `count` into `dims` sizes (x fastest), within zfp's header limits.
inline bool random_shape(Rng& rng, uint64_t count, uint32_t dims, size_t size[4]) {
  const uint64_t limit = dims == 1 ? (1ull << 48) : dims == 2 ? (1ull << 24) : dims == 3 ? (1ull << 16) : (1ull << 12);
  uint64_t rest = count;
  for (uint32_t d = 0; d + 1 < dims; ++d) {
    std::vector<uint64_t> divisors;
    for (uint64_t k = 1; k <= rest; ++k) {
      if (rest % k == 0 && k <= limit) divisors.push_back(k);
    }
    size[d] = static_cast<size_t>(pick(rng, divisors));
    rest /= size[d];
  }
  size[dims - 1] = static_cast<size_t>(rest);
  return rest <= limit;
}

// The shape: the "natural" layouts (docs/format.md, decision 2) half of the time, else any factorisation.
inline void choose_shape(Rng& rng, uint64_t components, uint64_t frames, uint32_t joint_width,
                         RandomFieldRecipe& recipe) {
  const uint64_t count = components * frames;
  const int choice = static_cast<int>(uniform_int(rng, 0, 3));
  if (choice == 0 || count == 1) {
    recipe.dims = 1;
    recipe.size[0] = count;
  } else if (choice == 1 && frames > 1) {
    recipe.dims = 2;
    recipe.size[0] = components;
    recipe.size[1] = frames;
  } else if (choice == 2 && joint_width > 0 && components / joint_width > 1 && frames > 1) {
    recipe.dims = 3;
    recipe.size[0] = joint_width;
    recipe.size[1] = components / joint_width;
    recipe.size[2] = frames;
  } else {
    do {
      recipe.dims = static_cast<uint32_t>(uniform_int(rng, 1, 4));
    } while (!random_shape(rng, count, recipe.dims, recipe.size));
  }
}

inline void choose_mode(Rng& rng, zfp_stream* zfp, zfp_type type, RandomFieldRecipe& recipe) {
  switch (uniform_int(rng, 0, 4)) {
    case 0: {
      const double tolerance = std::pow(10.0, uniform_real(rng, -7, 0));
      zfp_stream_set_accuracy(zfp, tolerance);
      recipe.mode = "accuracy " + std::to_string(tolerance);
      break;
    }
    case 1: {
      const auto precision = static_cast<uint32_t>(uniform_int(rng, 1, 64));
      zfp_stream_set_precision(zfp, precision);
      recipe.mode = "precision " + std::to_string(precision);
      break;
    }
    case 2: {
      const double rate = uniform_int(rng, 0, 1) ? static_cast<double>(uniform_int(rng, 1, 64))
                                                 : uniform_real(rng, 0.5, 40);
      zfp_stream_set_rate(zfp, rate, type, recipe.dims, zfp_false);
      recipe.mode = "rate " + std::to_string(rate);
      break;
    }
    case 3:
      zfp_stream_set_reversible(zfp);
      recipe.mode = "reversible";
      break;
    default: {
      // Expert parameters: any valid combination, padding (minbits > 0) included, except maxbits
      // below 1 + the exponent bits (9 float, 12 double): libzfp then writes past maxbits and past
      // zfp_stream_maximum_size() (measured: 165 bytes where it promised 23), overrunning buffers.
      const auto block = static_cast<int64_t>(1) << (2 * recipe.dims);
      const int64_t fewest = type == zfp_type_double ? 12 : 9;
      const auto maxbits = static_cast<uint32_t>(uniform_int(rng, fewest, std::max(fewest, block * 40)));
      const auto minbits = static_cast<uint32_t>(uniform_int(rng, 0, 2) ? 0 : uniform_int(rng, 0, maxbits));
      const auto maxprec = static_cast<uint32_t>(uniform_int(rng, 1, 64));
      const auto minexp = static_cast<int32_t>(uniform_int(rng, -60, 10));
      if (!zfp_stream_set_params(zfp, minbits, maxbits, maxprec, minexp)) {
        throw std::runtime_error("zfp_stream_set_params refused valid parameters");
      }
      recipe.mode = "expert " + std::to_string(minbits) + " " + std::to_string(maxbits) + " " +
                    std::to_string(maxprec) + " " + std::to_string(minexp);
    }
  }
}

inline zfp_field* make_field(void* data, zfp_type type, const RandomFieldRecipe& r) {
  switch (r.dims) {
    case 1: return zfp_field_1d(data, type, r.size[0]);
    case 2: return zfp_field_2d(data, type, r.size[0], r.size[1]);
    case 3: return zfp_field_3d(data, type, r.size[0], r.size[1], r.size[2]);
    default: return zfp_field_4d(data, type, r.size[0], r.size[1], r.size[2], r.size[3]);
  }
}

// Compresses `data` (float or double values) with libzfp and a full header.
inline std::vector<uint8_t> libzfp_compress(Rng& rng, void* data, zfp_type type, RandomFieldRecipe& recipe) {
  zfp_field* field = make_field(data, type, recipe);
  zfp_stream* zfp = zfp_stream_open(nullptr);
  choose_mode(rng, zfp, type, recipe);
  std::vector<uint8_t> buffer(zfp_stream_maximum_size(zfp, field) + 64);
  bitstream* bits = stream_open(buffer.data(), buffer.size());
  zfp_stream_set_bit_stream(zfp, bits);
  zfp_stream_rewind(zfp);
  const size_t header_bits = zfp_write_header(zfp, field, ZFP_HEADER_FULL);
  const size_t bytes = header_bits ? zfp_compress(zfp, field) : 0;
  stream_close(bits);
  zfp_stream_close(zfp);
  zfp_field_free(field);
  if (bytes == 0) throw std::runtime_error("libzfp failed to compress " + recipe.describe());
  buffer.resize(bytes);
  return buffer;
}

// What libzfp itself decodes from `stream`, as float32.
inline std::vector<float> libzfp_decompress(std::vector<uint8_t> stream, uint64_t count) {
  zfp_field* field = zfp_field_alloc();
  zfp_stream* zfp = zfp_stream_open(nullptr);
  bitstream* bits = stream_open(stream.data(), stream.size());
  zfp_stream_set_bit_stream(zfp, bits);
  zfp_stream_rewind(zfp);
  std::vector<float> out;
  if (zfp_read_header(zfp, field, ZFP_HEADER_FULL) != 0 && zfp_field_size(field, nullptr) == count) {
    if (field->type == zfp_type_double) {
      std::vector<double> wide(count);
      zfp_field_set_pointer(field, wide.data());
      if (zfp_decompress(zfp, field) != 0) out.assign(wide.begin(), wide.end());
    } else {
      out.resize(count);
      zfp_field_set_pointer(field, out.data());
      if (zfp_decompress(zfp, field) == 0) out.clear();
    }
  }
  stream_close(bits);
  zfp_stream_close(zfp);
  zfp_field_free(field);
  if (out.size() != count) throw std::runtime_error("libzfp failed to decompress its own stream");
  return out;
}

inline RandomField make_field_data(Rng& rng, uint64_t components, uint64_t frames, uint32_t joint_width) {
  RandomField field;
  std::vector<float> values = make_values(rng, components, frames);
  field.recipe.float64 = uniform_int(rng, 0, 2) == 0;
  choose_shape(rng, components, frames, joint_width, field.recipe);
  if (field.recipe.float64) {
    std::vector<double> wide(values.begin(), values.end());
    field.stream = libzfp_compress(rng, wide.data(), zfp_type_double, field.recipe);
  } else {
    field.stream = libzfp_compress(rng, values.data(), zfp_type_float, field.recipe);
  }
  field.expected = libzfp_decompress(field.stream, values.size());
  return field;
}

inline std::string json_string(const std::string& text) { return "\"" + text + "\""; }

// The rig's keys as JSON members, in a random order, with the seed's `rot` alias sometimes.
inline std::string rig_json(Rng& rng, const RandomRig& rig) {
  std::vector<std::string> members = {
      "\"id\":" + json_string(rig.id), "\"type\":" + json_string(rig.type),
      "\"name\":" + json_string(rig.name), "\"numRot\":" + std::to_string(rig.numRot)};
  if (rig.numOff || uniform_int(rng, 0, 1)) members.push_back("\"numOff\":" + std::to_string(rig.numOff));
  if (rig.numLen || uniform_int(rng, 0, 1)) members.push_back("\"numLen\":" + std::to_string(rig.numLen));
  if (rig.has_range) {
    members.push_back("\"startFrame\":" + std::to_string(rig.startFrame));
    members.push_back("\"endFrame\":" + std::to_string(rig.endFrame));
  }
  const char* keys[4] = {"loc", uniform_int(rng, 0, 3) == 0 ? "rot" : "boneRot", "boneOff", "boneLen"};
  for (int f = 0; f < 4; ++f) {
    if (rig.fields[f].expected.empty()) continue;
    members.push_back(std::string("\"") + keys[f] + "\": \"" + random_segment_base64(rig.fields[f].stream) + "\"");
  }
  if (uniform_int(rng, 0, 3) == 0) members.push_back("\"team\": {\"colour\": [1, 2, \"red\"]}");
  std::shuffle(members.begin(), members.end(), rng);
  std::string out = "{";
  for (size_t i = 0; i < members.size(); ++i) out += (i ? ",\n     " : "\n     ") + members[i];
  return out + "\n  }";
}

}  // namespace random_segment_detail

// A random valid segment: 1..4 rigs, humanoid/ball/other counts, per-rig frame overrides.
inline RandomSegment random_segment(std::mt19937_64& rng) {
  using namespace random_segment_detail;
  RandomSegment segment;
  segment.version = uniform_int(rng, 0, 1) ? "0.3.0" : "0.3.7";
  segment.startFrame = uniform_int(rng, 0, 100000);
  segment.endFrame = segment.startFrame + uniform_int(rng, 0, 40);
  segment.fps = pick(rng, std::vector<double>{30.0, 25.0, 59.94, 60.0});
  const int rig_count = static_cast<int>(uniform_int(rng, 1, 4));
  for (int r = 0; r < rig_count; ++r) {
    RandomRig rig;
    rig.id = "rig" + std::to_string(r);
    rig.type = pick(rng, std::vector<std::string>{"humanoid", "athelete", "ball", "stick"});
    rig.name = "name " + std::to_string(uniform_int(rng, 0, 999));
    rig.numRot = static_cast<uint32_t>(pick(rng, std::vector<int>{0, 1, 1, 2, 3, 20, 20}));
    rig.numOff = static_cast<uint32_t>(uniform_int(rng, 0, 4));
    rig.numLen = static_cast<uint32_t>(pick(rng, std::vector<int>{0, 1, 5, 20}));
    rig.startFrame = segment.startFrame;
    rig.endFrame = segment.endFrame;
    if (uniform_int(rng, 0, 2) == 0) {
      rig.startFrame = uniform_int(rng, segment.startFrame, segment.endFrame);
      rig.endFrame = uniform_int(rng, rig.startFrame, segment.endFrame);
      rig.has_range = true;  // written even when equal to the header's
    }
    const auto frames = static_cast<uint64_t>(rig.endFrame - rig.startFrame + 1);
    rig.fields[0] = make_field_data(rng, 3, frames, 0);
    if (rig.numRot) rig.fields[1] = make_field_data(rng, 4ull * rig.numRot, frames, 4);
    if (rig.numOff) rig.fields[2] = make_field_data(rng, 3ull * rig.numOff, frames, 3);
    if (rig.numLen) rig.fields[3] = make_field_data(rng, rig.numLen, 1, 0);
    segment.rigs.push_back(std::move(rig));
  }
  std::string rigs;
  for (size_t r = 0; r < segment.rigs.size(); ++r) {
    rigs += (r ? ", " : "") + rig_json(rng, segment.rigs[r]);
  }
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.17g", segment.fps);
  segment.json = "{\n  \"version\": \"" + segment.version + "\",\n  \"header\": {\"startFrame\": " +
                 std::to_string(segment.startFrame) + ", \"endFrame\": " +
                 std::to_string(segment.endFrame) + ", \"fps\": " + fps + "},\n  \"rigs\": [" +
                 rigs + "]\n}\n";
  return segment;
}

}  // namespace rigstream_test
