// The C ABI (include/rigstream/rigstream.h) over rigstream::decode_segment and
// rigstream::MotionMetrics.
//
// Compiled into rigstream_core for native and WebAssembly builds alike. Nothing here may throw
// across the ABI: natively, allocation failures become RS_OUT_OF_MEMORY; the WebAssembly build has
// no exceptions, and its limits keep allocations far below what the heap can grow to.
#include "rigstream/rigstream.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__EMSCRIPTEN__) || defined(__GLIBC__)
#include <malloc.h>
#endif

#include "rigstream/error.h"
#include "rigstream/metrics.h"
#include "rigstream/pose.h"
#include "rigstream/segment.h"

struct rs_decoder {
  rigstream::SegmentDecoder decoder;  // keeps the JSON parser and input copy between decodes
  rigstream::Error last_error;
};

struct rs_segment {
  rigstream::Segment segment;
  std::vector<double> rig_table;  // rs_segment_rig_table, made with the segment
  std::string rig_strings;        // rs_segment_rig_strings
};

struct rs_metrics {
  rigstream::MetricsOptions options;  // what the next MotionMetrics is built with
  rigstream::MotionMetrics metrics{rigstream::MetricsOptions{}};  // its constructor is explicit
  rigstream::Error last_error;
  std::string json;  // the last rs_metrics_json text (the ABI hands out a pointer into it)
};

namespace {

using rigstream::ErrorCode;

constexpr double kMaxExactInteger = 9007199254740992.0;  // 2^53
// The JSON validator recurses once per nesting level; deeper limits could exhaust the host's
// stack (a WebAssembly engine's stack holds about 4,000 levels in Node 20), so the ABI stops here.
constexpr double kMaxJsonDepth = 1024;
// Float counts above this cannot be allocated as one array on this platform (wasm32: 2^30), so a
// value cap above it would only defer the failure into the allocator.
constexpr double kMaxFloatCount =
    static_cast<double>(SIZE_MAX / sizeof(float)) < kMaxExactInteger
        ? static_cast<double>(SIZE_MAX / sizeof(float))
        : kMaxExactInteger;

constexpr int32_t code_of(ErrorCode code) { return static_cast<int32_t>(code); }

// The C enums and the C++ ones expand the same lists of rigstream/codes.h; these prove it.
#define RS_X_SAME_CODE(value, name, upper) \
  static_assert(RS_##upper == code_of(ErrorCode::name) && RS_##upper == (value), #upper);
RIGSTREAM_ERROR_CODES(RS_X_SAME_CODE)
#undef RS_X_SAME_CODE
#define RS_X_SAME_FIELD(index, name, upper) \
  static_assert(RS_FIELD_##upper == static_cast<int>(rigstream::Field::name), #upper);
RIGSTREAM_FIELDS(RS_X_SAME_FIELD)
#undef RS_X_SAME_FIELD
static_assert(RS_ALL_FIELDS == rigstream::kAllFields, "RS_ALL_FIELDS");
#define RS_X_SAME_LIMIT(index, member, js_name, upper, type, default_value)                    \
  static_assert(RS_LIMIT_##upper == (index) &&                                              \
                    std::is_same<decltype(rigstream::Limits::member), type>::value, #upper);
RIGSTREAM_LIMITS(RS_X_SAME_LIMIT)
#undef RS_X_SAME_LIMIT

const char* string_out(const std::string& text, size_t* length) {
  if (length) *length = text.size();
  return text.c_str();
}

const char* empty_string(size_t* length) {
  if (length) *length = 0;
  return "";
}

const char* empty_null(size_t* length) {
  if (length) *length = 0;
  return nullptr;
}

const rigstream::Rig* rig_at(const rs_segment* segment, size_t rig) {
  if (!segment || rig >= segment->segment.rigs.size()) return nullptr;
  return &segment->segment.rigs[rig];
}

bool valid_field(int32_t field) { return field >= 0 && field < rigstream::kFieldCount; }

const rigstream::FieldRange* field_at(const rs_segment* segment, size_t rig, int32_t field) {
  const rigstream::Rig* r = rig_at(segment, rig);
  if (!r || !valid_field(field)) return nullptr;
  return &r->fields[field];
}

// A limit value is acceptable when it is a whole number in [0, max].
bool whole_in_range(double value, double max) {
  return std::isfinite(value) && value >= 0 && value <= max && std::floor(value) == value;
}

// The largest value the ABI accepts for a cap, before the cap's own type bounds it further.
double limit_ceiling(int32_t limit) {
  switch (limit) {
    case RS_LIMIT_MAX_JSON_DEPTH: return kMaxJsonDepth;
    case RS_LIMIT_MAX_VALUES_PER_FIELD:
    case RS_LIMIT_MAX_TOTAL_VALUES: return kMaxFloatCount;
    default: return kMaxExactInteger;
  }
}

// Stores `value` in a cap when it is a whole number in [0, min(ceiling, the cap type's maximum)].
template <class T>
int32_t assign_limit(T& cap, double value, double ceiling) {
  const double type_max = static_cast<double>(std::numeric_limits<T>::max());
  if (!whole_in_range(value, ceiling < type_max ? ceiling : type_max)) return RS_INVALID_ARGUMENT;
  cap = static_cast<T>(value);
  return RS_OK;
}

// Names as rs_decoder_set_rigs takes them: each followed by a NUL byte.
bool split_names(const char* names, size_t length, std::vector<std::string>& out) {
  if (length != 0 && names[length - 1] != '\0') return false;
  size_t start = 0;
  for (size_t i = 0; i < length; ++i) {
    if (names[i] != '\0') continue;
    out.emplace_back(names + start, i - start);
    start = i + 1;
  }
  return true;
}

int32_t set_rigs(rs_decoder* decoder, int32_t which, const char* names, size_t length) {
  rigstream::RigSelection& selection = decoder->decoder.options().rigs;
  std::vector<std::string>* list = which == RS_STRING_ID     ? &selection.ids
                                   : which == RS_STRING_TYPE ? &selection.types
                                                             : nullptr;
  std::vector<std::string> parsed;
  if (!list || (!names && length != 0) || !split_names(names, length, parsed))
    return RS_INVALID_ARGUMENT;
  *list = std::move(parsed);
  return RS_OK;
}

const rigstream::Error* segment_error_at(const rs_segment* segment, size_t error) {
  if (!segment || error >= segment->segment.errors.size()) return nullptr;
  return &segment->segment.errors[error];
}

// UTF-16 code units of valid UTF-8 text: one per character, two for those of 4 bytes.
size_t utf16_length(const std::string& text) {
  size_t units = 0;
  for (unsigned char c : text) units += ((c & 0xc0) != 0x80) + (c >= 0xf0);
  return units;
}

// The table of rs_segment_rig_table and the text of rs_segment_rig_strings.
void fill_rig_table(rs_segment& s) {
  const auto& rigs = s.segment.rigs;
  s.rig_table.assign(rigs.size() * RS_RIG_COLUMNS, 0.0);
  for (size_t i = 0; i < rigs.size(); ++i) {
    const rigstream::Rig& rig = rigs[i];
    double* row = s.rig_table.data() + i * RS_RIG_COLUMNS;
    row[RS_RIG_COLUMN_START_FRAME] = static_cast<double>(rig.startFrame);
    row[RS_RIG_COLUMN_END_FRAME] = static_cast<double>(rig.endFrame);
#define RS_X_NUM(index, name, upper) row[RS_RIG_COLUMN_NUMS + RS_##upper] = rig.name;
    RIGSTREAM_RIG_NUMS(RS_X_NUM)
#undef RS_X_NUM
    row[RS_RIG_COLUMN_DECODED_FIELDS] = rig.decoded_fields;
    for (int f = 0; f < rigstream::kFieldCount; ++f) {
      const rigstream::FieldRange& range = rig.fields[f];
      row[RS_RIG_COLUMN_FIELD_OFFSETS + f] = range.count ? static_cast<double>(range.offset) : 0;
      row[RS_RIG_COLUMN_FIELD_COUNTS + f] = static_cast<double>(range.count);
    }
#define RS_X_STRING(index, name, upper)                                              \
  row[RS_RIG_COLUMN_STRING_LENGTHS + RS_STRING_##upper] = static_cast<double>(utf16_length(rig.name)); \
  s.rig_strings += rig.name;
    RIGSTREAM_RIG_STRINGS(RS_X_STRING)
#undef RS_X_STRING
  }
}

// Stores the outcome of a decode (`run` returns its Result) in *out or the decoder's last error;
// a native bad_alloc becomes out_of_memory.
template <class Run>
int32_t decode_into(rs_decoder* decoder, rs_segment** out, Run&& run) {
  decoder->last_error = rigstream::Error{};
#if defined(__cpp_exceptions)
  try {
#endif
    rigstream::Result<rigstream::Segment> result = run();
    if (!result.ok()) {
      decoder->last_error = result.error();
      return code_of(decoder->last_error.code);
    }
    rs_segment* segment = new (std::nothrow) rs_segment{result.take(), {}, {}};
    if (segment) fill_rig_table(*segment);
    if (!segment) {
      decoder->last_error = rigstream::make_error(ErrorCode::out_of_memory, "",
                                                  "out of memory while storing the decoded segment");
      return code_of(ErrorCode::out_of_memory);
    }
    *out = segment;
    return code_of(ErrorCode::ok);
#if defined(__cpp_exceptions)
  } catch (const std::bad_alloc&) {
    decoder->last_error = rigstream::make_error(ErrorCode::out_of_memory, "", "out of memory while decoding");
    return RS_OUT_OF_MEMORY;
  }
#endif
}

// Samples one rig at local frame t (pose::sample) and runs forward kinematics on the result.
// Only the first 4 offsets are sampled, into a stack buffer: posing never allocates, so it never
// grows (and detaches) WASM memory.
int32_t pose_rig(const rigstream::Segment& segment, const rigstream::Rig& rig, double t,
                 float* positions, float* world_rotations) {
  namespace pose = rigstream::pose;
  using rigstream::Field;
  const bool has_offsets = rig.numOff >= static_cast<uint32_t>(pose::kOffsetCount);
  pose::RigTrack track;
  track.frames = rig.frame_count();
  track.numRot = rig.numRot;
  track.numOff = rig.numOff;
  track.loc = segment.data(rig.field(Field::loc));
  track.rot = segment.data(rig.field(Field::boneRot));
  track.off = segment.data(rig.field(Field::boneOff));
  track.offSampled = pose::kOffsetCount;
  float loc[3];
  float rot[pose::kJointCount * 4];
  float off[pose::kOffsetCount * 3];
  if (!pose::sample(track, t, loc, rot, has_offsets ? off : nullptr)) return RS_INVALID_ARGUMENT;
  pose::RigFrame frame;
  frame.loc = loc;
  frame.rot = rot;
  frame.off = has_offsets ? off : nullptr;
  frame.len = rig.numLen >= static_cast<uint32_t>(pose::kJointCount)
                  ? segment.data(rig.field(Field::boneLen)) : nullptr;
  return pose::forward_kinematics(frame, positions, world_rotations) ? RS_OK : RS_INVALID_ARGUMENT;
}

// The MetricsOptions member an RS_METRICS_* option names; NULL for an unknown option.
double* metrics_option(rigstream::MetricsOptions& options, int32_t option) {
  switch (option) {
#define RS_X_OPTION(index, member, js_name, upper) \
  case RS_METRICS_##upper: return &options.member;
    RIGSTREAM_METRICS_OPTIONS(RS_X_OPTION)
#undef RS_X_OPTION
    default: return nullptr;
  }
}

int32_t metrics_fail(rs_metrics* metrics, ErrorCode code, const std::string& path, const std::string& message) {
  metrics->last_error = rigstream::make_error(code, path, message);
  return code_of(code);
}

// Options change only while nothing was fed: figures never mix two settings. The metrics are
// rebuilt with the new options (MotionMetrics takes them at construction).
constexpr size_t kMaxMetricsName = 256;   // bytes of a rig id, team or ball type
constexpr size_t kMaxTeamEntries = 4096;  // explicit team assignments

// The rule of every metrics setter: options change only while nothing was fed. On success the
// metrics are rebuilt with the changed options; on failure the options are as they were.
template <typename Change>
int32_t change_metrics_options(rs_metrics* metrics, Change&& change) {
  if (metrics->metrics.frames() > 0) {
    return metrics_fail(metrics, ErrorCode::invalid_argument, "",
                        "metrics options can change only before the first segment or after reset");
  }
  rigstream::MetricsOptions changed = metrics->options;
  if (const char* problem = change(changed)) return metrics_fail(metrics, ErrorCode::invalid_argument, "", problem);
  metrics->options = std::move(changed);
  metrics->metrics = rigstream::MotionMetrics(metrics->options);
  metrics->last_error = rigstream::Error{};
  return RS_OK;
}

// A host string of the metrics setters: NULL only with length 0, at most kMaxMetricsName bytes.
const char* checked_name(const char* text, size_t length, std::string& out) {
  if (!text && length != 0) return "a string argument is NULL with a non-zero length";
  if (length > kMaxMetricsName) return "rig ids, teams and types are at most 256 bytes";
  out.assign(text ? text : "", length);
  return nullptr;
}

int32_t set_metrics_team(rs_metrics* metrics, const char* id_text, size_t id_length,
                         const char* team_text, size_t team_length) {
  std::string id, team;
  const char* problem = checked_name(id_text, id_length, id);
  if (!problem) problem = checked_name(team_text, team_length, team);
  if (!problem && id.empty()) problem = "rs_metrics_set_team: the rig id is empty";
  if (problem) return metrics_fail(metrics, ErrorCode::invalid_argument, "", problem);
  return change_metrics_options(metrics, [&](rigstream::MetricsOptions& o) -> const char* {
    for (auto& entry : o.teams) {
      if (entry.first == id) {
        entry.second = team;
        return nullptr;
      }
    }
    if (o.teams.size() >= kMaxTeamEntries) return "more than 4096 team assignments";
    o.teams.emplace_back(id, team);
    return nullptr;
  });
}

int32_t set_metrics_ball_type(rs_metrics* metrics, const char* text, size_t length) {
  std::string type;
  const char* problem = checked_name(text, length, type);
  if (!problem && type.empty()) problem = "rs_metrics_set_ball_type: the type is empty";
  if (problem) return metrics_fail(metrics, ErrorCode::invalid_argument, "", problem);
  return change_metrics_options(metrics, [&](rigstream::MetricsOptions& o) -> const char* {
    o.ball_type = type;
    return nullptr;
  });
}

// The bounds themselves (min < max, cell count) are checked with the other options by add().
int32_t set_metrics_heatmap_bounds(rs_metrics* metrics, bool fixed, double min_x, double min_z,
                                   double max_x, double max_z) {
  if (fixed && !(std::isfinite(min_x) && std::isfinite(min_z) && std::isfinite(max_x) && std::isfinite(max_z)))
    return metrics_fail(metrics, ErrorCode::invalid_argument, "", "heatmap bounds must be finite numbers");
  return change_metrics_options(metrics, [&](rigstream::MetricsOptions& o) -> const char* {
    o.heatmap_fixed_bounds = fixed;
    if (fixed) {
      o.heatmap_min_x = min_x, o.heatmap_min_z = min_z;
      o.heatmap_max_x = max_x, o.heatmap_max_z = max_z;
    }
    return nullptr;
  });
}

int32_t set_metrics_option(rs_metrics* metrics, int32_t option, double value) {
  if (!metrics_option(metrics->options, option))
    return metrics_fail(metrics, ErrorCode::invalid_argument, "", "unknown metrics option " + std::to_string(option));
  if (!std::isfinite(value)) return metrics_fail(metrics, ErrorCode::invalid_argument, "", "metrics options must be finite numbers");
  return change_metrics_options(metrics, [&](rigstream::MetricsOptions& o) -> const char* {
    *metrics_option(o, option) = value;
    return nullptr;
  });
}

// The setters allocate (strings, the rebuilt metrics): out of memory is an error, not a throw.
template <typename Call>
int32_t guard_metrics_setter(rs_metrics* metrics, Call&& call) {
  if (!metrics) return RS_INVALID_ARGUMENT;
#if defined(__cpp_exceptions)
  try {
    return call();
  } catch (const std::bad_alloc&) {
    return metrics_fail(metrics, ErrorCode::out_of_memory, "", "out of memory while setting an option");
  }
#else
  return call();
#endif
}

// The index of rig `id` in the metrics, or -1 (NULL metrics or string, unknown rig, no memory for
// the id's copy): the lookup of the per-rig views of the C ABI.
long metrics_rig_index(const rs_metrics* metrics, const char* id, size_t length) {
  if (!metrics || (!id && length != 0)) return -1;
#if defined(__cpp_exceptions)
  try {
    return metrics->metrics.find_rig(std::string(id ? id : "", length));
  } catch (const std::bad_alloc&) {
    return -1;
  }
#else
  return metrics->metrics.find_rig(std::string(id ? id : "", length));
#endif
}

// The rows of a figures table that fit in `capacity` doubles (none when `out` is NULL), each
// filled by fill(i, row); returns how many rows there are in all.
template <typename Fill>
size_t write_rows(size_t count, size_t columns, double* out, size_t capacity, Fill&& fill) {
  const size_t rows = out ? std::min(count, capacity / columns) : 0;
  for (size_t i = 0; i < rows; ++i) fill(i, out + i * columns);
  return count;
}

// A segment with no frame after the last one fed adds nothing: it came out of order or twice,
// which a host wants to hear about rather than have silently ignored.
int32_t add_segment(rs_metrics* metrics, const rigstream::Segment& segment) {
  const rigstream::MotionMetrics& m = metrics->metrics;
  if (m.frames() > 0 && segment.endFrame <= m.current_frame()) {
    return metrics_fail(metrics, ErrorCode::bad_frame_range, "header.endFrame",
                        "segment frames " + std::to_string(segment.startFrame) + ".." +
                            std::to_string(segment.endFrame) + " are all at or before frame " +
                            std::to_string(m.current_frame()) + ", already fed (out of order or twice)");
  }
  metrics->last_error = metrics->metrics.add(segment);
  return code_of(metrics->last_error.code);
}

const char* metrics_json_into(rs_metrics* metrics, const char* heatmap_rig, size_t rig_length,
                              size_t* length) {
  rigstream::MetricsJsonOptions options;
  if (heatmap_rig) {
    const std::string id(heatmap_rig, rig_length);
    options.heatmap_rig = metrics->metrics.find_rig(id);
    if (options.heatmap_rig < 0) {
      metrics_fail(metrics, ErrorCode::bad_value, "heatmap", "no rig '" + id + "' in the metrics");
      return empty_null(length);
    }
  }
  metrics->json = rigstream::metrics_json(metrics->metrics, options);
  metrics->last_error = rigstream::Error{};
  return string_out(metrics->json, length);
}

}  // namespace

extern "C" {

uint32_t rs_abi_version(void) { return RS_ABI_VERSION; }

const char* rs_error_code_name(int32_t code) {
  if (code < 0 || code >= rigstream::kErrorCodeCount) return "UNKNOWN";
  return rigstream::error_code_name(static_cast<ErrorCode>(code));
}

void* rs_alloc(size_t size) { return std::malloc(size == 0 ? 1 : size); }

void rs_free(void* pointer) { std::free(pointer); }

double rs_heap_used(void) {
#if defined(__EMSCRIPTEN__)
  return static_cast<double>(mallinfo().uordblks);
#elif defined(__GLIBC__)
  return static_cast<double>(mallinfo2().uordblks);
#else
  return 0;
#endif
}

rs_decoder* rs_decoder_create(void) { return new (std::nothrow) rs_decoder{}; }

void rs_decoder_destroy(rs_decoder* decoder) { delete decoder; }

int32_t rs_decoder_set_limit(rs_decoder* decoder, int32_t limit, double value) {
  if (!decoder) return RS_INVALID_ARGUMENT;
  rigstream::Limits& limits = decoder->decoder.options().limits;
  const double ceiling = limit_ceiling(limit);
  switch (limit) {
#define RS_X_SET(index, member, js_name, upper, type, default_value) \
  case RS_LIMIT_##upper: return assign_limit(limits.member, value, ceiling);
    RIGSTREAM_LIMITS(RS_X_SET)
#undef RS_X_SET
    default: return RS_INVALID_ARGUMENT;
  }
}

double rs_decoder_get_limit(const rs_decoder* decoder, int32_t limit) {
  if (!decoder) return -1;
  const rigstream::Limits& limits = decoder->decoder.options().limits;
  switch (limit) {
#define RS_X_GET(index, member, js_name, upper, type, default_value) \
  case RS_LIMIT_##upper: return static_cast<double>(limits.member);
    RIGSTREAM_LIMITS(RS_X_GET)
#undef RS_X_GET
    default: return -1;
  }
}

int32_t rs_decoder_set_strict_version(rs_decoder* decoder, int32_t strict) {
  if (!decoder) return RS_INVALID_ARGUMENT;
  decoder->decoder.options().strict_version = strict != 0;
  return RS_OK;
}

int32_t rs_decoder_set_fields(rs_decoder* decoder, uint32_t mask) {
  if (!decoder || (mask & ~rigstream::kAllFields) != 0) return RS_INVALID_ARGUMENT;
  decoder->decoder.options().fields = mask;
  return RS_OK;
}

int32_t rs_decoder_set_rigs(rs_decoder* decoder, int32_t which, const char* names, size_t length) {
  if (!decoder) return RS_INVALID_ARGUMENT;
#if defined(__cpp_exceptions)
  try {
    return set_rigs(decoder, which, names, length);
  } catch (const std::bad_alloc&) {
    return RS_OUT_OF_MEMORY;
  }
#else
  return set_rigs(decoder, which, names, length);
#endif
}

int32_t rs_decoder_set_partial(rs_decoder* decoder, int32_t partial) {
  if (!decoder) return RS_INVALID_ARGUMENT;
  decoder->decoder.options().partial = partial != 0;
  return RS_OK;
}

int32_t rs_decode(rs_decoder* decoder, const uint8_t* data, size_t size, rs_segment** out) {
  if (out) *out = nullptr;
  if (!decoder) return RS_INVALID_ARGUMENT;
  if (!out || (!data && size != 0)) {
    decoder->last_error = rigstream::make_error(
        ErrorCode::invalid_argument, "", !out ? "rs_decode: out is NULL" : "rs_decode: data is NULL");
    return RS_INVALID_ARGUMENT;
  }
  static const uint8_t kEmpty[1] = {0};
  const uint8_t* bytes = data ? data : kEmpty;
  return decode_into(decoder, out, [&] { return decoder->decoder.decode(bytes, size); });
}

uint8_t* rs_decoder_input_buffer(rs_decoder* decoder, size_t capacity) {
  if (!decoder) return nullptr;
#if defined(__cpp_exceptions)
  try {
    return decoder->decoder.input_buffer(capacity);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
#else
  return decoder->decoder.input_buffer(capacity);
#endif
}

int32_t rs_decode_input(rs_decoder* decoder, size_t size, rs_segment** out) {
  if (out) *out = nullptr;
  if (!decoder) return RS_INVALID_ARGUMENT;
  if (!out) {
    decoder->last_error = rigstream::make_error(ErrorCode::invalid_argument, "", "rs_decode_input: out is NULL");
    return RS_INVALID_ARGUMENT;
  }
  return decode_into(decoder, out, [&] { return decoder->decoder.decode_in_place(size); });
}

int32_t rs_last_error_code(const rs_decoder* decoder) {
  return decoder ? code_of(decoder->last_error.code) : RS_INVALID_ARGUMENT;
}

const char* rs_last_error_path(const rs_decoder* decoder, size_t* length) {
  return decoder ? string_out(decoder->last_error.path, length) : empty_string(length);
}

const char* rs_last_error_message(const rs_decoder* decoder, size_t* length) {
  return decoder ? string_out(decoder->last_error.message, length) : empty_string(length);
}

void rs_segment_free(rs_segment* segment) { delete segment; }

const char* rs_segment_version(const rs_segment* segment, size_t* length) {
  return segment ? string_out(segment->segment.version, length) : empty_string(length);
}

double rs_segment_start_frame(const rs_segment* segment) {
  return segment ? static_cast<double>(segment->segment.startFrame) : 0;
}

double rs_segment_end_frame(const rs_segment* segment) {
  return segment ? static_cast<double>(segment->segment.endFrame) : 0;
}

double rs_segment_fps(const rs_segment* segment) { return segment ? segment->segment.fps : 0; }

size_t rs_segment_rig_count(const rs_segment* segment) {
  return segment ? segment->segment.rigs.size() : 0;
}

const float* rs_segment_arena(const rs_segment* segment) {
  if (!segment) return nullptr;
  // An empty std::vector may have no storage; any non-NULL address serves for zero floats.
  static const float kNoFloats[1] = {0};
  return segment->segment.arena.empty() ? kNoFloats : segment->segment.arena.data();
}

size_t rs_segment_arena_count(const rs_segment* segment) {
  return segment ? segment->segment.arena.size() : 0;
}

size_t rs_segment_error_count(const rs_segment* segment) {
  return segment ? segment->segment.errors.size() : 0;
}

int32_t rs_segment_error_code(const rs_segment* segment, size_t error) {
  const rigstream::Error* e = segment_error_at(segment, error);
  return e ? code_of(e->code) : RS_INVALID_ARGUMENT;
}

const char* rs_segment_error_path(const rs_segment* segment, size_t error, size_t* length) {
  const rigstream::Error* e = segment_error_at(segment, error);
  return e ? string_out(e->path, length) : empty_string(length);
}

const char* rs_segment_error_message(const rs_segment* segment, size_t error, size_t* length) {
  const rigstream::Error* e = segment_error_at(segment, error);
  return e ? string_out(e->message, length) : empty_string(length);
}

const char* rs_segment_error_rig(const rs_segment* segment, size_t error, size_t* length) {
  if (!segment_error_at(segment, error)) return empty_string(length);
  return string_out(segment->segment.error_rig_ids[error], length);
}

const char* rs_rig_string(const rs_segment* segment, size_t rig, int32_t which, size_t* length) {
  const rigstream::Rig* r = rig_at(segment, rig);
  if (!r) return empty_string(length);
  switch (which) {
#define RS_X_STRING(index, name, upper) \
  case RS_STRING_##upper: return string_out(r->name, length);
    RIGSTREAM_RIG_STRINGS(RS_X_STRING)
#undef RS_X_STRING
    default: return empty_string(length);
  }
}

const double* rs_segment_rig_table(const rs_segment* segment) {
  return segment && !segment->rig_table.empty() ? segment->rig_table.data() : nullptr;
}

const char* rs_segment_rig_strings(const rs_segment* segment, size_t* length) {
  return segment ? string_out(segment->rig_strings, length) : empty_string(length);
}

double rs_rig_start_frame(const rs_segment* segment, size_t rig) {
  const rigstream::Rig* r = rig_at(segment, rig);
  return r ? static_cast<double>(r->startFrame) : 0;
}

double rs_rig_end_frame(const rs_segment* segment, size_t rig) {
  const rigstream::Rig* r = rig_at(segment, rig);
  return r ? static_cast<double>(r->endFrame) : 0;
}

uint32_t rs_rig_num(const rs_segment* segment, size_t rig, int32_t which) {
  const rigstream::Rig* r = rig_at(segment, rig);
  if (!r) return 0;
  switch (which) {
#define RS_X_NUM(index, name, upper) \
  case RS_##upper: return r->name;
    RIGSTREAM_RIG_NUMS(RS_X_NUM)
#undef RS_X_NUM
    default: return 0;
  }
}

size_t rs_rig_field_offset(const rs_segment* segment, size_t rig, int32_t field) {
  const rigstream::FieldRange* range = field_at(segment, rig, field);
  return range && range->count ? static_cast<size_t>(range->offset) : 0;
}

size_t rs_rig_field_count(const rs_segment* segment, size_t rig, int32_t field) {
  const rigstream::FieldRange* range = field_at(segment, rig, field);
  return range ? static_cast<size_t>(range->count) : 0;
}

uint32_t rs_rig_decoded_fields(const rs_segment* segment, size_t rig) {
  const rigstream::Rig* r = rig_at(segment, rig);
  return r ? r->decoded_fields : 0;
}

const float* rs_rig_field(const rs_segment* segment, size_t rig, int32_t field, size_t* count) {
  const rigstream::FieldRange* range = field_at(segment, rig, field);
  if (count) *count = range ? static_cast<size_t>(range->count) : 0;
  if (!range) return nullptr;
  return rs_segment_arena(segment) + (range->count ? range->offset : 0);
}

int32_t rs_rig_pose(const rs_segment* segment, size_t rig, double frame, float* positions,
                    float* world_rotations) {
  const rigstream::Rig* r = rig_at(segment, rig);
  if (!r || !positions || std::isnan(frame) || r->numRot != rigstream::pose::kJointCount ||
      rigstream::missing_fields(*r) != 0) {
    return RS_INVALID_ARGUMENT;
  }
  // Local frame index; +-inf clamp to the ends like any out-of-range frame.
  const double t = frame - static_cast<double>(r->startFrame);
  return pose_rig(segment->segment, *r, t, positions, world_rotations);
}

rs_metrics* rs_metrics_create(void) { return new (std::nothrow) rs_metrics{}; }

void rs_metrics_destroy(rs_metrics* metrics) { delete metrics; }

int32_t rs_metrics_set_option(rs_metrics* metrics, int32_t option, double value) {
  return guard_metrics_setter(metrics, [&] { return set_metrics_option(metrics, option, value); });
}

int32_t rs_metrics_set_team(rs_metrics* metrics, const char* rig_id, size_t id_length,
                            const char* team, size_t team_length) {
  return guard_metrics_setter(metrics, [&] { return set_metrics_team(metrics, rig_id, id_length, team, team_length); });
}

int32_t rs_metrics_set_ball_type(rs_metrics* metrics, const char* type, size_t length) {
  return guard_metrics_setter(metrics, [&] { return set_metrics_ball_type(metrics, type, length); });
}

int32_t rs_metrics_set_heatmap_bounds(rs_metrics* metrics, int32_t fixed, double min_x, double min_z,
                                      double max_x, double max_z) {
  return guard_metrics_setter(metrics, [&] {
    return set_metrics_heatmap_bounds(metrics, fixed != 0, min_x, min_z, max_x, max_z);
  });
}

int32_t rs_metrics_add(rs_metrics* metrics, const rs_segment* segment) {
  if (!metrics) return RS_INVALID_ARGUMENT;
  if (!segment) return metrics_fail(metrics, ErrorCode::invalid_argument, "", "rs_metrics_add: segment is NULL");
#if defined(__cpp_exceptions)
  try {
    return add_segment(metrics, segment->segment);
  } catch (const std::bad_alloc&) {
    return metrics_fail(metrics, ErrorCode::out_of_memory, "", "out of memory while adding a segment");
  }
#else
  return add_segment(metrics, segment->segment);
#endif
}

void rs_metrics_reset(rs_metrics* metrics) {
  if (!metrics) return;
  metrics->metrics.reset();
  metrics->last_error = rigstream::Error{};
}

const char* rs_metrics_json(rs_metrics* metrics, const char* heatmap_rig, size_t rig_length,
                            size_t* length) {
  if (!metrics) return empty_null(length);
  if (!heatmap_rig && rig_length != 0) {
    metrics_fail(metrics, ErrorCode::invalid_argument, "", "rs_metrics_json: heatmap_rig is NULL");
    return empty_null(length);
  }
#if defined(__cpp_exceptions)
  try {
    return metrics_json_into(metrics, heatmap_rig, rig_length, length);
  } catch (const std::bad_alloc&) {
    metrics_fail(metrics, ErrorCode::out_of_memory, "", "out of memory while writing the JSON");
    return empty_null(length);
  }
#else
  return metrics_json_into(metrics, heatmap_rig, rig_length, length);
#endif
}

const double* rs_metrics_speed_trace(const rs_metrics* metrics, const char* rig_id, size_t id_length,
                                     double* first_frame, size_t* count) {
  if (!first_frame || !count) return nullptr;
  *first_frame = 0;
  *count = 0;
  const long index = metrics_rig_index(metrics, rig_id, id_length);
  if (index < 0) return nullptr;
  const rigstream::SpeedTraceView trace = metrics->metrics.speed_trace(static_cast<size_t>(index));
  if (!trace.count) return nullptr;
  *first_frame = static_cast<double>(trace.first_frame);
  *count = trace.count;
  return trace.speeds;
}

const uint32_t* rs_metrics_heatmap(const rs_metrics* metrics, const char* rig_id, size_t id_length,
                                   double* geometry) {
  if (!geometry) return nullptr;
  std::fill(geometry, geometry + 8, 0.0);
  const long index = metrics_rig_index(metrics, rig_id, id_length);
  if (index < 0) return nullptr;
  const rigstream::HeatmapView v = metrics->metrics.heatmap(static_cast<size_t>(index));
  if (!v.frames || !v.nx || !v.nz) return nullptr;
  const double values[8] = {v.cell, v.min_x, v.min_z, static_cast<double>(v.nx), static_cast<double>(v.nz),
                            static_cast<double>(v.stride), static_cast<double>(v.outside), metrics->metrics.fps()};
  std::copy(values, values + 8, geometry);
  return v.frames;
}

size_t rs_metrics_rig_figures(const rs_metrics* metrics, double* out, size_t capacity) {
  if (!metrics) return 0;
  const rigstream::MotionMetrics& m = metrics->metrics;
  const double fps = m.fps() > 0 ? m.fps() : 1;
  return write_rows(m.rig_count(), RS_METRICS_RIG_FIGURE_COUNT, out, capacity, [&](size_t i, double* row) {
    const rigstream::RigMetrics& r = m.rig(i);
#define RS_X_FIGURE(index, value, js_name) row[index] = static_cast<double>(value);
    RIGSTREAM_METRICS_RIG_FIGURES(RS_X_FIGURE)
#undef RS_X_FIGURE
  });
}

size_t rs_metrics_team_figures(const rs_metrics* metrics, double* out, size_t capacity) {
  if (!metrics) return 0;
  const rigstream::MotionMetrics& m = metrics->metrics;
  return write_rows(m.team_count(), RS_METRICS_TEAM_FIGURE_COUNT, out, capacity, [&](size_t i, double* row) {
    const rigstream::TeamMetrics& t = m.team(i);
#define RS_X_FIGURE(index, value, js_name) row[index] = static_cast<double>(value);
    RIGSTREAM_METRICS_TEAM_FIGURES(RS_X_FIGURE)
#undef RS_X_FIGURE
  });
}

const char* rs_metrics_name(const rs_metrics* metrics, size_t index, int32_t which, size_t* length) {
  if (!metrics) return empty_string(length);
  const rigstream::MotionMetrics& m = metrics->metrics;
  const std::string* text = nullptr;
  if (which >= 0 && which <= 2 && index < m.rig_count()) {
    const rigstream::RigMetrics& r = m.rig(index);
    text = which == 0 ? &r.id : which == 1 ? &r.type : &r.team;
  } else if (which == 3 && index < m.team_count()) {
    text = &m.team(index).id;
  }
  return text ? string_out(*text, length) : empty_string(length);
}

int32_t rs_metrics_last_error_code(const rs_metrics* metrics) {
  return metrics ? code_of(metrics->last_error.code) : RS_INVALID_ARGUMENT;
}

const char* rs_metrics_last_error_path(const rs_metrics* metrics, size_t* length) {
  return metrics ? string_out(metrics->last_error.path, length) : empty_string(length);
}

const char* rs_metrics_last_error_message(const rs_metrics* metrics, size_t* length) {
  return metrics ? string_out(metrics->last_error.message, length) : empty_string(length);
}

}  // extern "C"
