// decode_segment (include/rigstream/segment.h): JSON pass, cross-key rules, then zfp decoding
// into one arena. The order of checks, and so which error a bad document reports, is documented
// in docs/format.md.
#include "rigstream/segment.h"

#include <algorithm>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <unordered_set>

#include "rigstream/base64.h"
#include "segment/json_walk.h"
#include "segment/payload_cut.h"
#include "segment/raw_segment.h"

namespace rigstream {
namespace {

namespace od = simdjson::ondemand;
using detail::RawRig;
using detail::RawSegment;

bool failed(const Error& e) { return e.code != ErrorCode::ok; }

std::string format(const char* pattern, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* pattern, ...) {
  char buffer[256];
  va_list args;
  va_start(args, pattern);
  std::vsnprintf(buffer, sizeof buffer, pattern, args);
  va_end(args);
  return buffer;
}

using ull = unsigned long long;
using ll = long long;

// "0.3." followed by one or more decimal digits and nothing else.
bool is_supported_version(std::string_view version) {
  constexpr std::string_view prefix = "0.3.";
  if (version.size() <= prefix.size() || version.substr(0, prefix.size()) != prefix) return false;
  for (char c : version.substr(prefix.size()))
    if (c < '0' || c > '9') return false;
  return true;
}

Error check_version(const RawSegment& raw, const DecodeOptions& options) {
  if (!raw.has_version) return make_error(ErrorCode::missing_key, "version", "is required");
  if (options.strict_version && !is_supported_version(raw.version))
    return make_error(ErrorCode::unsupported_version, "version",
                      "\"" + std::string(raw.version) +
                          "\" is not supported; this decoder reads versions 0.3.x");
  return {};
}

// Checks the header keys and returns the segment's frame count in `frames`.
Error check_header(const RawSegment& raw, const Limits& limits, uint64_t& frames) {
  if (!raw.has_header) return make_error(ErrorCode::missing_key, "header", "is required");
  if (!raw.start_frame.present)
    return make_error(ErrorCode::missing_key, "header.startFrame", "is required");
  if (!raw.end_frame.present)
    return make_error(ErrorCode::missing_key, "header.endFrame", "is required");
  if (!raw.has_fps) return make_error(ErrorCode::missing_key, "header.fps", "is required");
  const int64_t start = raw.start_frame.value, end = raw.end_frame.value;
  if (end < start)
    return make_error(ErrorCode::bad_frame_range, "header.endFrame",
                      format("%lld is before startFrame %lld", static_cast<ll>(end),
                             static_cast<ll>(start)));
  // end >= start, so the unsigned difference is exact; frames = span + 1 without overflow.
  const uint64_t span = static_cast<uint64_t>(end) - static_cast<uint64_t>(start);
  if (span >= limits.max_frames)
    return make_error(ErrorCode::limit_exceeded, "header.endFrame",
                      format("the segment spans %llu frames, more than the limit of %llu",
                             span == UINT64_MAX ? static_cast<ull>(span) : static_cast<ull>(span + 1),
                             static_cast<ull>(limits.max_frames)));
  frames = span + 1;
  if (!raw.has_rigs) return make_error(ErrorCode::missing_key, "rigs", "is required");
  return {};
}

// The most floats an arena may hold so that its size in bytes fits size_t with room to spare.
constexpr uint64_t kMaxArenaValues = static_cast<uint64_t>(SIZE_MAX / sizeof(float) / 2);

// Where a rig or one of its members is in the document ("rigs[3]", "rigs[3].boneRot"), made
// into text only when an error names it: formatting it for every rig and field, for text no
// successful decode shows, was a few per cent of a WebAssembly decode (vsnprintf, string growth).
struct DocPath {
  size_t rig = 0;                // the rig's index in the JSON "rigs" array
  std::string_view member = {};  // one of its keys (a static string), or empty for the rig

  DocPath at(std::string_view key) const { return DocPath{rig, key}; }
  std::string text() const {
    std::string path = "rigs[" + std::to_string(rig) + "]";
    if (!member.empty()) path.append(".").append(member);
    return path;
  }
};

// One field of one rig after its zfp header has been read and matched, ready to decode.
struct PlannedField {
  const uint8_t* bytes = nullptr;  // the decoded payload, in Plan::payload
  size_t size = 0;
  zfp::Header header;
  DocPath path;
  size_t rig = 0;         // its rig's index in Segment::rigs
};

struct Plan {
  std::vector<PlannedField> fields;
  // Every decoded payload, one after another: one buffer sized once per decode (and kept by a
  // SegmentDecoder across decodes) instead of a buffer per field.
  ByteBuffer* payload = nullptr;
  size_t payload_used = 0;
  uint64_t total_values = 0;    // floats of the fields to decode: the arena's size
  uint64_t checked_values = 0;  // floats of every field of every rig, decoded or not (Limits)
  size_t rig = 0, json_index = 0;  // the rig being planned: index in Segment::rigs and in JSON
};

// What a decode asks of one rig: keep it at all, and which fields of it to decode.
struct RigRequest {
  bool keep = true;
  uint32_t fields = kAllFields;

  bool decodes(Field field) const { return keep && (fields & field_bit(field)); }
};

Error check_rig_range(const RawRig& raw, const DocPath& path, const Segment& seg, Rig& rig) {
  rig.startFrame = raw.start_frame.present ? raw.start_frame.value : seg.startFrame;
  rig.endFrame = raw.end_frame.present ? raw.end_frame.value : seg.endFrame;
  if (rig.endFrame < rig.startFrame)
    return make_error(ErrorCode::bad_frame_range, path.at("endFrame").text(),
                      format("%lld is before the rig's startFrame %lld",
                             static_cast<ll>(rig.endFrame), static_cast<ll>(rig.startFrame)));
  if (rig.startFrame < seg.startFrame)
    return make_error(ErrorCode::bad_frame_range, path.at("startFrame").text(),
                      format("%lld is before the header's startFrame %lld",
                             static_cast<ll>(rig.startFrame), static_cast<ll>(seg.startFrame)));
  if (rig.endFrame > seg.endFrame)
    return make_error(ErrorCode::bad_frame_range, path.at("endFrame").text(),
                      format("%lld is after the header's endFrame %lld",
                             static_cast<ll>(rig.endFrame), static_cast<ll>(seg.endFrame)));
  return {};
}

// How many values a field must hold (count_words puts the product in words for errors).
struct Expected {
  uint64_t count = 0;
  bool overflow = false;
};

// The count expected_value_count() requires, in words for the error message ("26 frames x 20
// rotations x 4").
std::string count_words(Field field, const Rig& rig) {
  const ull frames = rig.frame_count();
  switch (field) {
    case Field::loc: return format("%llu frames x 3", frames);
    case Field::boneRot: return format("%llu frames x %u rotations x 4", frames, rig.numRot);
    case Field::boneOff: return format("%llu frames x %u offsets x 3", frames, rig.numOff);
    case Field::boneLen: return format("numLen %u", rig.numLen);
  }
  return {};
}

Expected expected_values(Field field, const Rig& rig) {
  Expected e;
  e.overflow = !expected_value_count(field, rig, e.count);
  return e;
}

Error check_limits(Field field, const Rig& rig, const Expected& expected, const DocPath& where,
                   const Limits& limits, uint64_t total_before) {
  if (expected.overflow || expected.count > limits.max_values_per_field)
    return make_error(ErrorCode::limit_exceeded, where.text(),
                      format("needs %s values, more than the limit of %llu per field",
                             count_words(field, rig).c_str(),
                             static_cast<ull>(limits.max_values_per_field)));
  if (expected.count > limits.max_total_values - total_before ||
      total_before > limits.max_total_values)
    return make_error(ErrorCode::limit_exceeded, where.text(),
                      format("brings the segment above the limit of %llu decoded values",
                             static_cast<ull>(limits.max_total_values)));
  // Limits may be raised beyond what a 32-bit (WASM) size_t can index.
  if (expected.count > kMaxArenaValues - total_before)
    return make_error(ErrorCode::out_of_memory, where.text(),
                      "brings the segment above the memory this platform can address");
  return {};
}

const char* required_because(Field field) {
  switch (field) {
    case Field::boneRot: return "is required because numRot is not 0";
    case Field::boneOff: return "is required because numOff is not 0";
    case Field::boneLen: return "is required because numLen is not 0";
    default: return "is required";
  }
}

std::string shape_text(const zfp::Header& header) {
  std::string text;
  for (uint32_t d = 0; d < header.dims; ++d) {
    if (d) text += 'x';
    text += std::to_string(header.size[d]);
  }
  if (header.dims > 1) text += " = " + std::to_string(header.value_count());
  return text;
}

Error with_path(Error error, const DocPath& path) {
  error.path = path.text();
  return error;
}

// Reads the zfp header of a decoded payload, or builds one from the JSON parameters when the
// stream has none (header-less extension).
Error read_field_header(const PlannedField& field, const detail::ZfpSpec& spec,
                        const Expected& expected, const Limits& limits, zfp::Header& header) {
  Result<zfp::Header> read =
      zfp::read_header(field.bytes, field.size, limits.max_values_per_field);
  if (read.ok()) {
    header = read.value();
    return {};
  }
  if (read.error().code != ErrorCode::zfp_bad_magic || !spec.present)
    return with_path(read.error(), field.path);
  header = zfp::headerless(spec.type, expected.count, spec.params);
  return {};
}

// The checks of one field that need only the JSON (limits, presence): they apply whether or
// not the field is decoded, so a selection never changes which documents are rejected.
Error check_field_json(Field field, const Rig& rig, const detail::RawField& text, const DocPath& path,
                       const Expected& expected, const Limits& limits, Plan& plan, bool& empty) {
  if (Error e = check_limits(field, rig, expected, path, limits, plan.checked_values); failed(e)) return e;
  // The base64 text ends before any NUL terminators (base64.h): "\u0000" alone is "".
  const size_t payload_size =
      text.present ? base64::size_without_trailing_nuls(text.text.data(), text.text.size()) : 0;
  empty = payload_size == 0 && expected.count == 0;  // absent (an empty string counts as absent)
  if (!empty && !text.present) return make_error(ErrorCode::missing_key, path.text(), required_because(field));
  plan.checked_values += expected.count;
  return {};
}

Error plan_field(Field field, const RawRig& raw, const RawSegment& seg_raw, const DocPath& rig_path,
                 const Limits& limits, const RigRequest& request, Rig& rig, Plan& plan) {
  const int f = static_cast<int>(field);
  const detail::RawField& text = raw.fields[f];
  // The key as written: the field's name or the one alias (static strings, unlike text.key).
  const DocPath path = rig_path.at(text.present && text.key == detail::kBoneRotAlias
                                       ? detail::kBoneRotAlias
                                       : std::string_view(field_name(field)));
  const Expected expected = expected_values(field, rig);
  bool empty = false;
  if (Error e = check_field_json(field, rig, text, path, expected, limits, plan, empty); failed(e))
    return e;
  if (!request.decodes(field)) return {};  // skipped: no base64, no zfp (range stays empty)
  rig.decoded_fields |= field_bit(field);
  if (empty) return {};
  const size_t payload_size = base64::size_without_trailing_nuls(text.text.data(), text.text.size());

  PlannedField planned;
  planned.path = path;
  planned.rig = plan.rig;
  uint8_t* bytes = plan.payload->data() + plan.payload_used;
  if (Error e = base64::decode(text.text.data(), payload_size, bytes,
                               plan.payload->size() - plan.payload_used, planned.size);
      failed(e))
    return with_path(e, path);
  planned.bytes = bytes;
  plan.payload_used += planned.size;
  const detail::ZfpSpec& spec = raw.zfp.present ? raw.zfp : seg_raw.zfp;
  if (Error e = read_field_header(planned, spec, expected, limits, planned.header); failed(e))
    return e;
  if (planned.header.value_count() != expected.count)
    return make_error(ErrorCode::count_mismatch, path.text(),
                      format("expected %llu values (%s), the zfp stream holds %s",
                             static_cast<ull>(expected.count), count_words(field, rig).c_str(),
                             shape_text(planned.header).c_str()));
  // Before anything is allocated for it: a few bytes must not claim millions of values.
  if (Error e = zfp::check_stream_size(planned.header, planned.size); failed(e))
    return with_path(e, path);
  rig.fields[f] = FieldRange{plan.total_values, expected.count};
  rig.info[f].present = true;
  rig.info[f].compressed_bytes = planned.size;
  rig.info[f].header = planned.header;
  plan.total_values += expected.count;
  plan.fields.push_back(std::move(planned));
  return {};
}

Error plan_rig(const RawRig& raw, const RawSegment& seg_raw, const DecodeOptions& options,
               Segment& seg, std::unordered_set<std::string_view>& ids, Plan& plan) {
  const DocPath path{plan.json_index};
  if (!raw.has_id) return make_error(ErrorCode::missing_key, path.at("id").text(), "is required");
  if (!ids.insert(raw.id).second)
    return make_error(ErrorCode::bad_value, path.at("id").text(),
                      "\"" + std::string(raw.id) + "\" is already the id of an earlier rig");
  Rig rig;
#define RIGSTREAM_X_STRING(index, name, upper) rig.name.assign(raw.name);
  RIGSTREAM_RIG_STRINGS(RIGSTREAM_X_STRING)
#undef RIGSTREAM_X_STRING
#define RIGSTREAM_X_NUM(index, name, upper) rig.name = raw.counts[index];
  RIGSTREAM_RIG_NUMS(RIGSTREAM_X_NUM)
#undef RIGSTREAM_X_NUM
  if (Error e = check_rig_range(raw, path, seg, rig); failed(e)) return e;
  const RigRequest request{options.rigs.selects(raw.id, raw.type), options.fields};
  for (int f = 0; f < kFieldCount; ++f)
    if (Error e = plan_field(static_cast<Field>(f), raw, seg_raw, path, options.limits, request,
                             rig, plan);
        failed(e))
      return e;
  if (request.keep) seg.rigs.push_back(std::move(rig));
  return {};
}

// Errors a partial decode confines to one rig: that rig's own data is bad. Limits and memory
// guard the whole decode, so they still end it.
bool confined_to_rig(const Error& e) {
  return e.code != ErrorCode::limit_exceeded && e.code != ErrorCode::out_of_memory;
}

// A rig error of a partial decode, with its rig's JSON index to sort by.
struct RigError {
  size_t json_index;
  Error error;
};

// Moves the rigs kept out of `failed` (indices into seg.rigs, one flag each) down over the
// failed ones, compacting the arena so that the ranges still tile it in rig order.
void drop_rigs(const std::vector<bool>& failed_rig, Segment& seg) {
  std::vector<Rig> kept;
  kept.reserve(seg.rigs.size());
  uint64_t next = 0;
  for (size_t i = 0; i < seg.rigs.size(); ++i) {
    if (failed_rig[i]) continue;
    Rig& rig = seg.rigs[i];
    for (FieldRange& range : rig.fields) {
      if (range.count == 0) continue;
      if (range.offset != next)
        std::memmove(seg.arena.data() + next, seg.arena.data() + range.offset,
                     static_cast<size_t>(range.count) * sizeof(float));
      range.offset = next;
      next += range.count;
    }
    kept.push_back(std::move(rig));
  }
  seg.rigs = std::move(kept);
  seg.arena.resize(static_cast<size_t>(next));
}

// Decodes every planned stream into the arena. Strict: the first error ends it. Partial: a
// failing stream drops its rig (recorded in `errors`) and the others go on.
Error decode_planned(const Plan& plan, const DecodeOptions& options, Segment& seg,
                     std::vector<RigError>& errors) {
  seg.arena.resize(static_cast<size_t>(plan.total_values));  // <= kMaxArenaValues
  std::vector<bool> failed_rig(seg.rigs.size(), false);
  bool any_failed = false;
  uint64_t offset = 0;
  for (const PlannedField& field : plan.fields) {
    const uint64_t count = field.header.value_count();
    float* out = seg.arena.data() + offset;
    offset += count;
    if (failed_rig[field.rig]) continue;
    Error e = zfp::decode_to_float(field.bytes, field.size, field.header, out, count);
    if (!failed(e)) continue;
    e = with_path(e, field.path);
    if (!options.partial || !confined_to_rig(e)) return e;
    failed_rig[field.rig] = any_failed = true;
    errors.push_back(RigError{field.path.rig, std::move(e)});
  }
  if (any_failed) drop_rigs(failed_rig, seg);
  return {};
}

// Plans one rig; in a partial decode a rig error undoes what the rig added to the plan and is
// recorded instead of returned.
Error plan_rig_or_record(const RawRig& raw, const RawSegment& seg_raw, const DecodeOptions& options,
                         Segment& seg, std::unordered_set<std::string_view>& ids, Plan& plan,
                         std::vector<RigError>& errors) {
  const size_t fields_before = plan.fields.size();
  const uint64_t values_before = plan.total_values;
  const size_t payload_before = plan.payload_used;
  plan.rig = seg.rigs.size();
  Error e = plan_rig(raw, seg_raw, options, seg, ids, plan);
  if (!failed(e) || !options.partial || !confined_to_rig(e)) return e;
  plan.fields.erase(plan.fields.begin() + static_cast<std::ptrdiff_t>(fields_before), plan.fields.end());
  plan.total_values = values_before;
  plan.payload_used = payload_before;
  errors.push_back(RigError{plan.json_index, std::move(e)});
  return {};
}

// Room for every payload this decode will base64-decode (3 bytes per 4 characters at most), so
// that the payload buffer is sized once and never moves while fields point into it.
size_t payload_capacity(const RawSegment& raw, const DecodeOptions& options) {
  size_t bytes = 0;  // at most 3/4 of the input, which Limits bound
  for (const RawRig& rig : raw.rigs) {
    if (!options.rigs.selects(rig.id, rig.type)) continue;
    for (int f = 0; f < kFieldCount; ++f)
      if ((options.fields >> f & 1u) && rig.fields[f].present) bytes += rig.fields[f].text.size() / 4 * 3;
  }
  return bytes;
}

Error build_segment(const RawSegment& raw, const DecodeOptions& options, ByteBuffer& payload,
                    Segment& seg) {
  uint64_t frames = 0;
  if (Error e = check_version(raw, options); failed(e)) return e;
  if (Error e = check_header(raw, options.limits, frames); failed(e)) return e;
  seg.version.assign(raw.version);
  seg.startFrame = raw.start_frame.value;
  seg.endFrame = raw.end_frame.value;
  seg.fps = raw.fps;
  seg.rigs.reserve(raw.rigs.size());  // already bounded by Limits::max_rigs
  std::unordered_set<std::string_view> ids;
  Plan plan;
  payload.resize(payload_capacity(raw, options));
  plan.payload = &payload;
  std::vector<RigError> errors;
  for (size_t i = 0; i < raw.rigs.size(); ++i) {
    plan.json_index = i;
    if (Error e = plan_rig_or_record(raw.rigs[i], raw, options, seg, ids, plan, errors); failed(e))
      return e;
  }
  if (Error e = decode_planned(plan, options, seg, errors); failed(e)) return e;
  std::stable_sort(errors.begin(), errors.end(),
                   [](const RigError& a, const RigError& b) { return a.json_index < b.json_index; });
  seg.errors.reserve(errors.size());
  seg.error_rig_ids.reserve(errors.size());
  for (RigError& e : errors) {
    const RawRig& rig = raw.rigs[e.json_index];
    seg.error_rig_ids.emplace_back(rig.has_id ? rig.id : std::string_view());
    seg.errors.push_back(std::move(e.error));
  }
  return {};
}

// The text the JSON parser reads (the input with its payloads cut out, payload_cut.h) and the
// cut, which maps positions in it back to the input.
struct ParsedText {
  simdjson::padded_string_view text;
  const json::PayloadCut& cut;
  size_t input_size;
};

// Appends where the parser stood in the input ("at byte 120") to a json_syntax error.
Error with_offset(Error error, od::document& doc, const ParsedText& parsed) {
  if (error.code != ErrorCode::json_syntax) return error;
  const char* where = nullptr;
  const simdjson::padded_string_view& text = parsed.text;
  size_t offset = parsed.input_size;
  if (!doc.current_location().get(where) && where >= text.data() && where <= text.data() + text.size())
    offset = parsed.cut.original_offset(where);
  error.message += format(" at byte %zu", offset);
  return error;
}

// A document can fail a key rule (wrong type, bad value) before the walk reaches a syntax error
// further on. Malformed JSON must always report json_syntax, so on such a failure the whole
// document is validated again from the start.
Error prefer_syntax_error(od::parser& parser, const ParsedText& parsed, Error error,
                          const Limits& limits) {
  od::document doc;
  if (auto code = parser.iterate(parsed.text).get(doc)) return json::syntax_error(json::root_path(), code);
  Error syntax = json::validate_document(doc, std::string_view(parsed.text.data(), parsed.text.size()),
                                        limits.max_json_depth);
  return failed(syntax) ? with_offset(std::move(syntax), doc, parsed) : error;
}

Error iterate_error(simdjson::error_code code) {
  if (code == simdjson::CAPACITY)
    return make_error(ErrorCode::input_too_large, "", "the input is too large for the JSON parser");
  if (code == simdjson::MEMALLOC)
    return make_error(ErrorCode::out_of_memory, "", "the JSON parser could not allocate memory");
  return json::syntax_error(json::root_path(), code);
}

}  // namespace

bool RigSelection::selects(std::string_view id, std::string_view type) const {
  if (all()) return true;
  for (const std::string& wanted : ids)
    if (id == wanted) return true;
  for (const std::string& wanted : types)
    if (type == wanted) return true;
  return false;
}

const char* field_name(Field field) noexcept {
  switch (field) {
#define RIGSTREAM_X_NAME(index, name, upper) \
  case Field::name: return #name;
    RIGSTREAM_FIELDS(RIGSTREAM_X_NAME)
#undef RIGSTREAM_X_NAME
  }
  return "unknown";
}

static_assert(SegmentDecoder::kInputPadding == simdjson::SIMDJSON_PADDING,
              "kInputPadding is the JSON parser's padding");

// The buffers and the parser of one decode: a SegmentDecoder's own, or temporary ones.
struct SegmentDecoder::Scratch {
  ByteBuffer input;  // a host's input (input_buffer), followed by SIMDJSON_PADDING bytes
  ByteBuffer text;  // what the parser reads: the input with its payloads cut out, padded
  json::PayloadCut cut;
  ByteBuffer payload;  // the base64-decoded payloads of one decode (build_segment)
  size_t capacity = 0;  // input bytes a host may write (input_buffer), 0 when none was asked for
  od::parser parser;

  // Sizes `input` for `capacity` bytes of JSON and the padding; false when out of memory.
  bool reserve(size_t capacity_bytes) {
#if defined(__cpp_exceptions)
    try {
      input.resize(capacity_bytes + simdjson::SIMDJSON_PADDING);
    } catch (const std::bad_alloc&) {
      return false;
    }
#else
    input.resize(capacity_bytes + simdjson::SIMDJSON_PADDING);
#endif
    capacity = capacity_bytes;
    return true;
  }

  // Writes the text the parser reads for `json` (which must outlive the decode: payloads are
  // read from it) into `text`; a view simdjson may read SIMDJSON_PADDING past.
  ParsedText parsed_text(const uint8_t* json, size_t size, bool cut_payloads) {
    cut.cut(reinterpret_cast<const char*>(json), size, simdjson::SIMDJSON_PADDING, cut_payloads, text);
    const simdjson::padded_string_view view(reinterpret_cast<const char*>(text.data()),
                                            cut.compact_size(),
                                            cut.compact_size() + simdjson::SIMDJSON_PADDING);
    return ParsedText{view, cut, size};
  }
};

namespace {

Result<Segment> decode_with(SegmentDecoder::Scratch& scratch, const uint8_t* json, size_t size,
                            const DecodeOptions& options) {
  const ParsedText parsed = scratch.parsed_text(json, size, options.cut_payloads);
  od::document doc;
  if (auto code = scratch.parser.iterate(parsed.text).get(doc)) return iterate_error(code);
  RawSegment raw;
  if (Error e = detail::parse_raw_segment(doc, options, scratch.cut, raw); failed(e)) {
    if (e.code == ErrorCode::json_syntax) return with_offset(std::move(e), doc, parsed);
    return prefer_syntax_error(scratch.parser, parsed, std::move(e), options.limits);
  }
  Segment seg;
  if (Error e = build_segment(raw, options, scratch.payload, seg); failed(e)) return e;
  return seg;
}

Error check_input(const uint8_t* json, size_t size, const Limits& limits) {
  if (json == nullptr && size != 0)
    return make_error(ErrorCode::invalid_argument, "", "null input with a non-zero size");
  if (size > limits.max_input_bytes)
    return make_error(ErrorCode::input_too_large, "",
                      format("the input has %zu bytes, more than the limit of %llu", size,
                             static_cast<ull>(limits.max_input_bytes)));
  return {};
}

}  // namespace

Result<Segment> decode_segment(const uint8_t* json, size_t size, const DecodeOptions& options) {
  if (Error e = check_input(json, size, options.limits); failed(e)) return e;
  SegmentDecoder::Scratch scratch;
  return decode_with(scratch, json, size, options);
}

SegmentDecoder::SegmentDecoder() = default;
SegmentDecoder::SegmentDecoder(const DecodeOptions& options) : options_(options) {}
SegmentDecoder::~SegmentDecoder() = default;
SegmentDecoder::SegmentDecoder(SegmentDecoder&&) noexcept = default;
SegmentDecoder& SegmentDecoder::operator=(SegmentDecoder&&) noexcept = default;

void SegmentDecoder::release_memory() noexcept { scratch_.reset(); }

uint8_t* SegmentDecoder::input_buffer(size_t capacity) {
  if (capacity > SIZE_MAX - simdjson::SIMDJSON_PADDING) return nullptr;
  if (!scratch_) scratch_ = std::unique_ptr<Scratch>(new (std::nothrow) Scratch());
  if (!scratch_ || !scratch_->reserve(capacity)) return nullptr;
  return scratch_->input.data();
}

Result<Segment> SegmentDecoder::decode_in_place(size_t size) {
  if (!scratch_ || size > scratch_->capacity)
    return make_error(ErrorCode::invalid_argument, "",
                      format("decode_in_place of %zu bytes, more than the input buffer holds", size));
  Scratch& scratch = *scratch_;
  scratch.capacity = 0;  // one decode per buffer: its bytes are not the input any more
  const bool oversized = scratch.input.size() > kMaxRetainedInputBytes + simdjson::SIMDJSON_PADDING;
  Result<Segment> result = [&]() -> Result<Segment> {
    if (Error e = check_input(scratch.input.data(), size, options_.limits); failed(e)) return e;
    return decode_with(scratch, scratch.input.data(), size, options_);
  }();
  if (oversized) release_memory();  // as decode() does with temporary buffers
  return result;
}

Result<Segment> SegmentDecoder::decode(const uint8_t* json, size_t size) {
  if (Error e = check_input(json, size, options_.limits); failed(e)) return e;
  if (size > kMaxRetainedInputBytes) {
    Scratch temporary;
    return decode_with(temporary, json, size, options_);
  }
  if (!scratch_) scratch_ = std::make_unique<Scratch>();
  scratch_->capacity = 0;  // input_buffer() hands out a buffer for one decode of either kind
  return decode_with(*scratch_, json, size, options_);
}

}  // namespace rigstream
