// The libzfp encoder of the tools and the `dump` text format, in-process:
//  - compress_field writes one full-header zfp stream per layout, libzfp reads it back;
//  - automatic layout keeps the smallest stream;
//  - encode_segment writes the seed's JSON shape, and decode_segment reads it back;
//  - dump floats parse back to the identical float32; strings are escaped properly;
//  - parse_dump_json rejects bad input with exact codes and paths.
#include <catch2/catch.hpp>
#include <simdjson.h>
#include <zfp.h>

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "dump_format.h"
#include "encoder.h"
#include "rigstream/segment.h"

using rigstream::ErrorCode;
using rigstream::Result;
using namespace rigstream::tools;

namespace {

struct ReadBack {
  zfp_type type = zfp_type_none;
  uint32_t dims = 0;
  size_t size[4] = {0, 0, 0, 0};
  zfp_mode mode = zfp_mode_null;
  double rate = 0;
  std::vector<float> values;
};

// Reads a stream with libzfp: header (ZFP_HEADER_FULL) and values.
ReadBack libzfp_read(std::vector<uint8_t> stream) {
  ReadBack out;
  zfp_field* field = zfp_field_alloc();
  zfp_stream* zfp = zfp_stream_open(nullptr);
  bitstream* bits = stream_open(stream.data(), stream.size());
  zfp_stream_set_bit_stream(zfp, bits);
  zfp_stream_rewind(zfp);
  if (zfp_read_header(zfp, field, ZFP_HEADER_FULL) != 0) {
    out.type = field->type;
    out.dims = zfp_field_dimensionality(field);
    size_t n[4] = {0, 0, 0, 0};
    const size_t count = zfp_field_size(field, n);
    for (int d = 0; d < 4; ++d) out.size[d] = n[d];
    out.mode = zfp_stream_compression_mode(zfp);
    out.rate = out.mode == zfp_mode_fixed_rate ? zfp_stream_rate(zfp, out.dims) : 0;
    if (out.type == zfp_type_double) {
      std::vector<double> wide(count);
      zfp_field_set_pointer(field, wide.data());
      if (zfp_decompress(zfp, field) != 0) out.values.assign(wide.begin(), wide.end());
    } else {
      out.values.resize(count);
      zfp_field_set_pointer(field, out.values.data());
      if (zfp_decompress(zfp, field) == 0) out.values.clear();
    }
  }
  stream_close(bits);
  zfp_stream_close(zfp);
  zfp_field_free(field);
  return out;
}

std::vector<float> smooth(uint64_t components, uint64_t frames, float scale = 1) {
  std::vector<float> values;
  for (uint64_t f = 0; f < frames; ++f) {
    for (uint64_t c = 0; c < components; ++c) {
      values.push_back(scale * std::sin(0.07f * f + 0.9f * c) * std::cos(0.3f * c));
    }
  }
  return values;
}

double max_error(const std::vector<float>& a, const std::vector<float>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::fabs(double(a[i]) - double(b[i])));
  return worst;
}

uint32_t bits_of(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

float float_of(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

std::string float_text(float f) {
  std::string out;
  append_json_float(out, f);
  return out;
}

Result<RawSegment> parse(const std::string& text) { return parse_dump_json(text); }

const char kHead[] = "{\"version\":\"0.3.0\",\"startFrame\":10,\"endFrame\":11,\"fps\":30,\"rigs\":[";

std::string one_rig(const std::string& body) { return std::string(kHead) + body + "]}"; }

void require_error(const std::string& text, ErrorCode code, const std::string& path) {
  Result<RawSegment> result = parse(text);
  INFO(text << "\n-> " << result.error().to_string());
  REQUIRE_FALSE(result.ok());
  CHECK(result.error().code == code);
  CHECK(result.error().path == path);
}

}  // namespace

TEST_CASE("compress_field writes a full-header stream in the layout asked for", "[encoder]") {
  const std::vector<float> values = smooth(80, 30);  // boneRot of 20 joints, 30 frames
  ZfpSettings settings;
  settings.tolerance = 1e-3;
  struct Case { Layout layout; uint32_t dims; size_t nx, ny, nz; };
  for (const Case& c : {Case{Layout::flat_1d, 1, 2400, 0, 0}, Case{Layout::frames_2d, 2, 80, 30, 0},
                        Case{Layout::joints_3d, 3, 4, 20, 30}}) {
    settings.layout = c.layout;
    for (bool wide : {false, true}) {
      settings.float64 = wide;
      const ReadBack back = libzfp_read(compress_field(values.data(), values.size(), 80, 30, settings, 4));
      INFO("dims " << c.dims << " float64 " << wide);
      CHECK(back.type == (wide ? zfp_type_double : zfp_type_float));
      CHECK(back.dims == c.dims);
      CHECK(back.size[0] == c.nx);
      CHECK(back.size[1] == c.ny);
      CHECK(back.size[2] == c.nz);
      CHECK(back.mode == zfp_mode_fixed_accuracy);
      REQUIRE(back.values.size() == values.size());
      CHECK(max_error(values, back.values) <= 1e-3);
    }
  }
}

TEST_CASE("compress_field modes: reversible is exact, rate and precision are set", "[encoder]") {
  std::vector<float> values = smooth(12, 9, 50);
  values[3] = -0.0f;
  values[5] = std::numeric_limits<float>::denorm_min();
  ZfpSettings settings;
  settings.mode = ZfpMode::reversible;
  ReadBack back = libzfp_read(compress_field(values.data(), values.size(), 12, 9, settings, 3));
  CHECK(back.mode == zfp_mode_reversible);
  REQUIRE(back.values.size() == values.size());
  for (size_t i = 0; i < values.size(); ++i) CHECK(bits_of(back.values[i]) == bits_of(values[i]));

  settings.mode = ZfpMode::rate;
  settings.rate = 12;
  settings.layout = Layout::frames_2d;
  back = libzfp_read(compress_field(values.data(), values.size(), 12, 9, settings));
  CHECK(back.mode == zfp_mode_fixed_rate);
  CHECK(back.dims == 2);
  CHECK(back.rate == 12);

  settings.mode = ZfpMode::precision;
  settings.precision = 14;
  back = libzfp_read(compress_field(values.data(), values.size(), 12, 9, settings));
  CHECK(back.mode == zfp_mode_fixed_precision);
}

TEST_CASE("automatic layout keeps the smallest stream of the layouts that apply", "[encoder]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> noise(-1, 1);
  // Smooth along frames, noisy across joints: a case where the layouts differ in size.
  std::vector<float> values = smooth(16, 64);
  for (size_t i = 0; i < values.size(); i += 5) values[i] += 0.01f * noise(rng);
  ZfpSettings settings;
  size_t smallest = SIZE_MAX;
  for (Layout layout : {Layout::flat_1d, Layout::frames_2d, Layout::joints_3d}) {
    settings.layout = layout;
    smallest = std::min(smallest, compress_field(values.data(), values.size(), 16, 64, settings, 4).size());
  }
  settings.layout = Layout::automatic;
  CHECK(compress_field(values.data(), values.size(), 16, 64, settings, 4).size() == smallest);
}

TEST_CASE("layouts that do not apply fall back to fewer dimensions", "[encoder]") {
  const std::vector<float> values = smooth(8, 5);
  ZfpSettings settings;
  settings.layout = Layout::joints_3d;
  CHECK(libzfp_read(compress_field(values.data(), 40, 8, 5, settings, 0)).dims == 2);  // no joint width
  CHECK(libzfp_read(compress_field(values.data(), 40, 4, 10, settings, 4)).dims == 2);  // one joint
  CHECK(libzfp_read(compress_field(values.data(), 8, 8, 1, settings, 4)).dims == 1);    // one frame
  CHECK(libzfp_read(compress_field(values.data(), 39, 8, 5, settings, 4)).dims == 1);   // count mismatch
  CHECK(compress_field(values.data(), 0, 0, 5, settings).empty());
}

TEST_CASE("encode_segment writes the seed's JSON shape and decode_segment reads it back", "[encoder]") {
  RawSegment raw;
  raw.startFrame = 120;
  raw.endFrame = 149;
  RawRig player{"player1", "athelete", "johnny-boy", false, 0, 0, 20, 4, 20, {}, {}, {}, {}};
  player.loc = smooth(3, 30, 4);
  player.boneRot = smooth(80, 30);
  player.boneOff = smooth(12, 30, 0.2f);
  player.boneLen = smooth(20, 1, 0.5f);
  RawRig late{"player2", "athelete", "late \"one\"", true, 121, 146, 20, 0, 0, {}, {}, {}, {}};
  late.loc = smooth(3, 26);
  late.boneRot = smooth(80, 26);
  RawRig ball{"ball", "ball", "ball", false, 0, 0, 1, 0, 0, {}, {}, {}, {}};
  ball.loc = smooth(3, 30, 9);
  ball.boneRot = smooth(4, 30);
  raw.rigs = {player, late, ball};
  ZfpSettings settings;
  const std::string json = encode_segment(raw, settings);

  simdjson::dom::parser parser;
  simdjson::dom::element doc;
  REQUIRE(parser.parse(json).get(doc) == simdjson::SUCCESS);
  CHECK(std::string_view(doc["version"]) == "0.3.0");
  CHECK(int64_t(doc["header"]["startFrame"]) == 120);
  CHECK(int64_t(doc["header"]["endFrame"]) == 149);
  CHECK(double(doc["header"]["fps"]) == 30);
  simdjson::dom::array rigs = doc["rigs"];
  REQUIRE(rigs.size() == 3);
  CHECK(rigs.at(0)["startFrame"].error() == simdjson::NO_SUCH_FIELD);
  CHECK(int64_t(rigs.at(1)["startFrame"]) == 121);
  CHECK(int64_t(rigs.at(1)["endFrame"]) == 146);
  CHECK(rigs.at(1)["boneOff"].error() == simdjson::NO_SUCH_FIELD);
  CHECK(rigs.at(2)["numOff"].error() == simdjson::NO_SUCH_FIELD);
  CHECK(int64_t(rigs.at(0)["numLen"]) == 20);
  CHECK(rigs.at(0)["boneLen"].is_string());

  auto decoded = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(json.data()), json.size());
  INFO(decoded.error().to_string());
  REQUIRE(decoded.ok());
  const RawSegment back = to_raw(decoded.value());
  REQUIRE(back.rigs.size() == 3);
  CHECK(back.rigs[1].name == "late \"one\"");
  CHECK(back.rigs[1].has_range);
  CHECK_FALSE(back.rigs[0].has_range);
  CHECK(back.rigs[1].startFrame == 121);
  CHECK(max_error(back.rigs[0].boneRot, player.boneRot) <= 1e-4);
  CHECK(max_error(back.rigs[0].boneLen, player.boneLen) <= 1e-4);
  CHECK(max_error(back.rigs[2].loc, ball.loc) <= 1e-4);
  CHECK(back.rigs[1].boneOff.empty());
}

TEST_CASE("dump floats parse back to the identical float32", "[dump]") {
  const float specials[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.1f, 1.0f / 3, FLT_MIN, -FLT_MIN, FLT_MAX,
                            -FLT_MAX, FLT_TRUE_MIN, -FLT_TRUE_MIN, float_of(0x007fffff),
                            float_of(0x00000002), float_of(0x7f7ffffe), 16777216.0f, 16777215.0f,
                            1e-40f, 3.4e38f, 9.999999e-39f};
  std::vector<float> values(std::begin(specials), std::end(specials));
  std::mt19937 rng(99);
  for (int i = 0; i < 200000; ++i) {
    const float f = float_of(static_cast<uint32_t>(rng()));
    if (std::isfinite(f)) values.push_back(f);
  }
  for (float f : values) {
    const std::string text = float_text(f);
    const float back = std::strtof(text.c_str(), nullptr);
    INFO(text);
    REQUIRE(bits_of(back) == bits_of(f));
  }
  CHECK(float_text(-0.0f) == "-0");
  CHECK(float_text(FLT_TRUE_MIN) == "1e-45");
  CHECK(float_text(0.1f) == "0.1");

  // Through the whole dump text: valid JSON, and parse_dump_json reads the identical bits.
  RawSegment raw;
  raw.startFrame = 0;
  raw.endFrame = static_cast<int64_t>(values.size() / 3) - 1;
  RawRig rig;
  rig.id = "floats";
  rig.loc.assign(values.begin(), values.begin() + static_cast<long>(3 * (raw.endFrame + 1)));
  raw.rigs.push_back(rig);
  const std::string text = dump_json(raw);
  simdjson::dom::parser parser;
  simdjson::dom::element doc;
  REQUIRE(parser.parse(text).get(doc) == simdjson::SUCCESS);
  Result<RawSegment> parsed = parse(text);
  REQUIRE(parsed.ok());
  const std::vector<float>& loc = parsed.value().rigs.at(0).loc;
  REQUIRE(loc.size() == rig.loc.size());
  for (size_t i = 0; i < loc.size(); ++i) REQUIRE(bits_of(loc[i]) == bits_of(rig.loc[i]));
}

TEST_CASE("dump prints non-finite floats as strings that parse back", "[dump]") {
  CHECK(float_text(std::numeric_limits<float>::quiet_NaN()) == "\"NaN\"");
  CHECK(float_text(std::numeric_limits<float>::infinity()) == "\"Infinity\"");
  CHECK(float_text(-std::numeric_limits<float>::infinity()) == "\"-Infinity\"");
  Result<RawSegment> parsed =
      parse(one_rig("{\"id\":\"a\",\"loc\":[\"NaN\",\"Infinity\",\"-Infinity\",null,1,2]}"));
  INFO(parsed.error().to_string());
  REQUIRE(parsed.ok());
  const std::vector<float>& loc = parsed.value().rigs[0].loc;
  CHECK(std::isnan(loc[0]));
  CHECK(loc[1] == std::numeric_limits<float>::infinity());
  CHECK(loc[2] == -std::numeric_limits<float>::infinity());
  CHECK(std::isnan(loc[3]));
}

TEST_CASE("dump escapes strings as JSON requires", "[dump]") {
  std::string out;
  append_json_string(out, std::string("a\"b\\c\n\t\x01\x1f/\x7f\xc3\xa9", 13));
  CHECK(out == std::string("\"a\\\"b\\\\c\\n\\t\\u0001\\u001f/\x7f\xc3\xa9\""));
  RawSegment raw;
  RawRig rig;
  rig.id = std::string("id \"quoted\" \\ \b\f\r\x02 \xe2\x82\xac", 22);
  rig.type = "t";
  rig.loc = {1, 2, 3};
  raw.rigs.push_back(rig);
  Result<RawSegment> parsed = parse(dump_json(raw));
  REQUIRE(parsed.ok());
  CHECK(parsed.value().rigs[0].id == rig.id);
}

TEST_CASE("dump lists every key of the fixed format, absent arrays as []", "[dump]") {
  RawSegment raw;
  raw.version = "0.3.1";
  raw.startFrame = 5;
  raw.endFrame = 5;
  raw.fps = 29.97;
  RawRig rig;
  rig.id = "b";
  rig.type = "ball";
  rig.name = "n";
  rig.numRot = 1;
  rig.loc = {1.5f, -2, 0};
  rig.boneRot = {0, 0, 0, 1};
  raw.rigs.push_back(rig);
  CHECK(dump_json(raw) ==
        "{\"version\":\"0.3.1\",\"startFrame\":5,\"endFrame\":5,\"fps\":29.97,\"rigs\":[\n"
        "{\"id\":\"b\",\"type\":\"ball\",\"name\":\"n\",\"startFrame\":5,\"endFrame\":5,"
        "\"numRot\":1,\"numOff\":0,\"numLen\":0,\"loc\":[1.5,-2,0],\"boneRot\":[0,0,0,1],"
        "\"boneOff\":[],\"boneLen\":[]}\n]}\n");
}

TEST_CASE("parse_dump_json accepts keys in any order and fills defaults", "[dump]") {
  Result<RawSegment> parsed = parse(
      "{\"rigs\":[{\"loc\":[1,2,3],\"extra\":{\"x\":[1,{}]},\"id\":\"r\",\"endFrame\":7}],"
      "\"fps\":24,\"endFrame\":8,\"version\":\"0.3.0\",\"startFrame\":7,\"other\":null}");
  INFO(parsed.error().to_string());
  REQUIRE(parsed.ok());
  const RawSegment& s = parsed.value();
  CHECK(s.startFrame == 7);
  CHECK(s.fps == 24);
  REQUIRE(s.rigs.size() == 1);
  CHECK(s.rigs[0].startFrame == 7);
  CHECK(s.rigs[0].endFrame == 7);
  CHECK(s.rigs[0].has_range);
  CHECK(s.rigs[0].numRot == 0);
  CHECK(s.rigs[0].type.empty());
}

TEST_CASE("parse_dump_json rejects bad input with exact codes and paths", "[dump][errors]") {
  const std::string loc6 = "\"loc\":[1,2,3,4,5,6]";
  require_error("{\"version\":", ErrorCode::json_syntax, "");
  require_error("[]", ErrorCode::wrong_type, "");
  require_error(one_rig("{\"id\":\"a\"," + loc6 + "}") + " x", ErrorCode::json_syntax, "");
  require_error("{\"startFrame\":0,\"endFrame\":0,\"fps\":30,\"rigs\":[]}", ErrorCode::missing_key, "version");
  require_error("{\"version\":\"0.3.0\",\"startFrame\":0,\"endFrame\":0,\"rigs\":[]}", ErrorCode::missing_key, "fps");
  require_error("{\"version\":3,\"startFrame\":0,\"endFrame\":0,\"fps\":30,\"rigs\":[]}", ErrorCode::wrong_type, "version");
  require_error("{\"version\":\"0.3.0\",\"startFrame\":1.5,\"endFrame\":2,\"fps\":30,\"rigs\":[]}", ErrorCode::bad_value, "startFrame");
  require_error("{\"version\":\"0.3.0\",\"startFrame\":3,\"endFrame\":2,\"fps\":30,\"rigs\":[]}", ErrorCode::bad_frame_range, "endFrame");
  require_error("{\"version\":\"0.3.0\",\"startFrame\":0,\"endFrame\":0,\"fps\":30,\"rigs\":{}}", ErrorCode::wrong_type, "rigs");
  require_error(one_rig(loc6), ErrorCode::wrong_type, "rigs[0]");
  require_error(one_rig("{" + loc6 + "}"), ErrorCode::missing_key, "rigs[0].id");
  require_error(one_rig("{\"id\":\"a\",\"loc\":[1,2,3]}"), ErrorCode::count_mismatch, "rigs[0].loc");
  require_error(one_rig("{\"id\":\"a\"," + loc6 + ",\"numRot\":1}"), ErrorCode::count_mismatch, "rigs[0].boneRot");
  require_error(one_rig("{\"id\":\"a\"," + loc6 + ",\"numLen\":2,\"boneLen\":[1]}"), ErrorCode::count_mismatch, "rigs[0].boneLen");
  require_error(one_rig("{\"id\":\"a\"," + loc6 + ",\"numRot\":-1}"), ErrorCode::bad_value, "rigs[0].numRot");
  require_error(one_rig("{\"id\":\"a\"," + loc6 + ",\"numOff\":4294967296}"), ErrorCode::bad_value, "rigs[0].numOff");
  require_error(one_rig("{\"id\":\"a\"," + loc6 + ",\"numOff\":\"2\"}"), ErrorCode::wrong_type, "rigs[0].numOff");
  require_error(one_rig("{\"id\":\"a\",\"loc\":[1,true,3,4,5,6]}"), ErrorCode::wrong_type, "rigs[0].loc[1]");
  require_error(one_rig("{\"id\":\"a\",\"loc\":[1,2,\"x\",4,5,6]}"), ErrorCode::bad_value, "rigs[0].loc[2]");
  require_error(one_rig("{\"id\":\"a\",\"loc\":[1,2,3,4,5,1e39]}"), ErrorCode::bad_value, "rigs[0].loc[5]");
  require_error(one_rig("{\"id\":\"a\",\"loc\":\"AAAA\"}"), ErrorCode::wrong_type, "rigs[0].loc");
  require_error(one_rig("{\"id\":\"a\",\"startFrame\":9," + loc6 + "}"), ErrorCode::bad_frame_range, "rigs[0]");
  require_error(one_rig("{\"id\":\"a\"," + loc6 + "},{\"id\":\"b\",\"endFrame\":12," + loc6 + "}"),
                ErrorCode::bad_frame_range, "rigs[1]");
  Result<RawSegment> limited = parse_dump_json(one_rig("{\"id\":\"a\"," + loc6 + "}"), 5);
  REQUIRE_FALSE(limited.ok());
  CHECK(limited.error().code == ErrorCode::limit_exceeded);
  CHECK(limited.error().path == "rigs[0].loc[5]");
}

TEST_CASE("to_raw and dump_json of a decoded segment agree", "[dump]") {
  RawSegment raw;
  raw.startFrame = 0;
  raw.endFrame = 3;
  RawRig rig{"r", "humanoid", "n", true, 1, 2, 2, 1, 3, {}, {}, {}, {}};
  rig.loc = smooth(3, 2);
  rig.boneRot = smooth(8, 2);
  rig.boneOff = smooth(3, 2);
  rig.boneLen = {0.5f, 0.25f, 0.125f};
  raw.rigs.push_back(rig);
  ZfpSettings settings;
  settings.mode = ZfpMode::reversible;
  const std::string json = encode_segment(raw, settings);
  auto decoded = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(json.data()), json.size());
  INFO(decoded.error().to_string());
  REQUIRE(decoded.ok());
  CHECK(dump_json(decoded.value()) == dump_json(to_raw(decoded.value())));
  CHECK(dump_json(decoded.value()) == dump_json(raw));
}

TEST_CASE("parse_dump_json survives random corruption of a valid dump", "[dump][errors]") {
  RawSegment raw;
  raw.startFrame = 3;
  raw.endFrame = 6;
  RawRig rig{"r", "humanoid", "n", false, 0, 0, 2, 1, 2, {}, {}, {}, {}};
  rig.loc = smooth(3, 4);
  rig.boneRot = smooth(8, 4);
  rig.boneOff = smooth(3, 4);
  rig.boneLen = {0.5f, 0.25f};
  raw.rigs = {rig, rig};
  const std::string valid = dump_json(raw);
  const char alphabet[] = "{}[],:\"\\-+.0123456789eE nulltrufalsNaIy\x01\xff";
  std::mt19937 rng(5);
  int accepted = 0;
  const int kRounds = 3000;
  for (int i = 0; i < kRounds; ++i) {
    std::string text = valid;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0: text[at] = alphabet[rng() % (sizeof alphabet - 1)]; break;
        case 1: text.erase(at, 1 + rng() % 8); break;
        default: text.insert(at, 1, alphabet[rng() % (sizeof alphabet - 1)]);
      }
      if (text.empty()) text = "{";
    }
    Result<RawSegment> result = parse(text);
    if (result.ok()) {
      ++accepted;
      // Whatever was accepted obeys the count rules.
      for (const RawRig& r : result.value().rigs) {
        CHECK(r.loc.size() == 3 * static_cast<size_t>(r.endFrame - r.startFrame + 1));
      }
    } else {
      CHECK(result.error().code != ErrorCode::ok);
      CHECK_FALSE(result.error().message.empty());
    }
  }
  CHECK(accepted < kRounds);  // most corruptions must be caught
}
