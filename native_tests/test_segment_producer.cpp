// decode_segment on segments made exactly as the reference producer makes them (docs/format.md,
// "Reference producer conventions"; native_tests/support/producer_segment.h): 1D double streams
// at accuracy 1e-4, sorted keys, fps 30.0, "rigs": null, NUL-terminated base64, numLen 24, rig
// ranges only where they differ. Values must equal libzfp's own decompression of the same
// streams, rounded to float32, bit for bit; and what stays invalid stays invalid.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "rigstream/base64.h"
#include "rigstream/rigstream.h"
#include "rigstream/segment.h"
#include "support/producer_segment.h"
#include "support/same_segment.h"

using rigstream::ErrorCode;
using rigstream::Field;
using rigstream::Segment;

namespace {

// From a heap buffer of exactly the text's size, so a read past the end is an ASan error.
rigstream::Result<Segment> decode(const std::string& text) {
  std::vector<uint8_t> exact(text.begin(), text.end());
  return rigstream::decode_segment(exact.data(), exact.size());
}

bool same_bits(const Segment& seg, const rigstream::Rig& rig, Field field,
               const std::vector<float>& expected) {
  const rigstream::FieldRange& range = rig.field(field);
  if (range.count != expected.size()) return false;
  return expected.empty() ||
         std::memcmp(seg.data(range), expected.data(), expected.size() * sizeof(float)) == 0;
}

void require_producer_values(const Segment& seg, const producer::Segment& made) {
  REQUIRE(seg.rigs.size() == made.rigs.size());
  for (size_t r = 0; r < made.rigs.size(); ++r) {
    const producer::Rig& want = made.rigs[r];
    const rigstream::Rig& got = seg.rigs[r];
    INFO("rig " << want.id);
    CHECK(got.id == want.id);
    CHECK(got.name == want.id);
    CHECK((got.startFrame == want.startFrame && got.endFrame == want.endFrame));
    CHECK((got.numRot == want.numRot && got.numOff == want.numOff && got.numLen == want.numLen));
    CHECK(same_bits(seg, got, Field::loc, want.loc.expected));
    CHECK(same_bits(seg, got, Field::boneRot, want.boneRot.expected));
    CHECK(same_bits(seg, got, Field::boneOff, want.boneOff.expected));
    CHECK(same_bits(seg, got, Field::boneLen, want.boneLen.expected));
  }
}

// The JSON text of the payload `stream`, as the producer wrote it, inside `json`.
size_t payload_at(const std::string& json, const producer::Stream& stream) {
  const std::string text = rigstream::base64::encode(stream.bytes.data(), stream.bytes.size());
  const size_t at = json.find(text);
  REQUIRE(at != std::string::npos);
  return at;
}

size_t payload_length(const producer::Stream& stream) {
  return rigstream::base64::encode(stream.bytes.data(), stream.bytes.size()).size();
}

rigstream::Error base64_error(const std::string& text) {
  std::vector<uint8_t> out;
  return rigstream::base64::decode(text.data(), text.size(), out);
}

#define REQUIRE_ERROR(text_expr, code_expr, path_expr)                                   \
  do {                                                                                   \
    const rigstream::Error error_ = decode(text_expr).error();                          \
    INFO("got " << rigstream::error_code_name(error_.code) << " " << error_.to_string()); \
    CHECK(error_.code == (code_expr));                                                   \
    CHECK(error_.path == (path_expr));                                                   \
    CHECK(!error_.message.empty());                                                      \
  } while (0)

}  // namespace

TEST_CASE("the producer's text has sorted keys, fps 30.0 and ranges only where they differ",
          "[segment][producer]") {
  const producer::Segment made = producer::match_window(120, 30);
  const std::string json = made.json();
  CHECK(json.rfind("{\"header\":{\"endFrame\":149,\"fps\":30.0,\"startFrame\":120},"
                   "\"rigs\":[{\"boneLen\":\"",
                   0) == 0);
  CHECK(json.find("\"name\":\"7\",\"numLen\":24,\"numOff\":4,\"numRot\":20,\"type\":\"athelete\"}") !=
        std::string::npos);
  CHECK(json.find("\"endFrame\":146,\"id\":\"11\"") != std::string::npos);
  CHECK(json.find("\"startFrame\":122,\"type\"") != std::string::npos);
  CHECK(json.find("\"startFrame\":120,\"type\"") == std::string::npos);  // rig 7 uses the header's
  CHECK(json.substr(json.size() - 20) == "],\"version\":\"0.3.0\"}");
  CHECK(json.find(' ') == std::string::npos);
  for (const producer::Rig& rig : made.rigs)  // the producer's only stream kind
    for (const producer::Stream* s : {&rig.loc, &rig.boneRot, &rig.boneOff, &rig.boneLen}) {
      if (s->bytes.empty()) continue;
      rigstream::Result<rigstream::zfp::Header> h =
          rigstream::zfp::read_header(s->bytes.data(), s->bytes.size(), UINT64_MAX);
      REQUIRE(h.ok());
      CHECK((h.value().type == rigstream::zfp::ScalarType::float64 && h.value().dims == 1));
    }
}

TEST_CASE("a producer window decodes as libzfp decompresses its double streams, bit for bit",
          "[segment][producer]") {
  const producer::Segment made = producer::match_window(120, 30);
  auto result = decode(made.json());
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  const Segment& seg = result.value();
  CHECK(seg.version == "0.3.0");
  CHECK((seg.startFrame == 120 && seg.endFrame == 149));
  CHECK(seg.fps == 30.0);
  require_producer_values(seg, made);
  // numLen 24: the 20 joint lengths and the 4 offset lengths are all decoded and kept.
  CHECK(seg.rigs[0].field(Field::boneLen).count == 24);
  CHECK(seg.rigs[1].frame_count() == 25);
}

TEST_CASE("NUL-terminated base64 (the APR build) decodes to the same segment",
          "[segment][producer]") {
  const producer::Segment plain = producer::match_window(300, 30, 0);
  auto expected = decode(plain.json());
  REQUIRE(expected.ok());
  for (size_t nuls : {1, 2, 7}) {
    CAPTURE(nuls);
    producer::Segment terminated = plain;
    terminated.nul_terminators = nuls;
    const std::string json = terminated.json();
    REQUIRE(json.find("\\u0000\",\"boneOff\"") != std::string::npos);  // the first payload's end
    auto result = decode(json);
    INFO(result.error().to_string());
    REQUIRE(result.ok());
    CHECK(rigstream_test::same_segment(result.value(), expected.value()));
    require_producer_values(result.value(), plain);
    // The byte counts describe the zfp stream, not the terminators.
    CHECK(result.value().rigs[0].info[0].compressed_bytes == plain.rigs[0].loc.bytes.size());
  }
}

TEST_CASE("a payload whose length is a multiple of 4 only without its NUL decodes",
          "[segment][producer]") {
  // What failed before: "base64 length 405 is not a multiple of 4" for 404 characters + NUL
  // (base64 lengths are multiples of 4, so one NUL more never is).
  const producer::Segment made = producer::match_window(0, 30, 1);
  const std::string json = made.json();
  REQUIRE(json.find(rigstream::base64::encode(made.rigs[0].loc.bytes.data(),
                                              made.rigs[0].loc.bytes.size()) +
                    "\\u0000\"") != std::string::npos);
  auto result = decode(json);
  INFO(result.error().to_string());
  CHECK(result.ok());
}

TEST_CASE("\"rigs\": null is a segment without rigs, with its header", "[segment][producer]") {
  for (size_t nuls : {0, 1}) {
    const producer::Segment made = producer::empty_window(450, 30, nuls);
    const std::string json = made.json();
    REQUIRE(json == "{\"header\":{\"endFrame\":479,\"fps\":30.0,\"startFrame\":450},"
                    "\"rigs\":null,\"version\":\"0.3.0\"}");
    auto result = decode(json);
    INFO(result.error().to_string());
    REQUIRE(result.ok());
    CHECK(result.value().rigs.empty());
    CHECK(result.value().arena.empty());
    CHECK((result.value().startFrame == 450 && result.value().endFrame == 479));
    CHECK(result.value().fps == 30.0);
  }
  // Through a reused decoder and the C ABI as well (what the WASM build calls).
  const std::string json = producer::empty_window(0, 1).json();
  rigstream::SegmentDecoder decoder;
  CHECK(decoder.decode(reinterpret_cast<const uint8_t*>(json.data()), json.size()).ok());
  rs_decoder* c = rs_decoder_create();
  rs_segment* segment = nullptr;
  CHECK(rs_decode(c, reinterpret_cast<const uint8_t*>(json.data()), json.size(), &segment) == RS_OK);
  CHECK(rs_segment_rig_count(segment) == 0);
  CHECK(rs_segment_end_frame(segment) == 0);
  rs_segment_free(segment);
  rs_decoder_destroy(c);
}

TEST_CASE("numLen 24: the pose uses the first 20 lengths", "[segment][producer][pose]") {
  // The same rig with its 24 lengths, with only the first 20, and with other first 20.
  producer::Segment with24 = producer::match_window(0, 10);
  producer::Segment with20 = with24, other20 = with24;
  std::vector<double> lengths = with24.rigs[0].boneLen.values;
  lengths.resize(20);
  with20.rigs[0].boneLen = producer::make_stream(lengths);
  with20.rigs[0].numLen = 20;
  for (double& l : lengths) l *= 1.5;
  other20.rigs[0].boneLen = producer::make_stream(lengths);
  other20.rigs[0].numLen = 20;
  auto pose = [](const producer::Segment& made, float out[60]) {
    const std::string json = made.json();
    rs_decoder* c = rs_decoder_create();
    rs_segment* segment = nullptr;
    REQUIRE(rs_decode(c, reinterpret_cast<const uint8_t*>(json.data()), json.size(), &segment) ==
            RS_OK);
    CHECK(rs_rig_num(segment, 0, RS_NUM_LEN) == made.rigs[0].numLen);
    REQUIRE(rs_rig_pose(segment, 0, 4.5, out, nullptr) == RS_OK);
    rs_segment_free(segment);
    rs_decoder_destroy(c);
  };
  float a[60], b[60], c[60];
  pose(with24, a);
  pose(with20, b);
  pose(other20, c);
  // zfp codes blocks of 4 values independently, so the first 20 lengths decode alike.
  CHECK(std::memcmp(a, b, sizeof a) == 0);
  CHECK(std::memcmp(a, c, sizeof a) != 0);
}

TEST_CASE("a NUL anywhere but at the end of a payload is still base64_invalid",
          "[segment][producer][errors]") {
  const producer::Segment made = producer::match_window(120, 30);
  const std::string plain = made.json();
  const size_t at = payload_at(plain, made.rigs[0].loc);
  const size_t length = payload_length(made.rigs[0].loc);
  const std::string text = plain.substr(at, length);
  auto with_payload = [&](const std::string& payload) {
    return plain.substr(0, at) + payload + plain.substr(at + length);
  };
  struct Case {
    const char* what;
    std::string json_payload;  // as written in the JSON string
    std::string decoded;       // what the decoder is handed (escapes resolved)
  };
  const Case cases[] = {
      {"NUL in the middle", text.substr(0, 8) + "\\u0000" + text.substr(9),
       text.substr(0, 8) + std::string(1, '\0') + text.substr(9)},
      {"NUL then more base64", text + "\\u0000AAA", text + std::string(1, '\0') + "AAA"},
      {"NUL then a space", text + "\\u0000 ", text + std::string(1, '\0') + " "},
      {"NUL then padding", text.substr(0, 6) + "\\u0000=",
       text.substr(0, 6) + std::string(1, '\0') + "="},
      {"NUL first", "\\u0000" + text, std::string(1, '\0') + text},
      {"NULs, a character, a NUL", text + "\\u0000\\u0000A\\u0000", text + std::string(2, '\0') + "A"},
      {"an escaped backslash, not a NUL", text + "\\\\u0000", text + "\\u0000"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.what);
    const rigstream::Error error = decode(with_payload(c.json_payload)).error();
    CHECK(error.code == ErrorCode::base64_invalid);
    CHECK(error.path == "rigs[0].loc");
    // Exactly today's base64 message for the text the decoder sees (trailing NULs dropped).
    CHECK(error.message == base64_error(c.decoded).message);
  }
  // The messages name the NUL's offset.
  CHECK(decode(with_payload(cases[0].json_payload)).error().message ==
        "base64 has a bad byte 0x00 at offset 8");
}

TEST_CASE("a payload of NULs alone is the empty string", "[segment][producer][errors]") {
  producer::Segment made = producer::match_window(120, 30);
  const std::string plain = made.json();
  const size_t at = payload_at(plain, made.rigs[2].loc);
  const size_t length = payload_length(made.rigs[2].loc);
  auto ball_loc = [&](const std::string& payload) {
    return plain.substr(0, at) + payload + plain.substr(at + length);
  };
  // loc needs values: "\u0000" fails exactly as "" does (no zfp stream), never as a success.
  const rigstream::Error empty = decode(ball_loc("")).error();
  CHECK(empty.code != ErrorCode::ok);
  for (const char* nuls : {"\\u0000", "\\u0000\\u0000\\u0000"}) {
    CAPTURE(nuls);
    const rigstream::Error error = decode(ball_loc(nuls)).error();
    CHECK(error.code == empty.code);
    CHECK(error.path == "rigs[2].loc");
    CHECK(error.message == empty.message);
  }
  // A field whose count is 0 written as the APR encoding of no bytes is absent, like "".
  std::string json = plain;
  const std::string ball_key = "\"id\":\"ball\"";
  json.insert(json.find(ball_key), "\"boneOff\":\"\\u0000\",\"boneLen\":\"\\u0000\",");
  auto result = decode(json);
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  CHECK(!result.value().rigs[2].info[static_cast<int>(Field::boneOff)].present);
  CHECK(result.value().rigs[2].field(Field::boneLen).count == 0);
}

TEST_CASE("\"rigs\": null does not relax anything around it", "[segment][producer][errors]") {
  const std::string header = "\"header\":{\"endFrame\":29,\"fps\":30.0,\"startFrame\":0}";
  const std::string version = "\"version\":\"0.3.0\"";
  auto doc = [&](const std::string& rigs) { return "{" + header + "," + rigs + "," + version + "}"; };
  // A null rig, or a string that spells null, is not a segment without rigs.
  REQUIRE_ERROR(doc("\"rigs\":[null]"), ErrorCode::wrong_type, "rigs[0]");
  REQUIRE_ERROR(doc("\"rigs\":[{\"id\":\"7\",\"loc\":null}]"), ErrorCode::wrong_type, "rigs[0].loc");
  REQUIRE_ERROR(doc("\"rigs\":\"null\""), ErrorCode::wrong_type, "rigs");
  CHECK(decode(doc("\"rigs\":\"null\"")).error().message ==
        "must be an array of rigs (or null for none), found a string");
  REQUIRE_ERROR(doc("\"rigs\":{}"), ErrorCode::wrong_type, "rigs");
  // A malformed literal is malformed JSON; null given twice, or with an array, is a repeated key.
  REQUIRE_ERROR(doc("\"rigs\":nul"), ErrorCode::json_syntax, "rigs");
  REQUIRE_ERROR(doc("\"rigs\":nullx"), ErrorCode::json_syntax, "rigs");
  REQUIRE_ERROR(doc("\"rigs\":null,\"rigs\":null"), ErrorCode::bad_value, "rigs");
  REQUIRE_ERROR(doc("\"rigs\":null,\"rigs\":[]"), ErrorCode::bad_value, "rigs");
  // Rig keys outside a rig are unknown root keys: ignored, the segment still has no rigs.
  auto stray = decode(doc("\"rigs\":null,\"id\":\"7\",\"loc\":\"\\u0000\",\"startFrame\":40"));
  INFO(stray.error().to_string());
  REQUIRE(stray.ok());
  CHECK(stray.value().rigs.empty());
  // The header keeps every rule.
  REQUIRE_ERROR("{\"header\":{\"endFrame\":29,\"startFrame\":0},\"rigs\":null," + version + "}",
                ErrorCode::missing_key, "header.fps");
  REQUIRE_ERROR("{\"header\":{\"endFrame\":9,\"fps\":30.0,\"startFrame\":10},\"rigs\":null," +
                    version + "}",
                ErrorCode::bad_frame_range, "header.endFrame");
  REQUIRE_ERROR("{" + header + ",\"rigs\":null}", ErrorCode::missing_key, "version");
  REQUIRE_ERROR("{" + header + "," + version + "}", ErrorCode::missing_key, "rigs");
  // A rig-level range outside the header stays an error when rigs are present.
  producer::Segment made = producer::match_window(120, 30);
  made.rigs[1].endFrame = 150;
  REQUIRE_ERROR(made.json(), ErrorCode::bad_frame_range, "rigs[1].endFrame");
}
