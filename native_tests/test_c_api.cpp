// The C ABI (include/rigstream/rigstream.h): handles, accessors, limits, errors and leaks.
// Segments come from the libzfp encoder in reversible mode, so decoded values must equal the raw
// input exactly; lossy segments are compared with the C++ API the ABI wraps.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "encoder.h"
#include "rigstream/error.h"
#include "rigstream/pose.h"
#include "rigstream/rigstream.h"
#include "rigstream/segment.h"

#if defined(__SANITIZE_ADDRESS__)
#define RS_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RS_TEST_SANITIZED 1
#endif
#endif

namespace {

using rigstream::tools::RawRig;
using rigstream::tools::RawSegment;
using rigstream::tools::ZfpMode;
using rigstream::tools::ZfpSettings;

std::vector<float> random_floats(std::mt19937& rng, size_t count, float scale) {
  std::uniform_real_distribution<float> dist(-scale, scale);
  std::vector<float> values(count);
  for (float& v : values) v = dist(rng);
  return values;
}

RawRig make_rig(std::mt19937& rng, const std::string& id, uint32_t numRot, uint32_t numOff,
                uint32_t numLen, int64_t start, int64_t end, bool has_range) {
  RawRig rig;
  rig.id = id;
  rig.type = numRot == 20 ? "humanoid" : "ball";
  rig.name = "name of " + id;
  rig.has_range = has_range;
  rig.startFrame = start;
  rig.endFrame = end;
  rig.numRot = numRot;
  rig.numOff = numOff;
  rig.numLen = numLen;
  const size_t frames = static_cast<size_t>(end - start + 1);
  rig.loc = random_floats(rng, frames * 3, 40);
  rig.boneRot = random_floats(rng, frames * numRot * 4, 1);
  rig.boneOff = random_floats(rng, frames * numOff * 3, 0.3f);
  rig.boneLen = random_floats(rng, numLen, 0.5f);
  return rig;
}

RawSegment sample_segment(uint32_t seed) {
  std::mt19937 rng(seed);
  RawSegment segment;
  segment.startFrame = 120;
  segment.endFrame = 149;
  segment.fps = 29.97;
  segment.rigs.push_back(make_rig(rng, "player1", 20, 4, 20, 120, 149, false));
  segment.rigs.push_back(make_rig(rng, "player2", 20, 0, 0, 121, 146, true));
  segment.rigs.push_back(make_rig(rng, "ball", 1, 0, 0, 120, 149, false));
  return segment;
}

std::string encode(const RawSegment& segment, ZfpMode mode) {
  ZfpSettings settings;
  settings.mode = mode;
  return rigstream::tools::encode_segment(segment, settings);
}

struct Decoder {
  rs_decoder* handle = rs_decoder_create();
  ~Decoder() { rs_decoder_destroy(handle); }
};

int32_t decode(rs_decoder* decoder, const std::string& text, rs_segment** out) {
  return rs_decode(decoder, reinterpret_cast<const uint8_t*>(text.data()), text.size(), out);
}

// Calls an accessor returning pointer + length and makes a string of it (in one statement,
// `std::string(f(&n), n)` would read n in an unspecified order relative to the call).
template <class Accessor>
std::string text_of(Accessor accessor) {
  size_t length = 12345;
  const char* data = accessor(&length);
  return std::string(data, length);
}

const std::vector<float>& raw_field(const RawRig& rig, int32_t field) {
  switch (field) {
    case RS_FIELD_LOC: return rig.loc;
    case RS_FIELD_BONE_ROT: return rig.boneRot;
    case RS_FIELD_BONE_OFF: return rig.boneOff;
    default: return rig.boneLen;
  }
}

// What JavaScript makes of UTF-8 text: its UTF-16 code units (the test's own decoder).
std::u16string utf16_of(const std::string& text) {
  std::u16string out;
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const size_t n = c < 0x80 ? 1 : c < 0xe0 ? 2 : c < 0xf0 ? 3 : 4;
    uint32_t cp = n == 1 ? c : c & (0x7fu >> n);
    for (size_t k = 1; k < n && i + k < text.size(); ++k)
      cp = cp << 6 | (static_cast<unsigned char>(text[i + k]) & 0x3fu);
    if (cp >= 0x10000) {
      out += static_cast<char16_t>(0xd800 + ((cp - 0x10000) >> 10));
      out += static_cast<char16_t>(0xdc00 + ((cp - 0x10000) & 0x3ff));
    } else {
      out += static_cast<char16_t>(cp);
    }
    i += n;
  }
  return out;
}

}  // namespace

TEST_CASE("c_api: version and error code names match the C++ enum", "[c_api]") {
  CHECK(rs_abi_version() == RS_ABI_VERSION);
  for (int32_t code = 0; code <= RS_INVALID_ARGUMENT; ++code) {
    CHECK(std::string(rs_error_code_name(code)) ==
          rigstream::error_code_name(static_cast<rigstream::ErrorCode>(code)));
  }
  CHECK(std::string(rs_error_code_name(RS_ZFP_TRUNCATED)) == "ZFP_TRUNCATED");
  CHECK(std::string(rs_error_code_name(-1)) == "UNKNOWN");
  CHECK(std::string(rs_error_code_name(RS_INVALID_ARGUMENT + 1)) == "UNKNOWN");
  CHECK(RS_INVALID_ARGUMENT == static_cast<int32_t>(rigstream::ErrorCode::invalid_argument));
  CHECK(RS_OUT_OF_MEMORY == static_cast<int32_t>(rigstream::ErrorCode::out_of_memory));
}

TEST_CASE("c_api: reversible segment decodes to the raw input through every accessor", "[c_api]") {
  const RawSegment raw = sample_segment(7);
  const std::string text = encode(raw, ZfpMode::reversible);
  Decoder decoder;
  rs_segment* segment = nullptr;
  REQUIRE(decode(decoder.handle, text, &segment) == RS_OK);
  REQUIRE(segment != nullptr);
  CHECK(rs_last_error_code(decoder.handle) == RS_OK);

  CHECK(text_of([&](size_t* n) { return rs_segment_version(segment, n); }) == "0.3.0");
  CHECK(rs_segment_start_frame(segment) == 120);
  CHECK(rs_segment_end_frame(segment) == 149);
  CHECK(rs_segment_fps(segment) == 29.97);
  REQUIRE(rs_segment_rig_count(segment) == raw.rigs.size());
  const float* arena = rs_segment_arena(segment);
  const size_t arena_count = rs_segment_arena_count(segment);
  REQUIRE(arena != nullptr);

  for (size_t r = 0; r < raw.rigs.size(); ++r) {
    const RawRig& want = raw.rigs[r];
    CHECK(text_of([&](size_t* n) { return rs_rig_string(segment, r, RS_STRING_ID, n); }) == want.id);
    CHECK(text_of([&](size_t* n) { return rs_rig_string(segment, r, RS_STRING_TYPE, n); }) == want.type);
    CHECK(text_of([&](size_t* n) { return rs_rig_string(segment, r, RS_STRING_NAME, n); }) == want.name);
    CHECK(rs_rig_start_frame(segment, r) == want.startFrame);
    CHECK(rs_rig_end_frame(segment, r) == want.endFrame);
    CHECK(rs_rig_num(segment, r, RS_NUM_ROT) == want.numRot);
    CHECK(rs_rig_num(segment, r, RS_NUM_OFF) == want.numOff);
    CHECK(rs_rig_num(segment, r, RS_NUM_LEN) == want.numLen);
    for (int32_t field = RS_FIELD_LOC; field <= RS_FIELD_BONE_LEN; ++field) {
      const std::vector<float>& values = raw_field(want, field);
      const size_t offset = rs_rig_field_offset(segment, r, field);
      const size_t count = rs_rig_field_count(segment, r, field);
      size_t count_out = 12345;
      const float* data = rs_rig_field(segment, r, field, &count_out);
      REQUIRE(count == values.size());
      REQUIRE(count_out == count);
      REQUIRE(offset + count <= arena_count);
      CHECK(data == arena + offset);
      if (count > 0) CHECK(std::memcmp(data, values.data(), count * sizeof(float)) == 0);
    }
  }
  rs_segment_free(segment);
}

TEST_CASE("c_api: the rig table holds what the per-rig accessors return", "[c_api]") {
  RawSegment raw = sample_segment(5);
  raw.rigs[0].name = "Jos\xc3\xa9 \xf0\x9f\x8f\x83 \xe2\x82\xac";  // 2-, 4- and 3-byte characters
  raw.rigs[1].name = "";
  const std::string text = encode(raw, ZfpMode::accuracy);
  Decoder decoder;
  rs_segment* segment = nullptr;
  REQUIRE(decode(decoder.handle, text, &segment) == RS_OK);
  const size_t rigs = rs_segment_rig_count(segment);
  REQUIRE(rigs == raw.rigs.size());
  const double* table = rs_segment_rig_table(segment);
  REQUIRE(table != nullptr);
  const std::u16string strings = utf16_of(text_of([&](size_t* n) { return rs_segment_rig_strings(segment, n); }));
  size_t at = 0;
  for (size_t r = 0; r < rigs; ++r) {
    const double* row = table + r * RS_RIG_COLUMNS;
    CHECK(row[RS_RIG_COLUMN_START_FRAME] == rs_rig_start_frame(segment, r));
    CHECK(row[RS_RIG_COLUMN_END_FRAME] == rs_rig_end_frame(segment, r));
    for (int32_t which : {RS_NUM_ROT, RS_NUM_OFF, RS_NUM_LEN})
      CHECK(row[RS_RIG_COLUMN_NUMS + which] == rs_rig_num(segment, r, which));
    CHECK(row[RS_RIG_COLUMN_DECODED_FIELDS] == rs_rig_decoded_fields(segment, r));
    for (int32_t field = 0; field < rigstream::kFieldCount; ++field) {
      CHECK(row[RS_RIG_COLUMN_FIELD_OFFSETS + field] == rs_rig_field_offset(segment, r, field));
      CHECK(row[RS_RIG_COLUMN_FIELD_COUNTS + field] == rs_rig_field_count(segment, r, field));
    }
    for (int32_t which : {RS_STRING_ID, RS_STRING_TYPE, RS_STRING_NAME}) {
      const auto units = static_cast<size_t>(row[RS_RIG_COLUMN_STRING_LENGTHS + which]);
      const std::string want = text_of([&](size_t* n) { return rs_rig_string(segment, r, which, n); });
      CHECK(strings.substr(at, units) == utf16_of(want));
      at += units;
    }
  }
  CHECK(at == strings.size());
  CHECK(utf16_of(raw.rigs[0].name).size() == 9);  // the 4-byte character is two code units
  CHECK(rs_segment_rig_table(nullptr) == nullptr);
  CHECK(text_of([&](size_t* n) { return rs_segment_rig_strings(nullptr, n); }).empty());
  rs_segment_free(segment);
}

TEST_CASE("c_api: lossy segment equals the C++ decode_segment result", "[c_api]") {
  const std::string text = encode(sample_segment(11), ZfpMode::accuracy);
  auto expected = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(text.data()), text.size());
  REQUIRE(expected.ok());
  Decoder decoder;
  rs_segment* segment = nullptr;
  REQUIRE(decode(decoder.handle, text, &segment) == RS_OK);
  const rigstream::Segment& want = expected.value();
  REQUIRE(rs_segment_arena_count(segment) == want.arena.size());
  CHECK(std::memcmp(rs_segment_arena(segment), want.arena.data(), want.arena.size() * sizeof(float)) == 0);
  for (size_t r = 0; r < want.rigs.size(); ++r) {
    for (int32_t field = 0; field < rigstream::kFieldCount; ++field) {
      CHECK(rs_rig_field_offset(segment, r, field) == (want.rigs[r].fields[field].count ? want.rigs[r].fields[field].offset : 0));
      CHECK(rs_rig_field_count(segment, r, field) == want.rigs[r].fields[field].count);
    }
  }
  rs_segment_free(segment);
}

TEST_CASE("c_api: errors carry code, path and message; a success clears them", "[c_api]") {
  const std::string good = encode(sample_segment(3), ZfpMode::accuracy);
  std::string bad = good;
  const size_t loc = bad.find("\"loc\":\"");
  REQUIRE(loc != std::string::npos);
  bad[loc + 7] = '!';  // a character outside the base64 alphabet
  Decoder decoder;
  rs_segment* segment = reinterpret_cast<rs_segment*>(&decoder);  // must be overwritten with NULL
  CHECK(decode(decoder.handle, bad, &segment) == RS_BASE64_INVALID);
  CHECK(segment == nullptr);
  CHECK(rs_last_error_code(decoder.handle) == RS_BASE64_INVALID);
  size_t length = 0;
  CHECK(text_of([&](size_t* n) { return rs_last_error_path(decoder.handle, n); }) == "rigs[0].loc");
  const std::string message = rs_last_error_message(decoder.handle, &length);
  CHECK(message.size() == length);
  auto cpp = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(bad.data()), bad.size());
  CHECK(message == cpp.error().message);

  REQUIRE(decode(decoder.handle, good, &segment) == RS_OK);
  CHECK(rs_last_error_code(decoder.handle) == RS_OK);
  CHECK(std::string(rs_last_error_path(decoder.handle, &length)).empty());
  CHECK(length == 0);
  CHECK(std::string(rs_last_error_message(decoder.handle, nullptr)).empty());
  rs_segment_free(segment);

  CHECK(decode(decoder.handle, "", &segment) == RS_JSON_SYNTAX);
  CHECK(rs_decode(decoder.handle, nullptr, 0, &segment) == RS_JSON_SYNTAX);
}

TEST_CASE("c_api: NULL handles, bad indices and bad kinds are answered, never dereferenced", "[c_api]") {
  rs_segment* segment = nullptr;
  CHECK(rs_decode(nullptr, reinterpret_cast<const uint8_t*>("{}"), 2, &segment) == RS_INVALID_ARGUMENT);
  Decoder decoder;
  CHECK(rs_decode(decoder.handle, reinterpret_cast<const uint8_t*>("{}"), 2, nullptr) == RS_INVALID_ARGUMENT);
  CHECK(rs_last_error_code(decoder.handle) == RS_INVALID_ARGUMENT);
  CHECK(rs_decode(decoder.handle, nullptr, 5, &segment) == RS_INVALID_ARGUMENT);
  CHECK(segment == nullptr);
  CHECK(rs_last_error_code(nullptr) == RS_INVALID_ARGUMENT);
  size_t length = 7;
  CHECK(std::string(rs_last_error_path(nullptr, &length)).empty());
  CHECK(length == 0);
  CHECK(std::string(rs_last_error_message(nullptr, nullptr)).empty());

  CHECK(rs_segment_rig_count(nullptr) == 0);
  CHECK(rs_segment_arena(nullptr) == nullptr);
  CHECK(rs_segment_arena_count(nullptr) == 0);
  CHECK(rs_segment_start_frame(nullptr) == 0);
  CHECK(std::string(rs_segment_version(nullptr, &length)).empty());
  rs_segment_free(nullptr);
  rs_decoder_destroy(nullptr);
  rs_free(nullptr);

  REQUIRE(decode(decoder.handle, encode(sample_segment(5), ZfpMode::accuracy), &segment) == RS_OK);
  const size_t rigs = rs_segment_rig_count(segment);
  length = 7;
  CHECK(std::string(rs_rig_string(segment, rigs, RS_STRING_ID, &length)).empty());
  CHECK(length == 0);
  CHECK(std::string(rs_rig_string(segment, 0, 3, &length)).empty());
  CHECK(std::string(rs_rig_string(segment, 0, -1, nullptr)).empty());
  CHECK(rs_rig_num(segment, rigs, RS_NUM_ROT) == 0);
  CHECK(rs_rig_num(segment, 0, 3) == 0);
  CHECK(rs_rig_start_frame(segment, rigs) == 0);
  size_t count = 9;
  CHECK(rs_rig_field(segment, rigs, RS_FIELD_LOC, &count) == nullptr);
  CHECK(count == 0);
  CHECK(rs_rig_field(segment, 0, 4, &count) == nullptr);
  CHECK(rs_rig_field(segment, 0, -1, nullptr) == nullptr);
  CHECK(rs_rig_field_count(segment, 0, 4) == 0);
  CHECK(rs_rig_field_offset(segment, (size_t)-1, RS_FIELD_LOC) == 0);
  // An absent field: a valid pointer, zero floats (the ball has no offsets).
  CHECK(rs_rig_field(segment, 2, RS_FIELD_BONE_OFF, &count) != nullptr);
  CHECK(count == 0);
  rs_segment_free(segment);
}

TEST_CASE("c_api: limits round-trip, reject bad values unchanged, and apply", "[c_api]") {
  Decoder decoder;
  const rigstream::Limits defaults;
  CHECK(rs_decoder_get_limit(decoder.handle, RS_LIMIT_MAX_INPUT_BYTES) == static_cast<double>(defaults.max_input_bytes));
  CHECK(rs_decoder_get_limit(decoder.handle, RS_LIMIT_MAX_JSON_DEPTH) == defaults.max_json_depth);
  for (int32_t limit = RS_LIMIT_MAX_INPUT_BYTES; limit <= RS_LIMIT_MAX_JSON_DEPTH; ++limit) {
    const double before = rs_decoder_get_limit(decoder.handle, limit);
    CHECK(rs_decoder_set_limit(decoder.handle, limit, 77) == RS_OK);
    CHECK(rs_decoder_get_limit(decoder.handle, limit) == 77);
    for (double bad : {-1.0, 1.5, std::nan(""), std::numeric_limits<double>::infinity(), 1e300}) {
      CHECK(rs_decoder_set_limit(decoder.handle, limit, bad) == RS_INVALID_ARGUMENT);
    }
    CHECK(rs_decoder_get_limit(decoder.handle, limit) == 77);
    CHECK(rs_decoder_set_limit(decoder.handle, limit, before) == RS_OK);
  }
  CHECK(rs_decoder_set_limit(decoder.handle, RS_LIMIT_MAX_RIGS, 4294967296.0) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_set_limit(decoder.handle, RS_LIMIT_MAX_RIGS, 4294967295.0) == RS_OK);
  CHECK(rs_decoder_set_limit(decoder.handle, RS_LIMIT_MAX_JSON_DEPTH, 1024) == RS_OK);
  CHECK(rs_decoder_set_limit(decoder.handle, RS_LIMIT_MAX_JSON_DEPTH, 1025) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_get_limit(decoder.handle, RS_LIMIT_MAX_JSON_DEPTH) == 1024);
  CHECK(rs_decoder_set_limit(decoder.handle, 7, 1) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_set_limit(decoder.handle, -1, 1) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_get_limit(decoder.handle, 7) == -1);
  CHECK(rs_decoder_set_limit(nullptr, RS_LIMIT_MAX_RIGS, 1) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_get_limit(nullptr, RS_LIMIT_MAX_RIGS) == -1);

  const std::string text = encode(sample_segment(9), ZfpMode::accuracy);
  rs_segment* segment = nullptr;
  REQUIRE(rs_decoder_set_limit(decoder.handle, RS_LIMIT_MAX_RIGS, 2) == RS_OK);
  CHECK(decode(decoder.handle, text, &segment) == RS_LIMIT_EXCEEDED);
  CHECK(text_of([&](size_t* n) { return rs_last_error_path(decoder.handle, n); }).rfind("rigs", 0) == 0);
  REQUIRE(rs_decoder_set_limit(decoder.handle, RS_LIMIT_MAX_RIGS, 3) == RS_OK);
  REQUIRE(rs_decoder_set_limit(decoder.handle, RS_LIMIT_MAX_INPUT_BYTES, static_cast<double>(text.size() - 1)) == RS_OK);
  CHECK(decode(decoder.handle, text, &segment) == RS_INPUT_TOO_LARGE);
  REQUIRE(rs_decoder_set_limit(decoder.handle, RS_LIMIT_MAX_INPUT_BYTES, static_cast<double>(text.size())) == RS_OK);
  REQUIRE(decode(decoder.handle, text, &segment) == RS_OK);
  rs_segment_free(segment);
}

TEST_CASE("c_api: strict version switch", "[c_api]") {
  RawSegment raw = sample_segment(2);
  raw.version = "1.0";
  const std::string text = encode(raw, ZfpMode::accuracy);
  Decoder decoder;
  rs_segment* segment = nullptr;
  CHECK(decode(decoder.handle, text, &segment) == RS_UNSUPPORTED_VERSION);
  CHECK(rs_decoder_set_strict_version(decoder.handle, 0) == RS_OK);
  REQUIRE(decode(decoder.handle, text, &segment) == RS_OK);
  CHECK(text_of([&](size_t* n) { return rs_segment_version(segment, n); }) == "1.0");
  rs_segment_free(segment);
  CHECK(rs_decoder_set_strict_version(nullptr, 1) == RS_INVALID_ARGUMENT);
}

TEST_CASE("c_api: segments outlive their decoder; decode/free cycles leave the heap flat", "[c_api]") {
  const RawSegment raw = sample_segment(4);
  const std::string text = encode(raw, ZfpMode::reversible);
  rs_segment* kept = nullptr;
  {
    Decoder decoder;
    REQUIRE(decode(decoder.handle, text, &kept) == RS_OK);
  }
  size_t count = 0;
  const float* loc = rs_rig_field(kept, 0, RS_FIELD_LOC, &count);
  REQUIRE(count == raw.rigs[0].loc.size());
  CHECK(std::memcmp(loc, raw.rigs[0].loc.data(), count * sizeof(float)) == 0);
  rs_segment_free(kept);

  void* buffer = rs_alloc(0);
  CHECK(buffer != nullptr);
  rs_free(buffer);

  Decoder decoder;
  rs_segment* segment = nullptr;
  // Warm up first: glibc moves its mmap threshold after the first large free, so early cycles
  // may shift memory between mmapped and heap chunks without any leak.
  for (int i = 0; i < 20; ++i) {
    REQUIRE(decode(decoder.handle, text, &segment) == RS_OK);
    rs_segment_free(segment);
  }
  const double heap = rs_heap_used();
#if defined(__GLIBC__) && !defined(RS_TEST_SANITIZED)
  CHECK(heap > 0);  // sanitizers replace malloc, and mallinfo2 with it
#endif
  constexpr int kCycles = 5000;
  for (int i = 0; i < kCycles; ++i) {
    REQUIRE(decode(decoder.handle, text, &segment) == RS_OK);
    rs_segment_free(segment);
  }
  // Any leaked allocation costs at least 16 bytes a cycle (80 KB here); allocator noise stays
  // well below that.
  CHECK(rs_heap_used() - heap < 16.0 * kCycles);
}

TEST_CASE("c_api: rs_rig_pose samples and runs forward kinematics of rigstream/pose.h", "[c_api]") {
  const RawSegment raw = sample_segment(21);
  const std::string text = encode(raw, ZfpMode::reversible);
  Decoder decoder;
  rs_segment* segment = nullptr;
  REQUIRE(decode(decoder.handle, text, &segment) == RS_OK);
  const RawRig& rig = raw.rigs[0];  // humanoid with offsets and lengths, frames 120..149
  float positions[60];
  float rotations[80];
  for (int frame : {120, 133, 149}) {
    const size_t f = static_cast<size_t>(frame - 120);
    rigstream::pose::RigFrame want_frame;
    want_frame.loc = rig.loc.data() + 3 * f;
    want_frame.rot = rig.boneRot.data() + 80 * f;
    want_frame.off = rig.boneOff.data() + 12 * f;
    want_frame.len = rig.boneLen.data();
    float want_positions[60];
    float want_rotations[80];
    REQUIRE(rigstream::pose::forward_kinematics(want_frame, want_positions, want_rotations));
    REQUIRE(rs_rig_pose(segment, 0, frame, positions, rotations) == RS_OK);
    // Sampling normalises each quaternion once more than FK alone: equal to float rounding.
    for (int i = 0; i < 60; ++i) CHECK(positions[i] == Approx(want_positions[i]).margin(1e-5));
    for (int i = 0; i < 80; ++i) CHECK(rotations[i] == Approx(want_rotations[i]).margin(1e-6));
  }
  // Clamped outside the range; world rotations are optional.
  float clamped[60];
  REQUIRE(rs_rig_pose(segment, 0, 1e12, clamped, nullptr) == RS_OK);
  REQUIRE(rs_rig_pose(segment, 0, 149, positions, nullptr) == RS_OK);
  CHECK(std::memcmp(clamped, positions, sizeof positions) == 0);
  // Rig 1 (numOff 0, numLen 0) poses with the model's defaults.
  CHECK(rs_rig_pose(segment, 1, 130.5, positions, rotations) == RS_OK);

  std::fill(std::begin(positions), std::end(positions), 7.0f);
  CHECK(rs_rig_pose(segment, 2, 130, positions, nullptr) == RS_INVALID_ARGUMENT);  // a ball
  CHECK(rs_rig_pose(segment, 0, std::nan(""), positions, nullptr) == RS_INVALID_ARGUMENT);
  CHECK(rs_rig_pose(segment, 3, 130, positions, nullptr) == RS_INVALID_ARGUMENT);
  CHECK(rs_rig_pose(segment, 0, 130, nullptr, rotations) == RS_INVALID_ARGUMENT);
  CHECK(rs_rig_pose(nullptr, 0, 130, positions, nullptr) == RS_INVALID_ARGUMENT);
  CHECK(positions[0] == 7.0f);  // nothing written on failure
  rs_segment_free(segment);
}
