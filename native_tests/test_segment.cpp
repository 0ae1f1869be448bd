// decode_segment (src/segment): the format decisions and rules of docs/format.md,
// checked on documents whose payloads libzfp compressed, against libzfp's own decompression.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "rigstream/segment.h"
#include "support/decode_exact.h"
#include "support/segment_builder.h"

using rigstream::DecodeOptions;
using rigstream::ErrorCode;
using rigstream::Field;
using rigstream::Segment;
using segtest::decode;
using segtest::quoted;
using segtest::to_base64;

namespace {


rigstream::Error decode_error(const std::string& text, const DecodeOptions& options = {}) {
  return decode(text, options).error();
}

// The decoded range equals libzfp's values bit for bit (NaN payloads included).
bool same_bits(const Segment& seg, const rigstream::Rig& rig, Field field,
               const std::vector<float>& expected) {
  const rigstream::FieldRange& range = rig.field(field);
  if (range.count != expected.size()) return false;
  if (expected.empty()) return true;
  return std::memcmp(seg.data(range), expected.data(), expected.size() * sizeof(float)) == 0;
}

#define REQUIRE_ERROR(text_expr, code_expr, path_expr)                                  \
  do {                                                                                  \
    const rigstream::Error error_ = decode_error(text_expr);                            \
    INFO("got " << rigstream::error_code_name(error_.code) << " " << error_.to_string()); \
    CHECK(error_.code == (code_expr));                                                  \
    CHECK(error_.path == (path_expr));                                                  \
    CHECK(!error_.message.empty());                                                     \
  } while (0)

// A minimal valid segment of one rig with only `loc`, for rules that need no other field.
struct OneRig {
  segtest::Field loc = segtest::make_field({3, 10}, 42);
  segtest::Object header, rig, root;
  OneRig() {
    header.set("startFrame", "0").set("endFrame", "9").set("fps", "25");
    rig.set("id", quoted("r")).set("loc", quoted(to_base64(loc.bytes)));
    root.set("version", quoted("0.3.0"));
  }
  std::string json() const {
    segtest::Object doc = root;
    if (!doc.has("header")) doc.set("header", header);
    if (!doc.has("rigs")) doc.set("rigs", "[" + rig.str() + "]");
    return doc.str();
  }
};

}  // namespace

TEST_CASE("the seed's example decodes bit for bit as libzfp decompresses it", "[segment]") {
  const segtest::SeedExample ex;
  auto result = decode(ex.json());
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  const Segment& seg = result.value();
  CHECK(seg.version == "0.3.0");
  CHECK(seg.startFrame == 120);
  CHECK(seg.endFrame == 149);
  CHECK(seg.fps == 30.0);
  REQUIRE(seg.rigs.size() == 3);

  const auto& p1 = seg.rigs[0];
  CHECK(p1.id == "player1");
  CHECK(p1.type == "athelete");
  CHECK(p1.name == "johnny-boy");
  CHECK(p1.startFrame == 120);
  CHECK(p1.endFrame == 149);
  CHECK(p1.frame_count() == 30);
  CHECK((p1.numRot == 20 && p1.numOff == 4 && p1.numLen == 20));
  CHECK(same_bits(seg, p1, Field::loc, ex.p1_loc.expected));
  CHECK(same_bits(seg, p1, Field::boneRot, ex.p1_rot.expected));
  CHECK(same_bits(seg, p1, Field::boneOff, ex.p1_off.expected));
  CHECK(same_bits(seg, p1, Field::boneLen, ex.p1_len.expected));

  const auto& p2 = seg.rigs[1];
  CHECK(p2.id == "player2");
  CHECK(p2.startFrame == 121);
  CHECK(p2.endFrame == 146);
  CHECK(p2.frame_count() == 26);
  CHECK(same_bits(seg, p2, Field::loc, ex.p2_loc.expected));
  CHECK(same_bits(seg, p2, Field::boneRot, ex.p2_rot.expected));
  CHECK(same_bits(seg, p2, Field::boneOff, ex.p2_off.expected));
  CHECK(same_bits(seg, p2, Field::boneLen, ex.p2_len.expected));

  const auto& ball = seg.rigs[2];
  CHECK((ball.id == "ball" && ball.type == "ball" && ball.name == "ball"));
  CHECK((ball.numRot == 1 && ball.numOff == 0 && ball.numLen == 0));
  CHECK(same_bits(seg, ball, Field::loc, ex.ball_loc.expected));
  CHECK(same_bits(seg, ball, Field::boneRot, ex.ball_rot.expected));
  CHECK(ball.field(Field::boneOff).count == 0);
  CHECK(ball.field(Field::boneLen).count == 0);
  CHECK(!ball.info[static_cast<int>(Field::boneOff)].present);
}

TEST_CASE("the arena holds every field back to back and FieldInfo describes each stream",
          "[segment]") {
  const segtest::SeedExample ex;
  auto result = decode(ex.json());
  REQUIRE(result.ok());
  const Segment& seg = result.value();
  uint64_t next = 0;
  for (const auto& rig : seg.rigs)
    for (int f = 0; f < rigstream::kFieldCount; ++f) {
      const auto& range = rig.fields[f];
      if (range.count == 0) continue;
      CHECK(range.offset == next);
      next += range.count;
      CHECK(rig.info[f].present);
      CHECK(rig.info[f].header.value_count() == range.count);
    }
  CHECK(seg.arena.size() == next);
  const auto& rot_info = seg.rigs[1].info[static_cast<int>(Field::boneRot)];
  CHECK(rot_info.compressed_bytes == ex.p2_rot.bytes.size());
  CHECK(rot_info.header.dims == 4);
  CHECK(rot_info.header.size[3] == 26);
}

TEST_CASE("float64 streams decode to libzfp's doubles rounded to float32", "[segment]") {
  segtest::Zfp z;
  z.float64 = true;
  z.tolerance = 1e-6;
  const segtest::SeedExample ex(z);
  auto result = decode(ex.json());
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  const Segment& seg = result.value();
  CHECK(same_bits(seg, seg.rigs[0], Field::boneRot, ex.p1_rot.expected));
  CHECK(same_bits(seg, seg.rigs[1], Field::boneRot, ex.p2_rot.expected));
  CHECK(same_bits(seg, seg.rigs[2], Field::loc, ex.ball_loc.expected));
  CHECK(seg.rigs[0].info[0].header.type == rigstream::zfp::ScalarType::float64);
}

TEST_CASE("every zfp mode decodes as libzfp decodes it", "[segment]") {
  using Mode = segtest::Zfp::Mode;
  for (Mode mode : {Mode::accuracy, Mode::precision, Mode::rate, Mode::reversible}) {
    segtest::Zfp z;
    z.mode = mode;
    const segtest::SeedExample ex(z);
    auto result = decode(ex.json());
    INFO("mode " << static_cast<int>(mode) << ": " << result.error().to_string());
    REQUIRE(result.ok());
    CHECK(same_bits(result.value(), result.value().rigs[1], Field::boneOff, ex.p2_off.expected));
    CHECK(same_bits(result.value(), result.value().rigs[0], Field::boneLen, ex.p1_len.expected));
  }
}

TEST_CASE("any 1D to 4D layout whose product is the expected count is accepted", "[segment]") {
  const std::vector<segtest::Shape> shapes = {{120}, {4, 30}, {30, 4}, {2, 2, 30}, {1, 4, 1, 30},
                                              {2, 2, 3, 10}};
  for (const auto& shape : shapes) {
    segtest::SeedExample ex;
    const segtest::Field rot = segtest::make_field(shape, 77);
    ex.ball.set("boneRot", quoted(to_base64(rot.bytes)));
    auto result = decode(ex.json());
    INFO("dims " << shape.size() << ": " << result.error().to_string());
    REQUIRE(result.ok());
    CHECK(same_bits(result.value(), result.value().rigs[2], Field::boneRot, rot.expected));
  }
}

TEST_CASE("rot is accepted as an alias of boneRot", "[segment]") {
  segtest::SeedExample ex;
  ex.ball.remove("boneRot").set("rot", quoted(to_base64(ex.ball_rot.bytes)));
  auto result = decode(ex.json());
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  CHECK(same_bits(result.value(), result.value().rigs[2], Field::boneRot, ex.ball_rot.expected));
}

TEST_CASE("boneRot and rot on the same rig are rejected as bad_value", "[segment]") {
  segtest::SeedExample ex;
  ex.ball.set("rot", quoted(to_base64(ex.ball_rot.bytes)));
  REQUIRE_ERROR(ex.json(), ErrorCode::bad_value, "rigs[2].rot");
}

TEST_CASE("a known key given twice in one object is rejected as bad_value", "[segment]") {
  {
    segtest::SeedExample ex;
    ex.player2.append("numRot", "20");
    REQUIRE_ERROR(ex.json(), ErrorCode::bad_value, "rigs[1].numRot");
  }
  {
    segtest::SeedExample ex;
    ex.header.append("fps", "30");
    REQUIRE_ERROR(ex.json(), ErrorCode::bad_value, "header.fps");
  }
  {
    segtest::SeedExample ex;
    ex.root.append("version", quoted("0.3.0"));
    REQUIRE_ERROR(ex.json(), ErrorCode::bad_value, "version");
  }
}

TEST_CASE("unknown keys are ignored wherever they are, whatever valid JSON they hold",
          "[segment]") {
  segtest::SeedExample ex;
  const std::string junk = R"({"a": [1, -2.5e-3, true, false, null, "\u00e9\"\\", {"b": []}]})";
  ex.root.set("comment", junk);
  ex.header.set("generator", junk).set("fpsNote", "1e999");
  ex.player1.set("team", junk).set("jersey", "-0");
  ex.player1.append("team", "\"duplicates of unknown keys are fine\"");
  auto result = decode(ex.json());
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  CHECK(same_bits(result.value(), result.value().rigs[0], Field::loc, ex.p1_loc.expected));
}

TEST_CASE("keys may come in any order and hold JSON escapes", "[segment]") {
  segtest::SeedExample ex;
  std::string loc = to_base64(ex.ball_loc.bytes);
  std::string escaped;
  for (char c : loc) escaped += (c == '/') ? std::string("\\/") : std::string(1, c);
  ex.ball.remove("loc").set("\\u006coc", quoted(escaped));  // "loc" spelled with an escape
  segtest::Object doc;
  doc.set("rigs", ex.rigs_json()).set("header", ex.header).set("version", quoted("0.3.0"));
  auto result = decode(doc.str());
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  CHECK(same_bits(result.value(), result.value().rigs[2], Field::loc, ex.ball_loc.expected));
}

TEST_CASE("numOff and numLen default to 0, type and name to empty strings", "[segment]") {
  OneRig one;
  auto result = decode(one.json());
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  const auto& rig = result.value().rigs[0];
  CHECK((rig.numRot == 0 && rig.numOff == 0 && rig.numLen == 0));
  CHECK((rig.type.empty() && rig.name.empty()));
  CHECK(same_bits(result.value(), rig, Field::loc, one.loc.expected));
}

TEST_CASE("an empty payload string for a field whose count is 0 counts as absent", "[segment]") {
  OneRig one;
  one.rig.set("boneRot", quoted("")).set("boneLen", quoted(""));
  auto result = decode(one.json());
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  CHECK(!result.value().rigs[0].info[static_cast<int>(Field::boneRot)].present);
}

TEST_CASE("a segment without rigs is valid", "[segment]") {
  OneRig one;
  one.root.set("rigs", "[]");
  auto result = decode(one.json());
  REQUIRE(result.ok());
  CHECK(result.value().rigs.empty());
  CHECK(result.value().arena.empty());
}

TEST_CASE("each missing required key is reported as missing_key with its path", "[segment]") {
  auto without = [](auto edit) {
    segtest::SeedExample ex;
    edit(ex);
    return ex.json();
  };
  using Ex = segtest::SeedExample;
  REQUIRE_ERROR(without([](Ex& e) { e.root.remove("version"); }), ErrorCode::missing_key,
                "version");
  REQUIRE_ERROR(without([](Ex& e) { e.include_header = false; }), ErrorCode::missing_key,
                "header");
  REQUIRE_ERROR(without([](Ex& e) { e.header.remove("startFrame"); }), ErrorCode::missing_key,
                "header.startFrame");
  REQUIRE_ERROR(without([](Ex& e) { e.header.remove("endFrame"); }), ErrorCode::missing_key,
                "header.endFrame");
  REQUIRE_ERROR(without([](Ex& e) { e.header.remove("fps"); }), ErrorCode::missing_key,
                "header.fps");
  REQUIRE_ERROR(without([](Ex& e) { e.include_rigs = false; }), ErrorCode::missing_key, "rigs");
  REQUIRE_ERROR(without([](Ex& e) { e.player2.remove("id"); }), ErrorCode::missing_key,
                "rigs[1].id");
  REQUIRE_ERROR(without([](Ex& e) { e.player1.remove("loc"); }), ErrorCode::missing_key,
                "rigs[0].loc");
  REQUIRE_ERROR(without([](Ex& e) { e.ball.remove("boneRot"); }), ErrorCode::missing_key,
                "rigs[2].boneRot");
  REQUIRE_ERROR(without([](Ex& e) { e.player1.remove("boneOff"); }), ErrorCode::missing_key,
                "rigs[0].boneOff");
  REQUIRE_ERROR(without([](Ex& e) { e.player2.remove("boneLen"); }), ErrorCode::missing_key,
                "rigs[1].boneLen");
}

TEST_CASE("each mistyped key is reported as wrong_type with its path", "[segment]") {
  struct Case {
    const char* object;  // "root", "header", "rig"
    const char* key;
    const char* value;
    const char* path;
  };
  const Case cases[] = {
      {"root", "version", "3", "version"},
      {"root", "version", "null", "version"},
      {"root", "header", "[]", "header"},
      {"root", "rigs", "{}", "rigs"},
      {"root", "rigs", "[\"player\"]", "rigs[0]"},
      {"header", "startFrame", "\"120\"", "header.startFrame"},
      {"header", "startFrame", "120.0", "header.startFrame"},
      {"header", "endFrame", "1.49e2", "header.endFrame"},
      {"header", "fps", "\"30\"", "header.fps"},
      {"header", "fps", "[30]", "header.fps"},
      {"rig", "id", "5", "rigs[0].id"},
      {"rig", "type", "{}", "rigs[0].type"},
      {"rig", "name", "null", "rigs[0].name"},
      {"rig", "startFrame", "true", "rigs[0].startFrame"},
      {"rig", "numRot", "\"20\"", "rigs[0].numRot"},
      {"rig", "numOff", "4.5", "rigs[0].numOff"},
      {"rig", "numLen", "[]", "rigs[0].numLen"},
      {"rig", "loc", "5", "rigs[0].loc"},
      {"rig", "boneRot", "[1, 2]", "rigs[0].boneRot"},
      {"rig", "rot", "false", "rigs[0].rot"},
      {"rig", "boneOff", "null", "rigs[0].boneOff"},
      {"rig", "boneLen", "{}", "rigs[0].boneLen"},
      {"rig", "zfp", "\"accuracy\"", "rigs[0].zfp"},
  };
  for (const Case& c : cases) {
    segtest::SeedExample ex;
    if (std::strcmp(c.object, "root") == 0) ex.root.set(c.key, c.value);
    if (std::strcmp(c.object, "header") == 0) ex.header.set(c.key, c.value);
    if (std::strcmp(c.object, "rig") == 0) {
      if (std::strcmp(c.key, "rot") == 0) ex.player1.remove("boneRot");  // not both aliases
      ex.player1.set(c.key, c.value);
    }
    CAPTURE(c.key, c.value);
    REQUIRE_ERROR(ex.json(), ErrorCode::wrong_type, c.path);
  }
  REQUIRE_ERROR("[]", ErrorCode::wrong_type, "");
  REQUIRE_ERROR("\"0.3.0\"", ErrorCode::wrong_type, "");
}

TEST_CASE("values of the right type outside their domain are bad_value", "[segment]") {
  auto with = [](const char* object, const char* key, const char* value) {
    segtest::SeedExample ex;
    if (std::strcmp(object, "header") == 0) ex.header.set(key, value);
    if (std::strcmp(object, "rig") == 0) ex.player2.set(key, value);
    return ex.json();
  };
  REQUIRE_ERROR(with("header", "fps", "0"), ErrorCode::bad_value, "header.fps");
  REQUIRE_ERROR(with("header", "fps", "-30"), ErrorCode::bad_value, "header.fps");
  REQUIRE_ERROR(with("header", "fps", "1e400"), ErrorCode::bad_value, "header.fps");
  REQUIRE_ERROR(with("header", "startFrame", "99999999999999999999"), ErrorCode::bad_value,
                "header.startFrame");
  REQUIRE_ERROR(with("rig", "numRot", "-1"), ErrorCode::bad_value, "rigs[1].numRot");
  REQUIRE_ERROR(with("rig", "id", quoted("player1").c_str()), ErrorCode::bad_value, "rigs[1].id");
}

TEST_CASE("versions 0.3.x are accepted and others are unsupported_version", "[segment]") {
  for (const char* version : {"0.3.0", "0.3.1", "0.3.12", "0.3.999"}) {
    segtest::SeedExample ex;
    ex.root.set("version", quoted(version));
    CAPTURE(version);
    auto result = decode(ex.json());
    REQUIRE(result.ok());
    CHECK(result.value().version == version);
  }
  for (const char* version : {"0.3", "0.3.", "0.30.0", "0.3.x", "0.3.0-beta", " 0.3.0", "0.3.0 ",
                              "1.0.0", "0.2.9", "", "v0.3.0", "0.3.-1"}) {
    segtest::SeedExample ex;
    ex.root.set("version", quoted(version));
    CAPTURE(version);
    REQUIRE_ERROR(ex.json(), ErrorCode::unsupported_version, "version");
  }
}

TEST_CASE("strict_version false accepts any version string, but still wants a string",
          "[segment]") {
  DecodeOptions relaxed;
  relaxed.strict_version = false;
  segtest::SeedExample ex;
  ex.root.set("version", quoted("1.0.0"));
  auto result = decode(ex.json(), relaxed);
  REQUIRE(result.ok());
  CHECK(result.value().version == "1.0.0");
  ex.root.set("version", "1");
  CHECK(decode(ex.json(), relaxed).error().code == ErrorCode::wrong_type);
}

TEST_CASE("frame ranges: endFrame before startFrame or a rig outside the header is "
          "bad_frame_range", "[segment]") {
  {
    segtest::SeedExample ex;
    ex.header.set("endFrame", "119");
    REQUIRE_ERROR(ex.json(), ErrorCode::bad_frame_range, "header.endFrame");
  }
  {
    segtest::SeedExample ex;
    ex.player2.set("startFrame", "119");
    REQUIRE_ERROR(ex.json(), ErrorCode::bad_frame_range, "rigs[1].startFrame");
  }
  {
    segtest::SeedExample ex;
    ex.player2.set("endFrame", "150");
    REQUIRE_ERROR(ex.json(), ErrorCode::bad_frame_range, "rigs[1].endFrame");
  }
  {
    segtest::SeedExample ex;
    ex.player2.set("startFrame", "140").set("endFrame", "130");
    REQUIRE_ERROR(ex.json(), ErrorCode::bad_frame_range, "rigs[1].endFrame");
  }
  {  // only startFrame given: endFrame is the header's, so loc must cover 140..149
    segtest::SeedExample ex;
    const segtest::Field loc = segtest::make_field({3, 10}, 5);
    ex.player2.remove("endFrame").set("startFrame", "140").set("numRot", "0").set("numOff", "0")
        .set("numLen", "0").remove("boneRot").remove("boneOff").remove("boneLen")
        .set("loc", quoted(to_base64(loc.bytes)));
    auto result = decode(ex.json());
    INFO(result.error().to_string());
    REQUIRE(result.ok());
    CHECK(result.value().rigs[1].startFrame == 140);
    CHECK(result.value().rigs[1].endFrame == 149);
    CHECK(same_bits(result.value(), result.value().rigs[1], Field::loc, loc.expected));
  }
  {  // a single-frame segment, negative frame numbers included
    OneRig one;
    const segtest::Field loc = segtest::make_field({3}, 6);
    one.header.set("startFrame", "-5").set("endFrame", "-5");
    one.rig.set("loc", quoted(to_base64(loc.bytes)));
    auto result = decode(one.json());
    INFO(result.error().to_string());
    REQUIRE(result.ok());
    CHECK(result.value().rigs[0].frame_count() == 1);
  }
}

TEST_CASE("a stream whose value count differs from the JSON's is count_mismatch", "[segment]") {
  {
    segtest::SeedExample ex;
    const segtest::Field short_loc = segtest::make_field({3, 29}, 11);
    ex.player1.set("loc", quoted(to_base64(short_loc.bytes)));
    const rigstream::Error error = decode_error(ex.json());
    CHECK(error.code == ErrorCode::count_mismatch);
    CHECK(error.path == "rigs[0].loc");
    CHECK(error.message.find("expected 90 values (30 frames x 3)") != std::string::npos);
    CHECK(error.message.find("3x29 = 87") != std::string::npos);
  }
  {  // numRot says 20, the stream holds 19 rotations per frame
    segtest::SeedExample ex;
    const segtest::Field rot = segtest::make_field({76, 26}, 12);
    ex.player2.set("boneRot", quoted(to_base64(rot.bytes)));
    const rigstream::Error error = decode_error(ex.json());
    CHECK(error.code == ErrorCode::count_mismatch);
    CHECK(error.path == "rigs[1].boneRot");
    CHECK(error.message.find("26 frames x 20 rotations x 4") != std::string::npos);
  }
  {  // a field given while its count is 0
    OneRig one;
    const segtest::Field len = segtest::make_field({20}, 13);
    one.rig.set("boneLen", quoted(to_base64(len.bytes)));
    REQUIRE_ERROR(one.json(), ErrorCode::count_mismatch, "rigs[0].boneLen");
  }
}

TEST_CASE("payload errors carry the field's path", "[segment]") {
  {
    segtest::SeedExample ex;
    ex.player1.set("boneOff", quoted("AAA*"));
    REQUIRE_ERROR(ex.json(), ErrorCode::base64_invalid, "rigs[0].boneOff");
  }
  {
    segtest::SeedExample ex;
    ex.player1.set("boneOff", quoted("AAAAA"));
    REQUIRE_ERROR(ex.json(), ErrorCode::base64_invalid, "rigs[0].boneOff");
  }
  {  // a stream that is not zfp
    segtest::SeedExample ex;
    const uint8_t junk[] = {'n', 'o', 't', ' ', 'z', 'f', 'p', '!', 0, 0, 0, 0};
    ex.ball.set("loc", quoted(rigstream::base64::encode(junk, sizeof junk)));
    REQUIRE_ERROR(ex.json(), ErrorCode::zfp_bad_magic, "rigs[2].loc");
  }
  {  // the stream cut in half
    segtest::SeedExample ex;
    std::vector<uint8_t> cut(ex.p1_rot.bytes.begin(),
                             ex.p1_rot.bytes.begin() + ex.p1_rot.bytes.size() / 2);
    ex.player1.set("boneRot", quoted(to_base64(cut)));
    REQUIRE_ERROR(ex.json(), ErrorCode::zfp_truncated, "rigs[0].boneRot");
  }
  {  // 8 bytes of garbage after the stream
    segtest::SeedExample ex;
    std::vector<uint8_t> longer(ex.p1_rot.bytes);
    longer.insert(longer.end(), 8, 0xab);
    ex.player1.set("boneRot", quoted(to_base64(longer)));
    REQUIRE_ERROR(ex.json(), ErrorCode::zfp_trailing_data, "rigs[0].boneRot");
  }
}

TEST_CASE("header-less streams decode with the JSON's zfp parameters", "[segment][headerless]") {
  struct Case {
    const char* json;
    segtest::Zfp z;
  };
  auto zfp = [](segtest::Zfp::Mode mode, bool float64) {
    segtest::Zfp z;
    z.mode = mode;
    z.float64 = float64;
    z.write_header = false;
    z.tolerance = 1e-4;
    z.precision = 14;
    z.rate = 12;
    return z;
  };
  using Mode = segtest::Zfp::Mode;
  const Case cases[] = {
      {R"({"type": "float", "mode": "accuracy", "tolerance": 1e-4})", zfp(Mode::accuracy, false)},
      {R"({"type": "double", "mode": "accuracy", "tolerance": 1e-4})", zfp(Mode::accuracy, true)},
      {R"({"mode": "precision", "precision": 14})", zfp(Mode::precision, false)},
      {R"({"type": "float", "mode": "rate", "rate": 12})", zfp(Mode::rate, false)},
      {R"({"type": "double", "mode": "rate", "rate": 12})", zfp(Mode::rate, true)},
      {R"({"type": "float", "mode": "reversible"})", zfp(Mode::reversible, false)},
  };
  for (const Case& c : cases) {
    for (bool on_rig : {true, false}) {
      CAPTURE(c.json, on_rig);
      segtest::SeedExample ex;
      const segtest::Field loc = segtest::make_field({90}, 21, c.z);
      ex.player1.set("loc", quoted(to_base64(loc.bytes)));
      if (on_rig) {
        ex.player1.set("zfp", c.json);
      } else {
        ex.header.set("zfp", c.json);
      }
      auto result = decode(ex.json());
      INFO(result.error().to_string());
      REQUIRE(result.ok());
      CHECK(same_bits(result.value(), result.value().rigs[0], Field::loc, loc.expected));
      // Streams with a header ignore the parameters.
      CHECK(same_bits(result.value(), result.value().rigs[0], Field::boneRot, ex.p1_rot.expected));
    }
  }
}

TEST_CASE("a rig's zfp parameters win over the header's", "[segment][headerless]") {
  segtest::Zfp z;
  z.write_header = false;
  z.mode = segtest::Zfp::Mode::precision;
  z.precision = 10;
  const segtest::Field loc = segtest::make_field({90}, 22, z);
  segtest::SeedExample ex;
  ex.header.set("zfp", R"({"mode": "precision", "precision": 30})");
  ex.player1.set("zfp", R"({"mode": "precision", "precision": 10})")
      .set("loc", quoted(to_base64(loc.bytes)));
  auto result = decode(ex.json());
  INFO(result.error().to_string());
  REQUIRE(result.ok());
  CHECK(same_bits(result.value(), result.value().rigs[0], Field::loc, loc.expected));
}

TEST_CASE("a header-less stream without zfp parameters is zfp_bad_magic", "[segment][headerless]") {
  segtest::Zfp z;
  z.write_header = false;
  const segtest::Field loc = segtest::make_field({90}, 23, z);
  segtest::SeedExample ex;
  ex.player1.set("loc", quoted(to_base64(loc.bytes)));
  ex.player2.set("zfp", R"({"mode": "reversible"})");  // another rig's parameters do not apply
  REQUIRE_ERROR(ex.json(), ErrorCode::zfp_bad_magic, "rigs[0].loc");
}

TEST_CASE("malformed zfp parameter objects are rejected with their path", "[segment][headerless]") {
  auto with = [](const char* zfp) {
    segtest::SeedExample ex;
    ex.ball.set("zfp", zfp);
    return ex.json();
  };
  REQUIRE_ERROR(with(R"({"type": "float"})"), ErrorCode::missing_key, "rigs[2].zfp.mode");
  REQUIRE_ERROR(with(R"({"mode": "accuracy"})"), ErrorCode::missing_key, "rigs[2].zfp.tolerance");
  REQUIRE_ERROR(with(R"({"mode": "precision"})"), ErrorCode::missing_key, "rigs[2].zfp.precision");
  REQUIRE_ERROR(with(R"({"mode": "rate"})"), ErrorCode::missing_key, "rigs[2].zfp.rate");
  REQUIRE_ERROR(with(R"({"mode": "fast"})"), ErrorCode::bad_value, "rigs[2].zfp.mode");
  REQUIRE_ERROR(with(R"({"type": "int32", "mode": "reversible"})"), ErrorCode::bad_value,
                "rigs[2].zfp.type");
  REQUIRE_ERROR(with(R"({"mode": "accuracy", "tolerance": -1})"), ErrorCode::bad_value,
                "rigs[2].zfp.tolerance");
  REQUIRE_ERROR(with(R"({"mode": "precision", "precision": 0})"), ErrorCode::bad_value,
                "rigs[2].zfp.precision");
  REQUIRE_ERROR(with(R"({"mode": "precision", "precision": 65})"), ErrorCode::bad_value,
                "rigs[2].zfp.precision");
  REQUIRE_ERROR(with(R"({"mode": "rate", "rate": 0})"), ErrorCode::bad_value, "rigs[2].zfp.rate");
  REQUIRE_ERROR(with(R"({"mode": 1})"), ErrorCode::wrong_type, "rigs[2].zfp.mode");
  REQUIRE_ERROR(with(R"({"mode": "precision", "precision": 1.5})"), ErrorCode::wrong_type,
                "rigs[2].zfp.precision");
}

TEST_CASE("a tiny segment claiming 2^31 frames is limit_exceeded before any allocation",
          "[segment][limits]") {
  OneRig one;
  one.header.set("startFrame", "0").set("endFrame", "2147483647");
  REQUIRE_ERROR(one.json(), ErrorCode::limit_exceeded, "header.endFrame");
  // The whole int64 range: the span itself would overflow a signed difference.
  one.header.set("startFrame", "-9223372036854775808").set("endFrame", "9223372036854775807");
  REQUIRE_ERROR(one.json(), ErrorCode::limit_exceeded, "header.endFrame");
}

TEST_CASE("counts above Limits::max_joints are limit_exceeded", "[segment][limits]") {
  for (const char* key : {"numRot", "numOff", "numLen"}) {
    segtest::SeedExample ex;
    ex.player1.set(key, "1025");
    REQUIRE_ERROR(ex.json(), ErrorCode::limit_exceeded, std::string("rigs[0].") + key);
    ex.player1.set(key, "9223372036854775807");
    REQUIRE_ERROR(ex.json(), ErrorCode::limit_exceeded, std::string("rigs[0].") + key);
  }
}

TEST_CASE("value counts that overflow 64 bits are limit_exceeded even with every limit raised",
          "[segment][limits]") {
  DecodeOptions open;
  open.limits.max_frames = UINT64_MAX;
  open.limits.max_joints = UINT32_MAX;
  open.limits.max_values_per_field = UINT64_MAX;
  open.limits.max_total_values = UINT64_MAX;
  OneRig one;
  // 2^64 - 1 frames: the span fits 64 bits, loc = frames x 3 does not.
  one.header.set("startFrame", "-9223372036854775808").set("endFrame", "9223372036854775806");
  one.rig.set("numRot", "4096").set("boneRot", quoted("AAAA"));
  const rigstream::Error error = decode_error(one.json(), open);
  CHECK(error.code == ErrorCode::limit_exceeded);
  CHECK(error.path == "rigs[0].loc");  // loc = frames x 3 overflows first
}

TEST_CASE("a segment bigger than the platform can address is out_of_memory, never a wrapped size",
          "[segment][limits]") {
  DecodeOptions open;
  open.limits.max_frames = UINT64_MAX;
  open.limits.max_values_per_field = UINT64_MAX;
  open.limits.max_total_values = UINT64_MAX;
  OneRig one;
  one.header.set("startFrame", "0").set("endFrame", "1152921504606846975");  // 2^60 frames
  const rigstream::Error error = decode_error(one.json(), open);
  CHECK(error.code == ErrorCode::out_of_memory);
  CHECK(error.path == "rigs[0].loc");
}

TEST_CASE("each configurable limit is enforced with its own path", "[segment][limits]") {
  const segtest::SeedExample ex;
  const std::string text = ex.json();
  REQUIRE(decode(text).ok());
  {
    DecodeOptions o;
    o.limits.max_input_bytes = text.size() - 1;
    CHECK(decode_error(text, o).code == ErrorCode::input_too_large);
    o.limits.max_input_bytes = text.size();
    CHECK(decode(text, o).ok());
  }
  {
    DecodeOptions o;
    o.limits.max_rigs = 2;
    const rigstream::Error error = decode_error(text, o);
    CHECK(error.code == ErrorCode::limit_exceeded);
    CHECK(error.path == "rigs");
    o.limits.max_rigs = 3;
    CHECK(decode(text, o).ok());
  }
  {
    DecodeOptions o;
    o.limits.max_frames = 29;
    const rigstream::Error error = decode_error(text, o);
    CHECK(error.code == ErrorCode::limit_exceeded);
    CHECK(error.path == "header.endFrame");
    o.limits.max_frames = 30;
    CHECK(decode(text, o).ok());
  }
  {
    DecodeOptions o;
    o.limits.max_joints = 19;
    const rigstream::Error error = decode_error(text, o);
    CHECK(error.code == ErrorCode::limit_exceeded);
    CHECK(error.path == "rigs[0].numRot");
  }
  {
    DecodeOptions o;
    o.limits.max_values_per_field = 30 * 80 - 1;  // player1's boneRot
    const rigstream::Error error = decode_error(text, o);
    CHECK(error.code == ErrorCode::limit_exceeded);
    CHECK(error.path == "rigs[0].boneRot");
  }
  {
    DecodeOptions o;
    const uint64_t p1 = 90 + 2400 + 360 + 20;
    o.limits.max_total_values = p1 + 77;  // player2's loc (78 values) crosses it
    const rigstream::Error error = decode_error(text, o);
    CHECK(error.code == ErrorCode::limit_exceeded);
    CHECK(error.path == "rigs[1].loc");
  }
  {
    DecodeOptions o;
    // Root, "rigs", a rig and its "extra" array make 4 levels; the array inside is the 5th.
    o.limits.max_json_depth = 4;
    segtest::SeedExample deep;
    deep.ball.set("extra", "[[1]]");
    const rigstream::Error error = decode_error(deep.json(), o);
    CHECK(error.code == ErrorCode::limit_exceeded);
    CHECK(error.path == "rigs[2].extra[0]");
    o.limits.max_json_depth = 5;
    CHECK(decode(deep.json(), o).ok());
    // Below 4 the limit is raised to 4, the depth of the segment's own structure.
    o.limits.max_json_depth = 1;
    segtest::SeedExample flat;
    flat.ball.set("extra", "[1]").set("zfp", R"({"mode": "reversible"})");
    CHECK(decode(flat.json(), o).ok());
  }
}

TEST_CASE("malformed JSON anywhere is json_syntax, even after a key that is wrong",
          "[segment][json]") {
  const char* malformed[] = {"[1 true]", "{\"a\" 1}", "[1,]", "\"\\x\"", "01", "-", "tru",
                             "[\"\x01\"]", "{\"a\":1,}", "nul", "1.", "[}"};
  for (const char* bad : malformed) {
    CAPTURE(bad);
    segtest::SeedExample unknown_key;
    unknown_key.player2.set("extra", bad);
    CHECK(decode_error(unknown_key.json()).code == ErrorCode::json_syntax);
    // A known key holding the bad value: its type is wrong too, but malformed JSON comes first.
    segtest::SeedExample known_key;
    known_key.header.set("fps", bad);
    CHECK(decode_error(known_key.json()).code == ErrorCode::json_syntax);
    // A wrong key early in the document, malformed JSON later.
    segtest::SeedExample later;
    later.root.set("version", "5");
    later.ball.set("extra", bad);
    CHECK(decode_error(later.json()).code == ErrorCode::json_syntax);
  }
}

TEST_CASE("json_syntax errors say at which byte the parser stopped", "[segment][json]") {
  const rigstream::Error error = decode_error(R"({"a": [1 2]})");
  CHECK(error.code == ErrorCode::json_syntax);
  CHECK(error.path == "a[1]");
  CHECK(error.message.find("at byte 9") != std::string::npos);  // the "2"
}

TEST_CASE("the document must end after the root object", "[segment][json]") {
  const std::string valid = segtest::SeedExample().json();
  REQUIRE(decode(valid).ok());
  CHECK(decode(valid + " \n\t").ok());
  for (const char* tail : {"}", "]", "x", "{}", "0", ",", "\"\""}) {
    CAPTURE(tail);
    CHECK(decode_error(valid + tail).code == ErrorCode::json_syntax);
  }
  std::string with_nul = valid;
  with_nul += '\0';
  CHECK(decode_error(with_nul).code == ErrorCode::json_syntax);
}

TEST_CASE("empty and null inputs are rejected with their codes", "[segment]") {
  CHECK(rigstream::decode_segment(nullptr, 0).error().code == ErrorCode::json_syntax);
  CHECK(rigstream::decode_segment(nullptr, 10).error().code == ErrorCode::invalid_argument);
  CHECK(decode_error("   ").code == ErrorCode::json_syntax);
  CHECK(decode_error("\xff\xfe{}").code == ErrorCode::json_syntax);
}

TEST_CASE("every prefix of a valid segment is rejected without a crash", "[segment][json]") {
  const std::string text = OneRig().json();
  for (size_t n = 0; n < text.size(); ++n) {
    const rigstream::Error error = decode_error(text.substr(0, n));
    CAPTURE(n);
    CHECK(error.code != ErrorCode::ok);
  }
}
