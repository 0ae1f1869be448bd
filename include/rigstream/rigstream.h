/* rigstream/rigstream.h — the C ABI of the rigstream decoder.
 *
 * A small, stable C interface over rigstream::decode_segment (include/rigstream/segment.h). It is
 * what the WebAssembly module exports (the npm package calls nothing else) and what C programs or
 * other language bindings link against natively.
 *
 * Conventions
 * - Status codes are int32_t values of rigstream::ErrorCode (include/rigstream/codes.h): 0 is
 *   success; rs_error_code_name() gives the stable upper-snake name ("ZFP_TRUNCATED").
 * - Objects are opaque handles: an rs_decoder holds options and the last error; an rs_segment
 *   holds one decoded segment. Every handle is freed by its own function; freeing NULL is a no-op.
 * - Strings are returned as a pointer plus a length (they are not NUL-terminated unless stated)
 *   and stay valid as long as the object that owns them is unchanged.
 * - Numbers that may exceed 32 bits (frame numbers, limits) cross the ABI as double: every integer
 *   up to 2^53 is exact, and WebAssembly hosts need no 64-bit integer support.
 * - Decoded floats of all rigs live in one arena per segment (rs_segment_arena); each rig field is
 *   an (offset, count) range of floats in it, so a host can view the data without copying.
 * - Safe for untrusted input: rs_decode() accepts arbitrary bytes; every count is checked against
 *   the decoder's limits before allocation. Accessors check their handle and indices and return
 *   0 / NULL / an empty string for out-of-range requests instead of reading outside an object.
 *   Handles themselves must be ones this library returned and not yet freed.
 * - Thread safety: distinct decoders may be used from distinct threads at the same time; one
 *   decoder, and the segments it returned, must not be used concurrently without locking
 *   (segments are read-only, so concurrent reads of one segment are fine).
 */
#ifndef RIGSTREAM_RIGSTREAM_H
#define RIGSTREAM_RIGSTREAM_H

#include <stddef.h>
#include <stdint.h>

#include "rigstream/codes.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Version of this ABI; bumped on any incompatible change of a declaration below. */
#define RS_ABI_VERSION 1

typedef struct rs_decoder rs_decoder;
typedef struct rs_segment rs_segment;
typedef struct rs_metrics rs_metrics;

/* The constants below are generated from the lists of rigstream/codes.h, the one place each is
 * written (the C++ enums and the JavaScript constants come from the same lists). */

/* Status codes: RS_OK = 0, RS_INPUT_TOO_LARGE = 1, ..., RS_ZFP_TRUNCATED = 13, ...,
 * RS_INVALID_ARGUMENT = 16 (the values of rigstream::ErrorCode; see codes.h for each one). */
#define RS_X_STATUS_(value, name, upper) RS_##upper = value,
enum { RIGSTREAM_ERROR_CODES(RS_X_STATUS_) };
#undef RS_X_STATUS_

/* The float fields of a rig, in arena order: RS_FIELD_LOC = 0, RS_FIELD_BONE_ROT = 1,
 * RS_FIELD_BONE_OFF = 2, RS_FIELD_BONE_LEN = 3. */
#define RS_X_FIELD_(index, name, upper) RS_FIELD_##upper = index,
enum { RIGSTREAM_FIELDS(RS_X_FIELD_) };
#undef RS_X_FIELD_

/* The mask of rs_decoder_set_fields naming every field (0xf). */
#define RS_X_FIELD_BIT_(index, name, upper) | (1u << (index))
#define RS_ALL_FIELDS (0u RIGSTREAM_FIELDS(RS_X_FIELD_BIT_))

/* A rig's strings: RS_STRING_ID = 0, RS_STRING_TYPE = 1, RS_STRING_NAME = 2. */
#define RS_X_STRING_(index, name, upper) RS_STRING_##upper = index,
enum { RIGSTREAM_RIG_STRINGS(RS_X_STRING_) };
#undef RS_X_STRING_

/* A rig's joint counts: RS_NUM_ROT = 0, RS_NUM_OFF = 1, RS_NUM_LEN = 2. */
#define RS_X_NUM_(index, name, upper) RS_##upper = index,
enum { RIGSTREAM_RIG_NUMS(RS_X_NUM_) };
#undef RS_X_NUM_

/* The resource caps of rigstream::Limits (limits.h), by index: RS_LIMIT_MAX_INPUT_BYTES = 0,
 * RS_LIMIT_MAX_RIGS, RS_LIMIT_MAX_FRAMES, RS_LIMIT_MAX_JOINTS, RS_LIMIT_MAX_VALUES_PER_FIELD,
 * RS_LIMIT_MAX_TOTAL_VALUES, RS_LIMIT_MAX_JSON_DEPTH = 6. */
#define RS_X_LIMIT_(index, member, js_name, upper, type, value) RS_LIMIT_##upper = index,
enum { RIGSTREAM_LIMITS(RS_X_LIMIT_) };
#undef RS_X_LIMIT_

/* The settable numeric options of rigstream::MetricsOptions: RS_METRICS_SMOOTHING_SECONDS = 0,
 * RS_METRICS_JOG_SPEED, ..., RS_METRICS_HEATMAP_CELL = 11 (see codes.h for each one). */
#define RS_X_METRICS_OPTION_(index, member, js_name, upper) RS_METRICS_##upper = index,
enum { RIGSTREAM_METRICS_OPTIONS(RS_X_METRICS_OPTION_) };
#undef RS_X_METRICS_OPTION_

/* How many doubles a rig row of rs_metrics_rig_figures, a team row of rs_metrics_team_figures,
 * holds (codes.h lists them). */
#define RS_X_COUNT_(index, value, js_name) +1
enum { RS_METRICS_RIG_FIGURE_COUNT = 0 RIGSTREAM_METRICS_RIG_FIGURES(RS_X_COUNT_),
       RS_METRICS_TEAM_FIGURE_COUNT = 0 RIGSTREAM_METRICS_TEAM_FIGURES(RS_X_COUNT_) };
#undef RS_X_COUNT_

/* ---- library ----------------------------------------------------------------------------- */

/* RS_ABI_VERSION of the compiled library (lets a host check that glue and module match). */
uint32_t rs_abi_version(void);

/* Stable name of a status code, NUL-terminated, static storage: "OK", "ZFP_TRUNCATED", ...;
 * "UNKNOWN" for a value that is not a code. Never NULL. */
const char* rs_error_code_name(int32_t code);

/* Allocates `size` bytes for a host to copy input into (WebAssembly hosts cannot reach memory
 * any other way). NULL when out of memory; size 0 returns a valid pointer to free. */
void* rs_alloc(size_t size);

/* Frees what rs_alloc returned; NULL is a no-op. */
void rs_free(void* pointer);

/* Bytes currently allocated from the C heap (malloc'ed and not freed), for leak tests; 0 when the
 * platform cannot tell. Not a fast call. */
double rs_heap_used(void);

/* ---- decoder ----------------------------------------------------------------------------- */

/* A decoder with default options (Limits{} and a strict version check). NULL when out of memory.
 * It keeps its JSON parser, input buffer, the compact text the parser reads and the
 * decoded-payload buffer between decodes (about 3 bytes per input byte of a segment, for inputs
 * up to 4 MiB), so decoding segment after segment does not allocate them each time. */
rs_decoder* rs_decoder_create(void);

/* Frees a decoder. Segments it returned stay valid (they own their data). NULL is a no-op. */
void rs_decoder_destroy(rs_decoder* decoder);

/* Sets one RS_LIMIT_* cap. `value` must be a non-negative integer that fits the cap: uint32 for
 * MAX_RIGS and MAX_JOINTS; at most 1024 for MAX_JSON_DEPTH (the JSON check recurses per level,
 * and deeper nesting could exhaust a WebAssembly host's stack); at most SIZE_MAX / sizeof(float)
 * (2^30 - 1 on wasm32) for the two value caps; at most 2^53 otherwise. Returns RS_OK, or
 * RS_INVALID_ARGUMENT (NULL decoder, unknown limit, bad value) leaving the option unchanged. */
int32_t rs_decoder_set_limit(rs_decoder* decoder, int32_t limit, double value);

/* The current value of one RS_LIMIT_* cap; -1 for a NULL decoder or an unknown limit. */
double rs_decoder_get_limit(const rs_decoder* decoder, int32_t limit);

/* strict != 0: only "0.3.x" versions decode (the default); 0: any version string is accepted.
 * Returns RS_OK, or RS_INVALID_ARGUMENT for a NULL decoder. */
int32_t rs_decoder_set_strict_version(rs_decoder* decoder, int32_t strict);

/* The fields the next decodes decode: bit (1 << RS_FIELD_*) per field; RS_ALL_FIELDS (the
 * default) for all. Fields left out skip base64 and zfp: their count is 0 and
 * rs_rig_decoded_fields() has their bit clear; every JSON check still applies to them, so a
 * document is rejected alike whatever is selected. 0 decodes no field (metadata only).
 * Returns RS_OK, or RS_INVALID_ARGUMENT (NULL decoder, a bit beyond the fields) leaving the
 * option unchanged. */
int32_t rs_decoder_set_fields(rs_decoder* decoder, uint32_t mask);

/* Keeps only the rigs whose RS_STRING_ID (which = RS_STRING_ID) or RS_STRING_TYPE string is one
 * of `names`: `length` bytes holding each name followed by a NUL byte ("p1\0p2\0"), so a name
 * containing NUL cannot be selected. A rig is kept when either list names it; when both lists
 * are empty (the default), every rig. NULL `names` with length 0 empties the list. Rigs left
 * out are validated as far as the JSON goes but not decoded and not in the segment.
 * Returns RS_OK, or RS_INVALID_ARGUMENT (NULL decoder, another `which`, NULL names with a
 * non-zero length, a last name without its NUL) leaving the option unchanged; RS_OUT_OF_MEMORY. */
int32_t rs_decoder_set_rigs(rs_decoder* decoder, int32_t which, const char* names, size_t length);

/* partial != 0: a rig whose own data is bad (docs/format.md, "Partial decodes") is left out of
 * the segment and reported by rs_segment_error_*, instead of failing the decode; 0 (the
 * default): the first error fails the decode. Returns RS_OK, or RS_INVALID_ARGUMENT for a NULL
 * decoder. */
int32_t rs_decoder_set_partial(rs_decoder* decoder, int32_t partial);

/* Decodes one rig JSON segment of `size` bytes (need not be NUL-terminated or padded).
 * On success stores a new segment in *out (free it with rs_segment_free) and returns RS_OK.
 * On failure stores NULL in *out (when `out` is not NULL), returns the status code, and records
 * it with its JSON path and message in the decoder (rs_last_error_*). A NULL decoder or `out`, or
 * NULL `data` with a non-zero size, give RS_INVALID_ARGUMENT. Safe for untrusted input. */
int32_t rs_decode(rs_decoder* decoder, const uint8_t* data, size_t size, rs_segment** out);

/* The input without a copy (WebAssembly hosts write their bytes once, straight into the memory
 * the parser reads): returns a buffer owned by the decoder with at least `capacity` writable
 * bytes, followed by the JSON parser's padding; write one segment's bytes into its start and call
 * rs_decode_input. The buffer is reused from decode to decode (inputs above 4 MiB get one that
 * rs_decode_input frees) and stays valid until the next rs_decoder_input_buffer, rs_decode or
 * rs_decode_input on this decoder, or its destruction. NULL for a NULL decoder or when out of
 * memory. */
uint8_t* rs_decoder_input_buffer(rs_decoder* decoder, size_t capacity);

/* Decodes the first `size` bytes of the buffer of the last rs_decoder_input_buffer where they
 * lie, as rs_decode would decode them (same results, errors and limits); its contents are
 * unspecified afterwards. RS_INVALID_ARGUMENT (recorded like every error) for a NULL `out`, no
 * buffer asked for since the last decode, or `size` above its capacity; NULL decoder likewise. */
int32_t rs_decode_input(rs_decoder* decoder, size_t size, rs_segment** out);

/* The status of the decoder's last rs_decode (RS_OK after a success); RS_INVALID_ARGUMENT for a
 * NULL decoder. */
int32_t rs_last_error_code(const rs_decoder* decoder);

/* The JSON path of the last error ("rigs[1].boneRot"; "" for the whole input or after a success),
 * as pointer + *length (length may be NULL). Valid until the next rs_decode on this decoder or
 * its destruction. A NULL decoder gives "". */
const char* rs_last_error_path(const rs_decoder* decoder, size_t* length);

/* The last error's sentence for people ("" after a success); same lifetime as the path. */
const char* rs_last_error_message(const rs_decoder* decoder, size_t* length);

/* ---- segment ----------------------------------------------------------------------------- */

/* Frees a segment and its arena; every pointer obtained from it becomes invalid. NULL is a no-op. */
void rs_segment_free(rs_segment* segment);

/* The segment's "version" string (pointer + *length). "" for NULL. */
const char* rs_segment_version(const rs_segment* segment, size_t* length);

/* The header's inclusive frame range and frame rate; 0 for NULL. */
double rs_segment_start_frame(const rs_segment* segment);
double rs_segment_end_frame(const rs_segment* segment);
double rs_segment_fps(const rs_segment* segment);

/* Number of rigs; 0 for NULL. Rig indices below run from 0 to this minus 1. */
size_t rs_segment_rig_count(const rs_segment* segment);

/* The float arena holding every rig's fields, and its length in floats. The pointer is never
 * NULL for a valid segment (an empty arena still has an address); NULL for a NULL segment. */
const float* rs_segment_arena(const rs_segment* segment);
size_t rs_segment_arena_count(const rs_segment* segment);

/* Rig errors of a partial decode (rs_decoder_set_partial): how many rigs were left out (0 after
 * a strict decode, and for NULL), and for each, in rig order, its status code, JSON path
 * ("rigs[1].boneRot") and sentence as pointer + *length. Code RS_INVALID_ARGUMENT and ""
 * for a bad handle or index. */
size_t rs_segment_error_count(const rs_segment* segment);
int32_t rs_segment_error_code(const rs_segment* segment, size_t error);
const char* rs_segment_error_path(const rs_segment* segment, size_t error, size_t* length);
const char* rs_segment_error_message(const rs_segment* segment, size_t error, size_t* length);
/* The id of that error's rig as the JSON gave it ("" when it had none, and for a bad handle or
 * index), as pointer + *length. */
const char* rs_segment_error_rig(const rs_segment* segment, size_t error, size_t* length);

/* One of a rig's RS_STRING_* strings (pointer + *length); "" for a bad handle, index or kind. */
const char* rs_rig_string(const rs_segment* segment, size_t rig, int32_t which, size_t* length);

/* The rig's inclusive frame range (the header's unless the rig overrides it); 0 when out of range. */
double rs_rig_start_frame(const rs_segment* segment, size_t rig);
double rs_rig_end_frame(const rs_segment* segment, size_t rig);

/* One of the rig's RS_NUM_* joint counts; 0 when out of range. */
uint32_t rs_rig_num(const rs_segment* segment, size_t rig, int32_t which);

/* The range of an RS_FIELD_* field inside the arena, in floats (not bytes). count is 0 for an
 * absent field (and for a bad handle, index or field); offset + count <= rs_segment_arena_count. */
size_t rs_rig_field_offset(const rs_segment* segment, size_t rig, int32_t field);
size_t rs_rig_field_count(const rs_segment* segment, size_t rig, int32_t field);

/* Bit (1 << RS_FIELD_*) set for each field of the rig that was decoded (rs_decoder_set_fields),
 * even when it holds no values; a clear bit means not decoded, and its count reads 0. 0 when out
 * of range. */
uint32_t rs_rig_decoded_fields(const rs_segment* segment, size_t rig);

/* Pointer to the first float of a field (rs_segment_arena + offset), with *count (may be NULL)
 * set to its length; for an absent field a valid pointer with count 0; NULL and 0 when out of
 * range. */
const float* rs_rig_field(const rs_segment* segment, size_t rig, int32_t field, size_t* count);

/* ---- every rig at once -------------------------------------------------------------------- */

/* The columns of a row of rs_segment_rig_table, each a double: what rs_rig_start_frame,
 * rs_rig_end_frame, rs_rig_num (a column per RS_NUM_*: RS_RIG_COLUMN_NUMS + RS_NUM_ROT, ...),
 * rs_rig_decoded_fields, rs_rig_field_offset and rs_rig_field_count (a column per RS_FIELD_*)
 * return, then the length in UTF-16 code units of each RS_STRING_* string. */
#define RS_X_ONE_(index, name, upper) +1
enum {
  RS_RIG_COLUMN_START_FRAME = 0,
  RS_RIG_COLUMN_END_FRAME = 1,
  RS_RIG_COLUMN_NUMS = 2,
  RS_RIG_COLUMN_DECODED_FIELDS = RS_RIG_COLUMN_NUMS RIGSTREAM_RIG_NUMS(RS_X_ONE_),
  RS_RIG_COLUMN_FIELD_OFFSETS = RS_RIG_COLUMN_DECODED_FIELDS + 1,
  RS_RIG_COLUMN_FIELD_COUNTS = RS_RIG_COLUMN_FIELD_OFFSETS RIGSTREAM_FIELDS(RS_X_ONE_),
  RS_RIG_COLUMN_STRING_LENGTHS = RS_RIG_COLUMN_FIELD_COUNTS RIGSTREAM_FIELDS(RS_X_ONE_),
  RS_RIG_COLUMNS = RS_RIG_COLUMN_STRING_LENGTHS RIGSTREAM_RIG_STRINGS(RS_X_ONE_)
};
#undef RS_X_ONE_

/* Every rig's metadata in one call, for hosts that pay per call (a WebAssembly host reads this
 * instead of some twenty accessor calls per rig): rs_segment_rig_count rows of RS_RIG_COLUMNS
 * doubles, rig i's row at table + i * RS_RIG_COLUMNS. Made with the segment and owned by it
 * (valid until rs_segment_free; reading it allocates nothing). NULL for a NULL segment or one
 * without rigs. */
const double* rs_segment_rig_table(const rs_segment* segment);

/* Every rig's RS_STRING_* strings, rig after rig and in RS_STRING_* order within a rig, as one
 * UTF-8 text (pointer + *length, length may be NULL; the strings are valid UTF-8): decoded to
 * UTF-16, the string lengths of rs_segment_rig_table cut it into the strings. Same lifetime as the
 * table. "" for a NULL segment. */
const char* rs_segment_rig_strings(const rs_segment* segment, size_t* length);

/* ---- pose (humanoids) --------------------------------------------------------------------- */

/* Poses a humanoid rig (numRot == 20) at an absolute, possibly fractional `frame`, clamped to the
 * rig's range, with the maths of include/rigstream/pose.h (docs/skeleton.md): the
 * rig's fields are sampled (linear for loc and offsets, slerp on the shorter arc for rotations),
 * then forward kinematics writes the 20 joints' world positions (60 floats, x,y,z in seed order)
 * to `positions` and, when `world_rotations` is not NULL, their world rotations (80 floats,
 * x,y,z,w, normalised). The first 4 boneOff entries are used when numOff >= 4 and the first 20
 * lengths when numLen >= 20; otherwise the model's defaults. Returns RS_OK, or
 * RS_INVALID_ARGUMENT (NULL segment or positions, bad rig index, NaN frame, numRot != 20, a
 * field with values that was not decoded: rs_decoder_set_fields), writing nothing. */
int32_t rs_rig_pose(const rs_segment* segment, size_t rig, double frame, float* positions,
                    float* world_rotations);

/* ---- motion metrics (docs/metrics.md) ---------------------------------------------------- */

/* An empty rigstream::MotionMetrics with default options. NULL when out of memory. It holds no
 * reference to any segment: each rs_metrics_add reads the segment's arena in place, during the
 * call only. */
rs_metrics* rs_metrics_create(void);

/* Frees a metrics object and every string it returned. NULL is a no-op. */
void rs_metrics_destroy(rs_metrics* metrics);

/* Sets one RS_METRICS_* option to a finite `value`. Only before the first rs_metrics_add or
 * after rs_metrics_reset (figures are never mixed from two settings). The options as a whole
 * (e.g. increasing band speeds) are checked by the next rs_metrics_add, so they may be set in
 * any order. Returns RS_OK, or RS_INVALID_ARGUMENT (NULL metrics, unknown option, non-finite
 * value, frames already fed), recorded in rs_metrics_last_error_* and leaving the option as it
 * was. */
int32_t rs_metrics_set_option(rs_metrics* metrics, int32_t option, double value);

/* Puts the rig `rig_id` (UTF-8, `id_length` bytes) in team `team` (`team_length` bytes; an empty
 * team: in no team), overriding the default (the id's prefix before its last '-'). Setting the
 * same rig again replaces its entry. Same rule as rs_metrics_set_option: only before the first
 * rs_metrics_add or after rs_metrics_reset. Returns RS_OK, or RS_INVALID_ARGUMENT (NULL metrics,
 * NULL string with a non-zero length, an empty rig id, ids or teams over 256 bytes, more than
 * 4096 entries, frames already fed). */
int32_t rs_metrics_set_team(rs_metrics* metrics, const char* rig_id, size_t id_length,
                            const char* team, size_t team_length);

/* Rigs whose `type` is `type` (UTF-8, `length` bytes, 1..256) are balls (default "ball"). Same
 * rule and errors as rs_metrics_set_team. */
int32_t rs_metrics_set_ball_type(rs_metrics* metrics, const char* type, size_t length);

/* Heatmaps count only x in [min_x, max_x) and z in [min_z, max_z) (a pitch), with frames outside
 * counted apart; `fixed` 0 returns to the default (the bounding box of the data, grown on demand)
 * and ignores the bounds. The bounds must be finite with min < max and at most 2^20 cells of
 * RS_METRICS_HEATMAP_CELL (checked by the next rs_metrics_add). Same rule and errors as
 * rs_metrics_set_option. */
int32_t rs_metrics_set_heatmap_bounds(rs_metrics* metrics, int32_t fixed, double min_x, double min_z,
                                      double max_x, double max_z);

/* Feeds a decoded segment's frames, in frame order (MotionMetrics::add): a rig's frames at or
 * before the last one fed for it are ignored, so overlapping segments never count twice.
 * Returns RS_OK, or, changing nothing: RS_INVALID_ARGUMENT (NULL metrics or segment, options
 * that make no sense, a segment with another fps than the first), RS_BAD_FRAME_RANGE (every
 * frame of the segment is at or before the last frame fed: out of order or fed twice),
 * RS_OUT_OF_MEMORY. The error is recorded in rs_metrics_last_error_*. */
int32_t rs_metrics_add(rs_metrics* metrics, const rs_segment* segment);

/* Forgets every frame and rig; options stay. NULL is a no-op. */
void rs_metrics_reset(rs_metrics* metrics);

/* The figures as JSON (rigstream::metrics_json: the very bytes `rigstream metrics` prints), as
 * pointer + *length (length may be NULL); NUL-terminated. `heatmap_rig` (UTF-8, `rig_length`
 * bytes) names the rig whose heatmap is added, NULL for none. Valid until the next call on this
 * object or its destruction. NULL (and length 0) for a NULL metrics, NULL `heatmap_rig` with a
 * non-zero length (RS_INVALID_ARGUMENT) or a rig not seen yet (RS_BAD_VALUE), recorded in
 * rs_metrics_last_error_*. */
const char* rs_metrics_json(rs_metrics* metrics, const char* heatmap_rig, size_t rig_length,
                            size_t* length);

/* The smoothed speed (m/s, doubles) of rig `rig_id` (UTF-8, `id_length` bytes) at each of its
 * frames in the last rs_metrics_add: *count values from frame *first_frame, NaN where it had no
 * accepted sample (MotionMetrics::speed_trace). Valid until the next rs_metrics_add or
 * rs_metrics_reset. NULL with *count 0 for a NULL metrics or string, or a rig not in the last
 * segment (no error: a rig may simply be absent). first_frame and count must not be NULL. */
const double* rs_metrics_speed_trace(const rs_metrics* metrics, const char* rig_id, size_t id_length,
                                     double* first_frame, size_t* count);

/* Rig `rig_id`'s heatmap (MotionMetrics::heatmap, docs/metrics.md) as frame counts, without
 * JSON: row j of the *nz rows (along z) starts at counts + j * stride and holds nx cells. Writes 8
 * doubles to `geometry`: cell, min_x, min_z, nx, nz, stride, frames outside fixed bounds, fps
 * (seconds per cell = count / fps, as rs_metrics_json prints them). Valid until the next
 * rs_metrics_add or rs_metrics_reset. NULL (geometry zeroed) for a NULL metrics or string, an
 * unknown rig, an empty heatmap or heatmaps off; geometry must not be NULL. */
const uint32_t* rs_metrics_heatmap(const rs_metrics* metrics, const char* rig_id, size_t id_length,
                                   double* geometry);

/* The figures of every rig (in order of first appearance) as numbers, without JSON: row i of
 * RS_METRICS_RIG_FIGURE_COUNT doubles at out[i * RS_METRICS_RIG_FIGURE_COUNT], the figures of
 * RIGSTREAM_METRICS_RIG_FIGURES (codes.h), the same doubles rs_metrics_json prints. Writes the
 * rows that fit in `capacity` doubles and returns the number of rigs (call with capacity 0 to
 * size the buffer). 0 for a NULL metrics; `out` may be NULL only with capacity 0. */
size_t rs_metrics_rig_figures(const rs_metrics* metrics, double* out, size_t capacity);

/* The same for teams (RS_METRICS_TEAM_FIGURE_COUNT doubles a row, RIGSTREAM_METRICS_TEAM_FIGURES). */
size_t rs_metrics_team_figures(const rs_metrics* metrics, double* out, size_t capacity);

/* Rig `index`'s id, type or team ("" for none) — `which` 0, 1, 2 — or team `index`'s id
 * (`which` 3), as pointer + *length (length may be NULL); valid until the next rs_metrics_add,
 * rs_metrics_reset or destruction. "" for a NULL metrics, an index out of range or another
 * `which`. */
const char* rs_metrics_name(const rs_metrics* metrics, size_t index, int32_t which, size_t* length);

/* The status of the last rs_metrics_set_option, rs_metrics_add or rs_metrics_json (RS_OK after a
 * success); RS_INVALID_ARGUMENT for a NULL metrics. */
int32_t rs_metrics_last_error_code(const rs_metrics* metrics);

/* The last error's JSON path ("header.fps", "" when none) and sentence, as pointer + *length
 * (length may be NULL); valid until the next call on this object. "" for a NULL metrics. */
const char* rs_metrics_last_error_path(const rs_metrics* metrics, size_t* length);
const char* rs_metrics_last_error_message(const rs_metrics* metrics, size_t* length);

#ifdef __cplusplus
}  /* extern "C" */
#endif

#endif /* RIGSTREAM_RIGSTREAM_H */
