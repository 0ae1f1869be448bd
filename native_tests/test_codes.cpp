// The constants that cross the C++/JavaScript boundary (include/rigstream/codes.h) and the
// generated JavaScript module (tools/gen/js_module.h): the C, C++ and JavaScript forms agree, and
// the module's values parse back to the C++ ones exactly.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "js_module.h"
#include "rigstream/error.h"
#include "rigstream/limits.h"
#include "rigstream/pose.h"
#include "rigstream/rigstream.h"
#include "rigstream/segment.h"

namespace pose = rigstream::pose;
using rigstream::ErrorCode;
using rigstream::Field;

namespace {

std::string module_text() {
  std::ostringstream out;
  rigstream::gen::write_js_module(out);
  return out.str();
}

std::string declarations_text() {
  std::ostringstream out;
  rigstream::gen::write_js_declarations(out);
  return out.str();
}

// The JavaScript text after `export const NAME = ` up to its closing ";\n".
std::string value_of(const std::string& module, const std::string& name) {
  const std::string start = "export const " + name + " = ";
  const size_t at = module.find(start);
  REQUIRE(at != std::string::npos);
  const size_t from = at + start.size();
  const size_t end = module.find(";\n", from);
  REQUIRE(end != std::string::npos);
  return module.substr(from, end - from);
}

std::vector<std::string> strings_in(const std::string& text) {
  static const std::regex quoted("'([^']*)'");
  std::vector<std::string> out;
  for (std::sregex_iterator it(text.begin(), text.end(), quoted), end; it != end; ++it)
    out.push_back((*it)[1]);
  return out;
}

// Every number of a value's text, parsed the way JavaScript then Math.fround would (to float).
std::vector<float> floats_in(const std::string& text) {
  static const std::regex number("-?[0-9][0-9.]*(e[-+][0-9]+)?");
  std::vector<float> out;
  for (std::sregex_iterator it(text.begin(), text.end(), number), end; it != end; ++it)
    out.push_back(std::strtof(it->str().c_str(), nullptr));
  return out;
}

}  // namespace

TEST_CASE("C status codes, C++ error codes and their names are one list", "[codes]") {
  CHECK(RS_OK == 0);
  CHECK(RS_ZFP_TRUNCATED == 13);
  CHECK(RS_INVALID_ARGUMENT == 16);
  CHECK(rigstream::kErrorCodeCount == 17);
  CHECK(static_cast<int>(ErrorCode::zfp_truncated) == RS_ZFP_TRUNCATED);
  CHECK(std::string(rigstream::error_code_name(ErrorCode::zfp_truncated)) == "ZFP_TRUNCATED");
  CHECK(std::string(rs_error_code_name(RS_COUNT_MISMATCH)) == "COUNT_MISMATCH");
  CHECK(std::string(rs_error_code_name(rigstream::kErrorCodeCount)) == "UNKNOWN");
  CHECK(std::string(rs_error_code_name(-1)) == "UNKNOWN");
}

TEST_CASE("C indices of limits, fields, strings and counts keep their values", "[codes]") {
  CHECK(RS_LIMIT_MAX_INPUT_BYTES == 0);
  CHECK(RS_LIMIT_MAX_JSON_DEPTH == 6);
  CHECK(rigstream::kLimitCount == 7);
  CHECK(RS_FIELD_BONE_LEN == static_cast<int>(Field::boneLen));
  CHECK(rigstream::kFieldCount == 4);
  CHECK(RS_STRING_NAME == 2);
  CHECK(RS_NUM_LEN == 2);
  const rigstream::Limits limits;
  CHECK(limits.max_input_bytes == 256ull << 20);
  CHECK(limits.max_json_depth == 64u);
  rs_decoder* decoder = rs_decoder_create();
  REQUIRE(decoder);
  CHECK(rs_decoder_get_limit(decoder, RS_LIMIT_MAX_RIGS) == 100000);
  CHECK(rs_decoder_set_limit(decoder, RS_LIMIT_MAX_RIGS, 4294967296.0) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_set_limit(decoder, RS_LIMIT_MAX_RIGS, 4294967295.0) == RS_OK);
  CHECK(rs_decoder_set_limit(decoder, RS_LIMIT_MAX_JSON_DEPTH, 1025) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_set_limit(decoder, RS_LIMIT_MAX_FRAMES, 9007199254740992.0) == RS_OK);
  CHECK(rs_decoder_set_limit(decoder, RS_LIMIT_MAX_FRAMES, 9007199254740994.0) ==
        RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_set_limit(decoder, rigstream::kLimitCount, 1) == RS_INVALID_ARGUMENT);
  CHECK(rs_decoder_get_limit(decoder, rigstream::kLimitCount) == -1);
  rs_decoder_destroy(decoder);
}

TEST_CASE("the value-count rule", "[codes]") {
  uint64_t count = 0;
  REQUIRE(rigstream::expected_value_count(Field::loc, 26, 20, 4, 20, count));
  CHECK(count == 78);
  REQUIRE(rigstream::expected_value_count(Field::boneRot, 26, 20, 4, 20, count));
  CHECK(count == 26 * 20 * 4);
  REQUIRE(rigstream::expected_value_count(Field::boneOff, 26, 20, 4, 20, count));
  CHECK(count == 26 * 4 * 3);
  REQUIRE(rigstream::expected_value_count(Field::boneLen, 26, 20, 4, 20, count));
  CHECK(count == 20);
  REQUIRE(rigstream::expected_value_count(Field::boneOff, UINT64_MAX, 20, 0, 20, count));
  CHECK(count == 0);
  CHECK_FALSE(rigstream::expected_value_count(Field::boneRot, UINT64_MAX / 4, 2, 0, 0, count));
  CHECK_FALSE(rigstream::expected_value_count(Field::loc, UINT64_MAX / 3 + 1, 0, 0, 0, count));
  REQUIRE(rigstream::expected_value_count(Field::loc, UINT64_MAX / 3, 0, 0, 0, count));
  CHECK(count == UINT64_MAX / 3 * 3);
}

TEST_CASE("JS module: banner and codes", "[codes][js]") {
  const std::string js = module_text();
  CHECK(js.rfind("// Generated by tools/gen/js_constants.cpp", 0) == 0);
  CHECK(js.find("do not edit") < js.find('\n'));
  const auto errors = strings_in(value_of(js, "ERROR_CODES"));
  REQUIRE(errors.size() == static_cast<size_t>(rigstream::kErrorCodeCount));
  CHECK(errors[13] == "ZFP_TRUNCATED");
  for (int code = 0; code < rigstream::kErrorCodeCount; ++code)
    CHECK(errors[code] == rs_error_code_name(code));
  CHECK(value_of(js, "LIMITS").find("maxValuesPerField: 4") != std::string::npos);
  CHECK(strings_in(value_of(js, "LIMIT_NAMES")) ==
        std::vector<std::string>{"maxInputBytes", "maxRigs", "maxFrames", "maxJoints",
                                 "maxValuesPerField", "maxTotalValues", "maxJsonDepth"});
  const std::string defaults = value_of(js, "DEFAULT_LIMITS");
  CHECK(defaults.find("maxInputBytes: 268435456") != std::string::npos);
  CHECK(defaults.find("maxJsonDepth: 64") != std::string::npos);
  CHECK(strings_in(value_of(js, "FIELD_NAMES")) ==
        std::vector<std::string>{"loc", "boneRot", "boneOff", "boneLen"});
  CHECK(value_of(js, "RIG_STRINGS") == "Object.freeze({ id: 0, type: 1, name: 2 })");
  CHECK(value_of(js, "RIG_NUMS") == "Object.freeze({ numRot: 0, numOff: 1, numLen: 2 })");
  CHECK(value_of(js, "ERROR_CODE_VALUES").find("ZFP_TRUNCATED: 13") != std::string::npos);
  // Metrics options: the C enum's indices and rigstream::MetricsOptions{}'s defaults.
  CHECK(value_of(js, "METRICS_OPTIONS").find("smoothingSeconds: 0, jogSpeed: 1,") != std::string::npos);
  CHECK(value_of(js, "METRICS_OPTIONS").find("heatmapCell: " + std::to_string(RS_METRICS_HEATMAP_CELL)) != std::string::npos);
  CHECK(value_of(js, "DEFAULT_METRICS_OPTIONS").find("smoothingSeconds: 0.5, jogSpeed: 2, runSpeed: 4,") != std::string::npos);
}

TEST_CASE("JS module: build facts", "[codes][js]") {
  const std::string js = module_text();
  CHECK(value_of(js, "MAX_HEAP_BYTES") == "2147483648");
  CHECK(value_of(js, "ABI_VERSION") == std::to_string(RS_ABI_VERSION));
  const auto exports = strings_in(value_of(js, "WASM_EXPORTS"));
  const std::set<std::string> unique(exports.begin(), exports.end());
  CHECK(unique.size() == exports.size());
  CHECK(exports.size() == 60);
  for (const char* name : {"rs_abi_version", "rs_error_code_name", "rs_decode", "rs_rig_field",
                           "rs_decoder_set_limit", "rs_rig_pose", "rs_metrics_add", "rs_metrics_json",
                           "rs_metrics_set_team", "rs_metrics_set_heatmap_bounds", "rs_metrics_speed_trace"})
    CHECK(unique.count(name) == 1);
}

TEST_CASE("JS module: skeleton tables parse back to the C++ floats", "[codes][js]") {
  const std::string js = module_text();
  CHECK(value_of(js, "HUMANOID_JOINT_COUNT") == "20");
  const auto joints = strings_in(value_of(js, "HUMANOID_JOINTS"));
  REQUIRE(joints.size() == 20);
  for (int j = 0; j < 20; ++j) CHECK(joints[j] == pose::joint_name(j));
  const auto parents = floats_in(value_of(js, "HUMANOID_PARENTS"));
  REQUIRE(parents.size() == 20);
  for (int j = 0; j < 20; ++j) CHECK(parents[j] == pose::kParents[j]);
  const auto lengths = floats_in(value_of(js, "DEFAULT_BONE_LENGTHS"));
  REQUIRE(lengths.size() == 20);
  for (int j = 0; j < 20; ++j) CHECK(lengths[j] == pose::kDefaultBoneLength[j]);  // bit-exact
  const auto rest = floats_in(value_of(js, "HUMANOID_REST_ROTATIONS"));
  REQUIRE(rest.size() == 80);
  for (int j = 0; j < 20; ++j) {
    float q[4];
    pose::rest_rotation(j, q);
    for (int c = 0; c < 4; ++c) CHECK(rest[4 * j + c] == q[c]);
  }
  const auto offsets = floats_in(value_of(js, "DEFAULT_OFFSETS"));
  REQUIRE(offsets.size() == 12);
  for (int i = 0; i < 12; ++i) CHECK(offsets[i] == pose::kDefaultOffset[i / 3][i % 3]);
  CHECK(value_of(js, "OFFSET_JOINTS") == "Object.freeze({ 1: 0, 5: 1, 12: 2, 15: 3 })");
  CHECK(value_of(js, "OFFSET_FRAME_JOINTS") == "Object.freeze([0, 0, 11, 11])");
  CHECK(value_of(js, "OFFSET_BASE_JOINTS") == "Object.freeze([0, 0, 18, 18])");
  CHECK(value_of(js, "BONE_AXIS") == "Object.freeze([0, 1, 0])");
  CHECK(floats_in(value_of(js, "HUMANOID_POSITION_ORDER")).at(12) == 18);
}

TEST_CASE("JS declarations match the module", "[codes][js]") {
  const std::string js = module_text();
  const std::string dts = declarations_text();
  CHECK(dts.rfind("// Generated by tools/gen/js_constants.cpp", 0) == 0);
  CHECK(dts.find("export type ErrorCodeName =") != std::string::npos);
  CHECK(dts.find("| 'ZFP_TRUNCATED'") != std::string::npos);
  CHECK(dts.find("export type LimitName =") != std::string::npos);
  for (const auto& constant : rigstream::gen::js_constants()) {
    CHECK(js.find("export const " + constant.name + " = ") != std::string::npos);
    CHECK(dts.find("export const " + constant.name + ": ") != std::string::npos);
  }
  CHECK(dts.find("export const HUMANOID_JOINT_COUNT: 20;") != std::string::npos);
}
