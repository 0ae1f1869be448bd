// The decode options of the C ABI: rs_decoder_set_fields, rs_decoder_set_rigs,
// rs_decoder_set_partial and what they leave in a segment (rs_rig_decoded_fields,
// rs_segment_error_*), against the C++ DecodeOptions they set.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "rigstream/rigstream.h"
#include "rigstream/segment.h"
#include "support/segment_builder.h"

using segtest::quoted;

namespace {

struct Decoder {
  rs_decoder* handle = rs_decoder_create();
  ~Decoder() { rs_decoder_destroy(handle); }
};

struct SegmentHandle {
  rs_segment* handle = nullptr;
  ~SegmentHandle() { rs_segment_free(handle); }
};

int32_t decode(rs_decoder* decoder, const std::string& text, SegmentHandle& out) {
  rs_segment_free(out.handle);
  out.handle = nullptr;
  return rs_decode(decoder, reinterpret_cast<const uint8_t*>(text.data()), text.size(), &out.handle);
}

std::string string_of(const char* pointer, size_t length) { return std::string(pointer, length); }

std::string rig_id(const rs_segment* segment, size_t rig) {
  size_t length = 0;
  const char* id = rs_rig_string(segment, rig, RS_STRING_ID, &length);
  return string_of(id, length);
}

}  // namespace

TEST_CASE("c_api options: fields mask, decoded bits and a pose that needs undecoded fields", "[c_api_options]") {
  segtest::SeedExample example;
  Decoder decoder;
  SegmentHandle segment;
  CHECK(rs_decoder_set_fields(decoder.handle, RS_ALL_FIELDS + 1) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_set_fields(nullptr, 1) == RS_INVALID_ARGUMENT);
  REQUIRE(rs_decoder_set_fields(decoder.handle, 1u << RS_FIELD_LOC) == RS_OK);
  REQUIRE(decode(decoder.handle, example.json(), segment) == RS_OK);
  REQUIRE(rs_segment_rig_count(segment.handle) == 3);
  CHECK(rs_rig_decoded_fields(segment.handle, 0) == (1u << RS_FIELD_LOC));
  CHECK(rs_rig_field_count(segment.handle, 0, RS_FIELD_LOC) == 90);
  CHECK(rs_rig_field_count(segment.handle, 0, RS_FIELD_BONE_ROT) == 0);
  CHECK(rs_rig_decoded_fields(segment.handle, 3) == 0);
  CHECK(rs_segment_arena_count(segment.handle) == 90 + 78 + 90);
  float positions[60];
  CHECK(rs_rig_pose(segment.handle, 0, 130, positions, nullptr) == RS_INVALID_ARGUMENT);

  REQUIRE(rs_decoder_set_fields(decoder.handle, RS_ALL_FIELDS) == RS_OK);
  REQUIRE(decode(decoder.handle, example.json(), segment) == RS_OK);
  CHECK(rs_rig_decoded_fields(segment.handle, 0) == RS_ALL_FIELDS);
  CHECK(rs_rig_pose(segment.handle, 0, 130, positions, nullptr) == RS_OK);
}

TEST_CASE("c_api options: rigs by id and type, NUL-terminated names, bad arguments", "[c_api_options]") {
  segtest::SeedExample example;
  Decoder decoder;
  SegmentHandle segment;
  const char ids[] = "player2\0nobody";  // with its final NUL: 15 bytes
  CHECK(rs_decoder_set_rigs(decoder.handle, RS_STRING_ID, ids, sizeof ids - 1) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_set_rigs(decoder.handle, RS_STRING_NAME, ids, sizeof ids) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_set_rigs(decoder.handle, RS_STRING_ID, nullptr, 3) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_set_rigs(nullptr, RS_STRING_ID, ids, sizeof ids) == RS_INVALID_ARGUMENT);
  REQUIRE(decode(decoder.handle, example.json(), segment) == RS_OK);
  CHECK(rs_segment_rig_count(segment.handle) == 3);  // the failed calls changed nothing

  REQUIRE(rs_decoder_set_rigs(decoder.handle, RS_STRING_ID, ids, sizeof ids) == RS_OK);
  REQUIRE(decode(decoder.handle, example.json(), segment) == RS_OK);
  REQUIRE(rs_segment_rig_count(segment.handle) == 1);
  CHECK(rig_id(segment.handle, 0) == "player2");

  REQUIRE(rs_decoder_set_rigs(decoder.handle, RS_STRING_TYPE, "ball", 5) == RS_OK);
  REQUIRE(decode(decoder.handle, example.json(), segment) == RS_OK);
  REQUIRE(rs_segment_rig_count(segment.handle) == 2);
  CHECK(rig_id(segment.handle, 1) == "ball");

  REQUIRE(rs_decoder_set_rigs(decoder.handle, RS_STRING_ID, nullptr, 0) == RS_OK);
  REQUIRE(decode(decoder.handle, example.json(), segment) == RS_OK);
  CHECK(rs_segment_rig_count(segment.handle) == 1);  // types still select the ball
  REQUIRE(rs_decoder_set_rigs(decoder.handle, RS_STRING_TYPE, nullptr, 0) == RS_OK);
  REQUIRE(decode(decoder.handle, example.json(), segment) == RS_OK);
  CHECK(rs_segment_rig_count(segment.handle) == 3);
}

TEST_CASE("c_api options: partial decodes report rig errors on the segment", "[c_api_options]") {
  segtest::SeedExample example;
  example.player1.set("boneOff", quoted("AAAA"));
  Decoder decoder;
  SegmentHandle segment;
  CHECK(decode(decoder.handle, example.json(), segment) == RS_ZFP_BAD_MAGIC);
  CHECK(rs_decoder_set_partial(nullptr, 1) == RS_INVALID_ARGUMENT);
  REQUIRE(rs_decoder_set_partial(decoder.handle, 1) == RS_OK);
  REQUIRE(decode(decoder.handle, example.json(), segment) == RS_OK);
  CHECK(rs_last_error_code(decoder.handle) == RS_OK);
  REQUIRE(rs_segment_rig_count(segment.handle) == 2);
  CHECK(rig_id(segment.handle, 0) == "player2");
  REQUIRE(rs_segment_error_count(segment.handle) == 1);
  CHECK(rs_segment_error_code(segment.handle, 0) == RS_ZFP_BAD_MAGIC);
  size_t length = 0;
  const char* path = rs_segment_error_path(segment.handle, 0, &length);
  CHECK(string_of(path, length) == "rigs[0].boneOff");
  const char* message = rs_segment_error_message(segment.handle, 0, &length);
  CHECK(length > 0);
  CHECK(string_of(message, length).find("magic") != std::string::npos);
  CHECK(rs_segment_error_code(segment.handle, 1) == RS_INVALID_ARGUMENT);
  CHECK(std::string(rs_segment_error_path(segment.handle, 1, &length)).empty());
  CHECK(length == 0);
  CHECK(rs_segment_error_count(nullptr) == 0);
  CHECK(std::string(rs_segment_error_message(nullptr, 0, nullptr)).empty());

  REQUIRE(rs_decoder_set_partial(decoder.handle, 0) == RS_OK);
  CHECK(decode(decoder.handle, example.json(), segment) == RS_ZFP_BAD_MAGIC);
}

namespace {

// Decodes `text` written into the decoder's own input buffer (rs_decoder_input_buffer).
int32_t decode_in_place(rs_decoder* decoder, const std::string& text, SegmentHandle& out,
                        size_t capacity_extra = 0) {
  rs_segment_free(out.handle);
  out.handle = nullptr;
  uint8_t* buffer = rs_decoder_input_buffer(decoder, text.size() + capacity_extra);
  REQUIRE(buffer != nullptr);
  std::memcpy(buffer, text.data(), text.size());
  return rs_decode_input(decoder, text.size(), &out.handle);
}

bool same_arena(const rs_segment* a, const rs_segment* b) {
  const size_t n = rs_segment_arena_count(a);
  return n == rs_segment_arena_count(b) && rs_segment_rig_count(a) == rs_segment_rig_count(b) &&
         std::memcmp(rs_segment_arena(a), rs_segment_arena(b), n * sizeof(float)) == 0;
}

}  // namespace

TEST_CASE("c_api input buffer: decoding in place equals rs_decode, errors included", "[c_api_options]") {
  segtest::SeedExample example;
  const std::string good = example.json();
  segtest::SeedExample broken;
  broken.ball.set("boneRot", quoted("AAAA"));
  const std::string bad = broken.json();
  Decoder copying, in_place;
  SegmentHandle a, b;
  REQUIRE(decode(copying.handle, good, a) == RS_OK);
  for (size_t extra : {size_t{0}, size_t{1000}}) {
    REQUIRE(decode_in_place(in_place.handle, good, b, extra) == RS_OK);
    CHECK(same_arena(a.handle, b.handle));
  }
  CHECK(decode(copying.handle, bad, a) == RS_ZFP_BAD_MAGIC);
  CHECK(decode_in_place(in_place.handle, bad, b) == RS_ZFP_BAD_MAGIC);
  size_t length = 0;
  const char* path = rs_last_error_path(in_place.handle, &length);
  CHECK(string_of(path, length) == "rigs[2].boneRot");
  // The segment outlives the buffer: asking for the next one does not touch it.
  REQUIRE(decode_in_place(in_place.handle, good, b) == RS_OK);
  REQUIRE(rs_decoder_input_buffer(in_place.handle, 10) != nullptr);
  REQUIRE(decode(copying.handle, good, a) == RS_OK);
  CHECK(same_arena(a.handle, b.handle));
}

TEST_CASE("c_api input buffer: sizes beyond the buffer, no buffer, big inputs", "[c_api_options]") {
  segtest::SeedExample example;
  const std::string good = example.json();
  Decoder decoder;
  SegmentHandle segment;
  rs_segment* refused = nullptr;  // the out pointer of calls that must fail (and leave it NULL)
  CHECK(rs_decode_input(decoder.handle, 0, &refused) == RS_INVALID_ARGUMENT);  // none asked for
  CHECK(rs_last_error_code(decoder.handle) == RS_INVALID_ARGUMENT);
  uint8_t* buffer = rs_decoder_input_buffer(decoder.handle, 16);
  REQUIRE(buffer != nullptr);
  CHECK(rs_decode_input(decoder.handle, 17, &refused) == RS_INVALID_ARGUMENT);
  CHECK(rs_decode_input(decoder.handle, 16, nullptr) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_input_buffer(nullptr, 16) == nullptr);
  CHECK(rs_decode_input(nullptr, 0, &refused) == RS_INVALID_ARGUMENT);
  REQUIRE(decode_in_place(decoder.handle, good, segment) == RS_OK);
  CHECK(rs_decode_input(decoder.handle, good.size(), &refused) == RS_INVALID_ARGUMENT);  // used up
  REQUIRE(rs_decoder_input_buffer(decoder.handle, good.size()) != nullptr);
  REQUIRE(decode(decoder.handle, good, segment) == RS_OK);  // rs_decode takes the buffer back
  CHECK(rs_decode_input(decoder.handle, good.size(), &refused) == RS_INVALID_ARGUMENT);

  // Above the 4 MiB the decoder keeps: decoded alike, and the buffer is freed.
  std::string big = good;
  big.insert(big.size() - 1, std::string(5u << 20, ' '));
  REQUIRE(decode_in_place(decoder.handle, big, segment) == RS_OK);
  CHECK(rs_segment_rig_count(segment.handle) == 3);
  CHECK(rs_decode_input(decoder.handle, 0, &refused) == RS_INVALID_ARGUMENT);
  CHECK(refused == nullptr);
  rs_decoder_set_limit(decoder.handle, RS_LIMIT_MAX_INPUT_BYTES, 100);
  CHECK(decode_in_place(decoder.handle, good, segment) == RS_INPUT_TOO_LARGE);
}
