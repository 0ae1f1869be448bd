// The CLI `dump` text: writing it from a decoded or raw segment, and reading it back for
// `rigstream encode`. Reading uses simdjson On-Demand so that each number's own text is parsed
// straight to float32 (no rounding through double).
#include <simdjson.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <utility>

#include "dump_format.h"
#include "encoder.h"

namespace rigstream {
namespace tools {
namespace {

// What the dump writer needs of one rig, from either a Segment or a RawSegment.
struct RigView {
  const std::string *id, *type, *name;
  int64_t startFrame, endFrame;
  uint32_t numRot, numOff, numLen;
  const float* data[kFieldCount];
  size_t count[kFieldCount];
};

void append_float_array(std::string& out, const float* values, size_t count) {
  out.push_back('[');
  for (size_t i = 0; i < count; ++i) {
    if (i != 0) out.push_back(',');
    append_json_float(out, values[i]);
  }
  out.push_back(']');
}

void append_rig(std::string& out, const RigView& rig) {
  out += "{\"id\":";
  append_json_string(out, *rig.id);
  out += ",\"type\":";
  append_json_string(out, *rig.type);
  out += ",\"name\":";
  append_json_string(out, *rig.name);
  out += ",\"startFrame\":";
  append_json_int(out, rig.startFrame);
  out += ",\"endFrame\":";
  append_json_int(out, rig.endFrame);
  out += ",\"numRot\":";
  append_json_int(out, rig.numRot);
  out += ",\"numOff\":";
  append_json_int(out, rig.numOff);
  out += ",\"numLen\":";
  append_json_int(out, rig.numLen);
  for (int f = 0; f < kFieldCount; ++f) {
    out += ",\"";
    out += field_name(static_cast<Field>(f));
    out += "\":";
    append_float_array(out, rig.data[f], rig.count[f]);
  }
  out += '}';
}

std::string dump_views(const std::string& version, int64_t start, int64_t end, double fps,
                       const std::vector<RigView>& rigs) {
  std::string out = "{\"version\":";
  append_json_string(out, version);
  out += ",\"startFrame\":";
  append_json_int(out, start);
  out += ",\"endFrame\":";
  append_json_int(out, end);
  out += ",\"fps\":";
  append_json_double(out, fps);
  out += ",\"rigs\":[";
  for (size_t i = 0; i < rigs.size(); ++i) {
    out += i == 0 ? "\n" : ",\n";
    append_rig(out, rigs[i]);
  }
  out += "\n]}\n";
  return out;
}

}  // namespace

std::string dump_json(const Segment& segment) {
  std::vector<RigView> views;
  views.reserve(segment.rigs.size());
  for (const Rig& rig : segment.rigs) {
    RigView view{&rig.id, &rig.type, &rig.name, rig.startFrame, rig.endFrame,
                 rig.numRot, rig.numOff, rig.numLen, {}, {}};
    for (int f = 0; f < kFieldCount; ++f) {
      view.data[f] = segment.data(rig.fields[f]);
      view.count[f] = rig.fields[f].count;
    }
    views.push_back(view);
  }
  return dump_views(segment.version, segment.startFrame, segment.endFrame, segment.fps, views);
}

std::string dump_json(const RawSegment& segment) {
  std::vector<RigView> views;
  views.reserve(segment.rigs.size());
  for (const RawRig& rig : segment.rigs) {
    const std::vector<float>* arrays[kFieldCount] = {&rig.loc, &rig.boneRot, &rig.boneOff,
                                                     &rig.boneLen};
    RigView view{&rig.id, &rig.type, &rig.name,
                 rig.has_range ? rig.startFrame : segment.startFrame,
                 rig.has_range ? rig.endFrame : segment.endFrame,
                 rig.numRot, rig.numOff, rig.numLen, {}, {}};
    for (int f = 0; f < kFieldCount; ++f) {
      view.data[f] = arrays[f]->data();
      view.count[f] = arrays[f]->size();
    }
    views.push_back(view);
  }
  return dump_views(segment.version, segment.startFrame, segment.endFrame, segment.fps, views);
}

RawSegment to_raw(const Segment& segment) {
  RawSegment raw;
  raw.version = segment.version;
  raw.startFrame = segment.startFrame;
  raw.endFrame = segment.endFrame;
  raw.fps = segment.fps;
  for (const Rig& rig : segment.rigs) {
    RawRig out;
    out.id = rig.id;
    out.type = rig.type;
    out.name = rig.name;
    out.startFrame = rig.startFrame;
    out.endFrame = rig.endFrame;
    out.has_range = rig.startFrame != segment.startFrame || rig.endFrame != segment.endFrame;
    out.numRot = rig.numRot;
    out.numOff = rig.numOff;
    out.numLen = rig.numLen;
    std::vector<float>* arrays[kFieldCount] = {&out.loc, &out.boneRot, &out.boneOff, &out.boneLen};
    for (int f = 0; f < kFieldCount; ++f) {
      const float* first = segment.data(rig.fields[f]);
      arrays[f]->assign(first, first + rig.fields[f].count);
    }
    raw.rigs.push_back(std::move(out));
  }
  return raw;
}

// ---------------------------------------------------------------------------------------------
// Reading the dump format.

namespace {

namespace od = simdjson::ondemand;

std::string index_path(const std::string& path, uint64_t index) {
  return path + "[" + std::to_string(index) + "]";
}
std::string key_path(const std::string& path, std::string_view key) {
  std::string out = path;
  if (!out.empty()) out += '.';
  out.append(key.data(), key.size());
  return out;
}

Error syntax_error(const std::string& path, simdjson::error_code code) {
  return make_error(ErrorCode::json_syntax, path,
                    std::string("malformed JSON (") + simdjson::error_message(code) + ")");
}

// simdjson reports a value of another JSON type as INCORRECT_TYPE; everything else is syntax.
Error access_error(const std::string& path, simdjson::error_code code, const char* expected) {
  if (code == simdjson::INCORRECT_TYPE) {
    return make_error(ErrorCode::wrong_type, path, std::string("expected ") + expected);
  }
  return syntax_error(path, code);
}

Error read_string(od::value& value, const std::string& path, std::string& out) {
  std::string_view text;
  if (auto code = value.get_string().get(text)) return access_error(path, code, "a string");
  out.assign(text.data(), text.size());
  return {};
}

Error read_int64(od::value& value, const std::string& path, int64_t& out) {
  od::json_type type;
  if (auto code = value.type().get(type)) return syntax_error(path, code);
  if (type != od::json_type::number) return make_error(ErrorCode::wrong_type, path, "expected an integer");
  if (auto code = value.get_int64().get(out)) {
    if (code == simdjson::INCORRECT_TYPE || code == simdjson::NUMBER_OUT_OF_RANGE) {
      return make_error(ErrorCode::bad_value, path, "expected an integer in the int64 range");
    }
    return syntax_error(path, code);
  }
  return {};
}

Error read_count(od::value& value, const std::string& path, uint32_t& out) {
  int64_t number = 0;
  if (Error error = read_int64(value, path, number); error.code != ErrorCode::ok) return error;
  if (number < 0 || number > std::numeric_limits<uint32_t>::max()) {
    return make_error(ErrorCode::bad_value, path, "count must be between 0 and 4294967295");
  }
  out = static_cast<uint32_t>(number);
  return {};
}

std::string_view trim_trailing_space(std::string_view text) {
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\n' ||
                           text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

// A JSON number straight from its text to the nearest float32.
Error read_float_number(od::value& value, const std::string& path, float& out) {
  const std::string_view token = trim_trailing_space(value.raw_json_token());
  double checked = 0;  // validates the JSON number grammar, which from_chars is laxer about
  if (auto code = value.get_double().get(checked)) {
    if (code == simdjson::NUMBER_ERROR || code == simdjson::NUMBER_OUT_OF_RANGE) {
      return make_error(ErrorCode::bad_value, path, "number does not fit a float32");
    }
    return syntax_error(path, code);
  }
  const auto result = std::from_chars(token.data(), token.data() + token.size(), out);
  if (result.ec == std::errc::result_out_of_range && std::fabs(checked) < 1.0) {
    out = static_cast<float>(checked);  // underflow: rounds to zero or a denormal
    return {};
  }
  if (result.ec != std::errc() || result.ptr != token.data() + token.size()) {
    return make_error(ErrorCode::bad_value, path, "number does not fit a float32");
  }
  return {};
}

Error read_float(od::value& value, const std::string& path, float& out) {
  od::json_type type;
  if (auto code = value.type().get(type)) return syntax_error(path, code);
  switch (type) {
    case od::json_type::number: return read_float_number(value, path, out);
    case od::json_type::null: {
      bool is_null = false;
      if (auto code = value.is_null().get(is_null)) return syntax_error(path, code);
      if (!is_null) return syntax_error(path, simdjson::N_ATOM_ERROR);
      out = std::numeric_limits<float>::quiet_NaN();
      return {};
    }
    case od::json_type::string: {
      std::string_view text;
      if (auto code = value.get_string().get(text)) return syntax_error(path, code);
      if (text == "NaN") {
        out = std::numeric_limits<float>::quiet_NaN();
      } else if (text == "Infinity") {
        out = std::numeric_limits<float>::infinity();
      } else if (text == "-Infinity") {
        out = -std::numeric_limits<float>::infinity();
      } else {
        return make_error(ErrorCode::bad_value, path,
                          "a string value must be \"NaN\", \"Infinity\" or \"-Infinity\"");
      }
      return {};
    }
    default: return make_error(ErrorCode::wrong_type, path, "expected a number");
  }
}

struct FloatBudget {
  uint64_t remaining;
};

Error read_float_array(od::value& value, const std::string& path, FloatBudget& budget,
                       std::vector<float>& out) {
  od::array array;
  if (auto code = value.get_array().get(array)) return access_error(path, code, "an array");
  out.clear();
  for (auto item_result : array) {
    od::value item;
    const std::string item_path = index_path(path, out.size());
    if (auto code = item_result.get(item)) return syntax_error(item_path, code);
    if (budget.remaining == 0) {
      return make_error(ErrorCode::limit_exceeded, item_path, "too many values in the segment");
    }
    --budget.remaining;
    float number = 0;
    if (Error error = read_float(item, item_path, number); error.code != ErrorCode::ok) return error;
    out.push_back(number);
  }
  return {};
}

struct RigKeys {
  bool id = false, start = false, end = false;
};

Error read_rig_field(std::string_view key, od::value& value, const std::string& path,
                     FloatBudget& budget, RawRig& rig, RigKeys& seen) {
  const std::string child = key_path(path, key);
  if (key == "id") { seen.id = true; return read_string(value, child, rig.id); }
  if (key == "type") return read_string(value, child, rig.type);
  if (key == "name") return read_string(value, child, rig.name);
  if (key == "startFrame") { seen.start = true; return read_int64(value, child, rig.startFrame); }
  if (key == "endFrame") { seen.end = true; return read_int64(value, child, rig.endFrame); }
  if (key == "numRot") return read_count(value, child, rig.numRot);
  if (key == "numOff") return read_count(value, child, rig.numOff);
  if (key == "numLen") return read_count(value, child, rig.numLen);
  if (key == "loc") return read_float_array(value, child, budget, rig.loc);
  if (key == "boneRot") return read_float_array(value, child, budget, rig.boneRot);
  if (key == "boneOff") return read_float_array(value, child, budget, rig.boneOff);
  if (key == "boneLen") return read_float_array(value, child, budget, rig.boneLen);
  return {};  // unknown keys are ignored
}

// The dump holds each field as a plain array: its length must be expected_value_count()'s, and an
// optional field may be empty instead.
Error check_array(const std::string& path, Field field, size_t actual, const RawRig& rig,
                  uint64_t frames, bool may_be_empty) {
  uint64_t expected = 0;
  const bool fits =
      expected_value_count(field, frames, rig.numRot, rig.numOff, rig.numLen, expected);
  if (may_be_empty && actual == 0) return {};
  if (fits && actual == expected) return {};
  return make_error(ErrorCode::count_mismatch, key_path(path, field_name(field)),
                    "has " + std::to_string(actual) + " values, expected " +
                        (fits ? std::to_string(expected) : std::string("an impossible count")));
}

Error check_rig(const RawSegment& segment, RawRig& rig, const RigKeys& seen,
                const std::string& path) {
  if (!seen.id) return make_error(ErrorCode::missing_key, key_path(path, "id"), "is required");
  if (!seen.start) rig.startFrame = segment.startFrame;
  if (!seen.end) rig.endFrame = segment.endFrame;
  if (rig.endFrame < rig.startFrame || rig.startFrame < segment.startFrame ||
      rig.endFrame > segment.endFrame) {
    return make_error(ErrorCode::bad_frame_range, path,
                      "frames " + std::to_string(rig.startFrame) + ".." +
                          std::to_string(rig.endFrame) + " do not lie inside the header's " +
                          std::to_string(segment.startFrame) + ".." +
                          std::to_string(segment.endFrame));
  }
  rig.has_range = rig.startFrame != segment.startFrame || rig.endFrame != segment.endFrame;
  // Inside the header's range, which check_header already bounded, so no overflow here.
  const uint64_t frames = static_cast<uint64_t>(rig.endFrame) - static_cast<uint64_t>(rig.startFrame) + 1;
  Error error = check_array(path, Field::loc, rig.loc.size(), rig, frames, false);
  if (error.code == ErrorCode::ok)
    error = check_array(path, Field::boneRot, rig.boneRot.size(), rig, frames, false);
  if (error.code == ErrorCode::ok)
    error = check_array(path, Field::boneOff, rig.boneOff.size(), rig, frames, true);
  if (error.code == ErrorCode::ok)
    error = check_array(path, Field::boneLen, rig.boneLen.size(), rig, frames, true);
  return error;
}

Error read_rig(od::value& value, const RawSegment& segment, const std::string& path,
               FloatBudget& budget, RawRig& rig) {
  od::object object;
  if (auto code = value.get_object().get(object)) return access_error(path, code, "an object");
  RigKeys seen;
  for (auto field_result : object) {
    od::field field;
    std::string_view key;
    if (auto code = std::move(field_result).get(field)) return syntax_error(path, code);
    if (auto code = field.unescaped_key().get(key)) return syntax_error(path, code);
    Error error = read_rig_field(key, field.value(), path, budget, rig, seen);
    if (error.code != ErrorCode::ok) return error;
  }
  return check_rig(segment, rig, seen, path);
}

// Rigs are read in a second pass, after the header keys whatever their order in the text, because
// their ranges are checked against the header's.
struct TopKeys {
  bool version = false, start = false, end = false, fps = false, rigs = false;
};

Error read_fps(od::value& value, double& fps) {
  od::json_type type;
  if (auto code = value.type().get(type)) return syntax_error("fps", code);
  if (type != od::json_type::number) return make_error(ErrorCode::wrong_type, "fps", "expected a number");
  if (auto code = value.get_double().get(fps)) return syntax_error("fps", code);
  if (!std::isfinite(fps)) return make_error(ErrorCode::bad_value, "fps", "must be finite");
  return {};
}

Error check_header(const RawSegment& segment, const TopKeys& seen, uint64_t max_values) {
  const char* missing = !seen.version ? "version" : !seen.start ? "startFrame"
                      : !seen.end ? "endFrame" : !seen.fps ? "fps" : !seen.rigs ? "rigs" : nullptr;
  if (missing != nullptr) {
    return make_error(ErrorCode::missing_key, missing,
                      "is required (the input is the `rigstream dump` format: top-level version, "
                      "startFrame, endFrame, fps, rigs)");
  }
  if (segment.endFrame < segment.startFrame) {
    return make_error(ErrorCode::bad_frame_range, "endFrame", "is before startFrame");
  }
  const uint64_t span = static_cast<uint64_t>(segment.endFrame) - static_cast<uint64_t>(segment.startFrame);
  if (span >= max_values) {
    return make_error(ErrorCode::limit_exceeded, "endFrame", "too many frames");
  }
  return {};
}

Error read_rigs(od::value& value, RawSegment& segment, uint64_t max_values) {
  od::array array;
  if (auto code = value.get_array().get(array)) return access_error("rigs", code, "an array");
  segment.rigs.clear();
  FloatBudget budget{max_values};
  for (auto item_result : array) {
    const std::string path = index_path("rigs", segment.rigs.size());
    od::value item;
    if (auto code = item_result.get(item)) return syntax_error(path, code);
    RawRig rig;
    if (Error error = read_rig(item, segment, path, budget, rig); error.code != ErrorCode::ok) return error;
    segment.rigs.push_back(std::move(rig));
  }
  return {};
}

Error read_top_field(std::string_view key, od::value& value, RawSegment& segment, TopKeys& seen) {
  const std::string path(key);
  if (key == "version") { seen.version = true; return read_string(value, path, segment.version); }
  if (key == "startFrame") { seen.start = true; return read_int64(value, path, segment.startFrame); }
  if (key == "endFrame") { seen.end = true; return read_int64(value, path, segment.endFrame); }
  if (key == "fps") { seen.fps = true; return read_fps(value, segment.fps); }
  if (key == "rigs") seen.rigs = true;  // read in the second pass, once the header is known
  return {};
}

// Visits every top-level field of the document (from its start) with `visit(key, value)`.
template <class Visit>
Error for_each_top_field(od::document& doc, Visit&& visit) {
  od::object object;
  if (auto code = doc.get_object().get(object)) return access_error("", code, "a JSON object");
  for (auto field_result : object) {
    od::field field;
    std::string_view key;
    if (auto code = std::move(field_result).get(field)) return syntax_error("", code);
    if (auto code = field.unescaped_key().get(key)) return syntax_error("", code);
    Error error = visit(key, field.value());
    if (error.code != ErrorCode::ok) return error;
  }
  return {};
}

}  // namespace

namespace {

Result<RawSegment> parse_dump_text(const std::string& text, uint64_t max_values) {
  od::parser parser;
  simdjson::padded_string padded(text);
  od::document doc;
  if (auto code = parser.iterate(padded).get(doc)) return syntax_error("", code);
  RawSegment segment;
  TopKeys seen;
  Error error = for_each_top_field(doc, [&](std::string_view key, od::value value) {
    return read_top_field(key, value, segment, seen);
  });
  if (error.code != ErrorCode::ok) return error;
  // current_location() is out of bounds exactly when nothing follows the object.
  if (doc.current_location().error() != simdjson::OUT_OF_BOUNDS) {
    return make_error(ErrorCode::json_syntax, "", "text after the JSON object");
  }
  if (error = check_header(segment, seen, max_values); error.code != ErrorCode::ok) return error;
  doc.rewind();
  error = for_each_top_field(doc, [&](std::string_view key, od::value value) {
    return key == "rigs" ? read_rigs(value, segment, max_values) : Error{};
  });
  if (error.code != ErrorCode::ok) return error;
  return segment;
}

}  // namespace

Result<RawSegment> parse_dump_json(const std::string& text, uint64_t max_values) {
  // Every simdjson call above checks its error code; this only guards against a conversion that
  // would throw on some input nobody thought of, so that hostile text still gives an Error.
  try {
    return parse_dump_text(text, max_values);
  } catch (const simdjson::simdjson_error& error) {
    return make_error(ErrorCode::json_syntax, "", std::string("malformed JSON (") + error.what() + ")");
  }
}

}  // namespace tools
}  // namespace rigstream
