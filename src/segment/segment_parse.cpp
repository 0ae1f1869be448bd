// The JSON layer of segment decoding: one On-Demand pass over the document (raw_segment.h).
#include <cmath>
#include <cstdio>

#include "segment/json_walk.h"
#include "segment/raw_segment.h"

namespace rigstream {
namespace detail {
namespace {

namespace od = simdjson::ondemand;
using json::Path;

bool failed(const Error& e) { return e.code != ErrorCode::ok; }

// Index of `key` in `known` (a null-terminated list), or -1 for an unknown key.
int key_index(std::string_view key, const char* const* known) {
  for (int i = 0; known[i] != nullptr; ++i)
    if (key == known[i]) return i;
  return -1;
}

// Rejects a second occurrence of a known key: readers disagree on which copy wins, so a document
// relying on either is ambiguous.
Error check_duplicate(int index, uint32_t& seen, const Path& path) {
  const uint32_t bit = 1u << index;
  if (seen & bit)
    return make_error(ErrorCode::bad_value, path.str(), "appears twice in the same object");
  seen |= bit;
  return {};
}

// Reads the next field of an object loop: its unescaped key and its value.
Error next_field(simdjson::simdjson_result<od::field> result, const Path& object_path,
                 std::string_view& key, od::field& field) {
  if (auto code = std::move(result).get(field)) return json::syntax_error(object_path, code);
  if (auto code = field.unescaped_key().get(key)) return json::syntax_error(object_path, code);
  return {};
}

Error parse_count(od::value& value, const Path& path, uint32_t limit, uint32_t& out) {
  int64_t n = 0;
  if (Error e = json::get_int64(value, path, n); failed(e)) return e;
  if (n < 0) return make_error(ErrorCode::bad_value, path.str(), "must not be negative");
  if (static_cast<uint64_t>(n) > limit) {
    char buffer[120];
    std::snprintf(buffer, sizeof buffer, "is %lld, more than the limit of %u",
                  static_cast<long long>(n), limit);
    return make_error(ErrorCode::limit_exceeded, path.str(), buffer);
  }
  out = static_cast<uint32_t>(n);
  return {};
}

Error parse_optional_int(od::value& value, const Path& path, OptionalInt& out) {
  out.present = true;
  return json::get_int64(value, path, out.value);
}

Error parse_zfp_type(od::value& value, const Path& path, zfp::ScalarType& out) {
  std::string_view text;
  if (Error e = json::get_string(value, path, text); failed(e)) return e;
  if (text == "float") {
    out = zfp::ScalarType::float32;
  } else if (text == "double") {
    out = zfp::ScalarType::float64;
  } else {
    return make_error(ErrorCode::bad_value, path.str(), "must be \"float\" or \"double\"");
  }
  return {};
}

Error bad_number(const Path& path, const char* rule) {
  return make_error(ErrorCode::bad_value, path.str(), rule);
}

// The fields of a zfp parameter object, before the mode picks the ones it needs.
struct ZfpFields {
  std::string_view mode;
  bool has_mode = false, has_tolerance = false, has_precision = false, has_rate = false;
  double tolerance = 0, rate = 0;
  int64_t precision = 0;
};

Error zfp_params_for_mode(const ZfpFields& f, const Path& path, zfp::ScalarType type,
                          zfp::Params& out) {
  auto missing = [&](const char* key) {
    return make_error(ErrorCode::missing_key, path.child(key).str(),
                      std::string("is required by mode \"") + std::string(f.mode) + "\"");
  };
  if (f.mode == "accuracy") {
    if (!f.has_tolerance) return missing("tolerance");
    out = zfp::accuracy_params(zfp::minexp_for_tolerance(f.tolerance));
  } else if (f.mode == "precision") {
    if (!f.has_precision) return missing("precision");
    out = zfp::precision_params(static_cast<uint32_t>(f.precision));
  } else if (f.mode == "rate") {
    if (!f.has_rate) return missing("rate");
    out = zfp::rate_params(zfp::maxbits_for_rate(f.rate, 1, type));
  } else if (f.mode == "reversible") {
    out = zfp::reversible_params();
  } else {
    return make_error(ErrorCode::bad_value, path.child("mode").str(),
                      "must be \"accuracy\", \"precision\", \"rate\" or \"reversible\"");
  }
  return {};
}

Error parse_zfp_key(int index, od::value& value, const Path& path, ZfpSpec& spec, ZfpFields& f) {
  switch (index) {
    case 0: return parse_zfp_type(value, path, spec.type);
    case 1: f.has_mode = true; return json::get_string(value, path, f.mode);
    case 2: {
      f.has_tolerance = true;
      if (Error e = json::get_double(value, path, f.tolerance); failed(e)) return e;
      if (!(f.tolerance >= 0) || !std::isfinite(f.tolerance))
        return bad_number(path, "must be a finite number >= 0");
      return {};
    }
    case 3: {
      f.has_precision = true;
      if (Error e = json::get_int64(value, path, f.precision); failed(e)) return e;
      if (f.precision < 1 || f.precision > 64) return bad_number(path, "must be from 1 to 64");
      return {};
    }
    default: {
      f.has_rate = true;
      if (Error e = json::get_double(value, path, f.rate); failed(e)) return e;
      if (!(f.rate > 0) || f.rate > 4096) return bad_number(path, "must be > 0 and <= 4096");
      return {};
    }
  }
}

// Visits every member of `object` once: a known key (listed in `known`) goes to
// on_key(index, key, value, path) and may appear only once; an unknown key's value is validated
// as JSON at nesting `depth` and ignored.
template <class OnKey>
Error for_each_member(od::object& object, const Path& path, const char* const* known,
                      uint32_t depth, uint32_t max_depth, OnKey&& on_key) {
  uint32_t seen = 0;
  for (auto result : object) {
    std::string_view key;
    od::field field;
    if (Error e = next_field(std::move(result), path, key, field); failed(e)) return e;
    const Path child = path.child(key);
    const int index = key_index(key, known);
    Error e = index < 0 ? json::validate_value(field.value(), child, depth, max_depth)
                        : check_duplicate(index, seen, child);
    if (!failed(e) && index >= 0) e = on_key(index, key, field.value(), child);
    if (failed(e)) return e;
  }
  return {};
}

// `"zfp": {"type": "float"|"double", "mode": ..., "tolerance"|"precision"|"rate": ...}`;
// "type" defaults to "float".
Error parse_zfp_spec(od::value& value, const Path& path, uint32_t depth, uint32_t max_depth,
                     ZfpSpec& spec) {
  static const char* const kKeys[] = {"type", "mode", "tolerance", "precision", "rate", nullptr};
  od::object object;
  if (Error e = json::get_object(value, path, object); failed(e)) return e;
  ZfpFields fields;
  Error e = for_each_member(object, path, kKeys, depth + 1, max_depth,
                            [&](int index, std::string_view, od::value& member, const Path& child) {
                              return parse_zfp_key(index, member, child, spec, fields);
                            });
  if (failed(e)) return e;
  if (!fields.has_mode)
    return make_error(ErrorCode::missing_key, path.child("mode").str(), "is required");
  spec.present = true;
  return zfp_params_for_mode(fields, path, spec.type, spec.params);
}

Error parse_field_text(od::value& value, const Path& path, std::string_view key,
                       const json::PayloadCut& cut, RawField& field) {
  field.present = true;
  field.key = key;
  return json::get_string_in_place(value, path, cut, field.text);  // base64 is decoded from the input
}

Error parse_rig_key(int index, std::string_view key, od::value& value, const Path& path,
                    uint32_t depth, const DecodeOptions& options, const json::PayloadCut& cut,
                    RawRig& rig) {
  const uint32_t max_joints = options.limits.max_joints;
  switch (index) {
    case 0: rig.has_id = true; return json::get_string(value, path, rig.id);
    case 1: return json::get_string(value, path, rig.type);
    case 2: return json::get_string(value, path, rig.name);
    case 3: return parse_optional_int(value, path, rig.start_frame);
    case 4: return parse_optional_int(value, path, rig.end_frame);
    case 5: return parse_count(value, path, max_joints, rig.counts[0]);
    case 6: return parse_count(value, path, max_joints, rig.counts[1]);
    case 7: return parse_count(value, path, max_joints, rig.counts[2]);
    case 8: return parse_field_text(value, path, key, cut, rig.fields[0]);
    case 9: case 10: {  // "boneRot" and its alias "rot"
      if (rig.fields[1].present)
        return make_error(ErrorCode::bad_value, path.str(),
                          "\"boneRot\" and \"rot\" are the same field; give only one");
      return parse_field_text(value, path, key, cut, rig.fields[1]);
    }
    case 11: return parse_field_text(value, path, key, cut, rig.fields[2]);
    case 12: return parse_field_text(value, path, key, cut, rig.fields[3]);
    default: return parse_zfp_spec(value, path, depth + 1, options.limits.max_json_depth, rig.zfp);
  }
}

Error parse_rig(od::value& value, const Path& path, uint32_t depth, const DecodeOptions& options,
                const json::PayloadCut& cut, RawRig& rig) {
  static const char* const kKeys[] = {"id",     "type",   "name",   "startFrame", "endFrame",
                                      "numRot", "numOff", "numLen", "loc",        "boneRot",
                                      kBoneRotAlias.data(), "boneOff", "boneLen", "zfp", nullptr};
  od::object object;
  if (Error e = json::get_object(value, path, object); failed(e)) return e;
  Error e = for_each_member(object, path, kKeys, depth + 1, options.limits.max_json_depth,
                            [&](int index, std::string_view key, od::value& member, const Path& child) {
                              return parse_rig_key(index, key, member, child, depth, options, cut, rig);
                            });
  if (failed(e)) return e;
  return {};
}

Error parse_rigs(od::value& value, const Path& path, const DecodeOptions& options,
                 const json::PayloadCut& cut, std::vector<RawRig>& rigs) {
  od::json_type type;
  if (auto code = value.type().get(type)) return json::syntax_error(path, code);
  // The reference producer writes null for a window in which no rig had frames: no rigs.
  if (type == od::json_type::null)
    return json::validate_value(value, path, 2, options.limits.max_json_depth);
  if (type != od::json_type::array)
    return make_error(ErrorCode::wrong_type, path.str(),
                      std::string("must be an array of rigs (or null for none), found ") +
                          json::type_name(type));
  od::array array;
  if (Error e = json::get_array(value, path, array); failed(e)) return e;
  for (auto result : array) {
    const Path item = path.item(static_cast<int64_t>(rigs.size()));
    od::value element;
    if (auto code = std::move(result).get(element)) return json::syntax_error(item, code);
    if (rigs.size() >= options.limits.max_rigs) {
      char buffer[96];
      std::snprintf(buffer, sizeof buffer, "holds more than the limit of %u rigs",
                    options.limits.max_rigs);
      return make_error(ErrorCode::limit_exceeded, path.str(), buffer);
    }
    rigs.emplace_back();
    if (Error e = parse_rig(element, item, 3, options, cut, rigs.back()); failed(e)) return e;
  }
  return {};
}

Error parse_header_key(int index, od::value& value, const Path& path, const DecodeOptions& options,
                       RawSegment& out) {
  switch (index) {
    case 0: return parse_optional_int(value, path, out.start_frame);
    case 1: return parse_optional_int(value, path, out.end_frame);
    case 2: {
      out.has_fps = true;
      if (Error e = json::get_double(value, path, out.fps); failed(e)) return e;
      if (!(out.fps > 0)) return bad_number(path, "must be greater than 0");
      return {};
    }
    default: return parse_zfp_spec(value, path, 3, options.limits.max_json_depth, out.zfp);
  }
}

Error parse_header(od::value& value, const Path& path, const DecodeOptions& options,
                   RawSegment& out) {
  static const char* const kKeys[] = {"startFrame", "endFrame", "fps", "zfp", nullptr};
  od::object object;
  if (Error e = json::get_object(value, path, object); failed(e)) return e;
  return for_each_member(object, path, kKeys, 3, options.limits.max_json_depth,
                         [&](int index, std::string_view, od::value& member, const Path& child) {
                           return parse_header_key(index, member, child, options, out);
                         });
}

Error parse_root_key(int index, od::value& value, const Path& path, const DecodeOptions& options,
                     const json::PayloadCut& cut, RawSegment& out) {
  switch (index) {
    case 0: out.has_version = true; return json::get_string(value, path, out.version);
    case 1: out.has_header = true; return parse_header(value, path, options, out);
    default: out.has_rigs = true; return parse_rigs(value, path, options, cut, out.rigs);
  }
}

}  // namespace

Error parse_raw_segment(od::document& doc, const DecodeOptions& options, const json::PayloadCut& cut,
                        RawSegment& out) {
  static const char* const kKeys[] = {"version", "header", "rigs", nullptr};
  const Path root = json::root_path();
  od::json_type type;
  if (auto code = doc.type().get(type)) return json::syntax_error(root, code);
  if (type != od::json_type::object)
    return make_error(ErrorCode::wrong_type, "",
                      std::string("a segment must be a JSON object, found ") + json::type_name(type));
  od::object object;
  if (auto code = doc.get_object().get(object)) return json::syntax_error(root, code);
  Error e = for_each_member(object, root, kKeys, 2, options.limits.max_json_depth,
                            [&](int index, std::string_view, od::value& member, const Path& child) {
                              return parse_root_key(index, member, child, options, cut, out);
                            });
  if (failed(e)) return e;
  if (!json::at_document_end(doc)) return json::syntax_error(root, "content follows the root object");
  return {};
}

}  // namespace detail
}  // namespace rigstream
