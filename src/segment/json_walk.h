// src/segment/json_walk.h — strict JSON helpers over simdjson On-Demand (internal to the segment
// decoder).
//
// On-Demand parses lazily: values nobody asks for are skipped, not checked. These helpers close
// that gap: validate_value() walks a value completely (every key unescaped, every string decoded,
// every number and literal checked against the JSON grammar) with a depth limit, so a decoder
// that reads its known keys with the typed getters and passes every other value through
// validate_value() rejects exactly the malformed documents.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "rigstream/error.h"
#include "segment/payload_cut.h"
#include "simdjson.h"

namespace rigstream {
namespace json {

namespace od = simdjson::ondemand;

// A JSON path kept as a chain of stack frames and rendered only when an error needs it:
// "rigs[2].boneRot". A node is either an object key or an array index.
struct Path {
  const Path* parent = nullptr;
  std::string_view key;   // used when index < 0
  int64_t index = -1;

  Path child(std::string_view k) const { return Path{this, k, -1}; }
  Path item(int64_t i) const { return Path{this, {}, i}; }
  std::string str() const;
};

// The root of every path (renders as "").
inline Path root_path() { return Path{}; }

Error syntax_error(const Path& path, simdjson::error_code code);
Error syntax_error(const Path& path, const char* what);

// Objects and arrays a segment itself nests: root, "rigs", a rig, its "zfp" object.
constexpr uint32_t kSegmentDepth = 4;

// The nesting limit in force: Limits::max_json_depth, raised to kSegmentDepth so that every
// well-formed segment passes whatever the caller configured.
uint32_t effective_max_depth(uint32_t max_depth) noexcept;

// Walks `value` (at nesting `depth`, the root object being 1) to its end, checking everything.
// Errors: json_syntax, limit_exceeded for an object or array deeper than the effective limit.
Error validate_value(od::value& value, const Path& path, uint32_t depth, uint32_t max_depth);

// Validates a whole document (`input` is the text it was iterated from) and checks nothing
// follows the root value.
Error validate_document(od::document& doc, std::string_view input, uint32_t max_depth);

// True when the document has been read to its last token.
bool at_document_end(od::document& doc);

// True when `token` (as raw_json_token gives it, possibly with trailing whitespace) is exactly
// one JSON number.
bool is_json_number(std::string_view token) noexcept;

// Typed getters for known keys. Each consumes the value, and fails with wrong_type for another
// JSON type, json_syntax for a malformed value, bad_value for numbers outside the C++ type.
Error get_string(od::value& value, const Path& path, std::string_view& out);
// get_string() without a copy where none is needed: a string whose contents `cut` took out of
// the text the parser reads (payload_cut.h) is returned as a view of the original input; another
// without escapes as a view into the parsed text; one with escapes is unescaped into the
// parser's string buffer, as get_string() does. The UTF-8 and control characters of what the
// parser reads were checked for the whole document when it was iterated, and cut contents are
// printable ASCII, so all three ways accept and reject the same strings.
Error get_string_in_place(od::value& value, const Path& path, const PayloadCut& cut,
                          std::string_view& out);
// Integers must be written without fraction or exponent ("120", not "120.0" or "1.2e2").
Error get_int64(od::value& value, const Path& path, int64_t& out);
Error get_double(od::value& value, const Path& path, double& out);
Error get_object(od::value& value, const Path& path, od::object& out);
Error get_array(od::value& value, const Path& path, od::array& out);

const char* type_name(od::json_type type) noexcept;

}  // namespace json
}  // namespace rigstream
