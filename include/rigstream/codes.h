/* rigstream/codes.h — the one list of each set of constants that crosses the C++/JavaScript
 * boundary: error codes, limits, rig fields, rig strings, joint counts and metrics options.
 *
 * Each list is an X-macro: RIGSTREAM_ERROR_CODES(X) expands X(...) once per entry. Everything
 * else is derived from these lists and never retyped: rigstream::ErrorCode and error_code_name()
 * (error.h), rigstream::Limits (limits.h), rigstream::Field (segment.h), the RS_* enums of the C
 * ABI (rigstream.h) and the JavaScript module printed by tools/gen/js_constants.cpp. So adding
 * or renumbering an entry here changes all of them at once; values are stable, never reuse one.
 *
 * Plain C preprocessor only (rigstream.h is a C header): comments are block comments, which
 * survive the line continuations of a macro body. */
#ifndef RIGSTREAM_CODES_H
#define RIGSTREAM_CODES_H

/* Error codes: X(value, name, NAME) — the C++ enumerator of rigstream::ErrorCode, the upper-snake
 * name of error_code_name() (and RS_NAME in the C ABI). Values are consecutive from 0. */
#define RIGSTREAM_ERROR_CODES(X)                                                                  \
  X(0, ok, OK)                                                                                    \
  /* input as a whole */                                                                          \
  X(1, input_too_large, INPUT_TOO_LARGE)         /* more bytes than Limits::max_input_bytes */    \
  X(2, json_syntax, JSON_SYNTAX)                 /* not well-formed JSON (or not UTF-8) */        \
  /* segment structure */                                                                         \
  X(3, missing_key, MISSING_KEY)                 /* a required key is absent */                   \
  X(4, wrong_type, WRONG_TYPE)                   /* a key holds the wrong JSON type */            \
  X(5, bad_value, BAD_VALUE)                     /* a value of the right type is out of its       \
                                                    domain (negative count, ...) */               \
  X(6, unsupported_version, UNSUPPORTED_VERSION) /* "version" is not 0.3.x */                     \
  X(7, bad_frame_range, BAD_FRAME_RANGE)         /* endFrame < startFrame, or a rig's range       \
                                                    outside the header's */                       \
  X(8, count_mismatch, COUNT_MISMATCH)           /* a field's value count differs from what the   \
                                                    JSON implies */                               \
  X(9, limit_exceeded, LIMIT_EXCEEDED)           /* a count exceeds a configured Limits cap */    \
  /* field payloads */                                                                            \
  X(10, base64_invalid, BASE64_INVALID)          /* bad character, bad padding or bad length */   \
  X(11, zfp_bad_magic, ZFP_BAD_MAGIC)            /* stream lacks the zfp magic and no             \
                                                    header-less parameters apply */               \
  X(12, zfp_bad_header, ZFP_BAD_HEADER)          /* corrupt or unsupported zfp header field       \
                                                    (type, dims, mode) */                         \
  X(13, zfp_truncated, ZFP_TRUNCATED)            /* stream ends before its last block */          \
  X(14, zfp_trailing_data, ZFP_TRAILING_DATA)    /* bytes beyond the final 64-bit stream word */  \
  X(15, out_of_memory, OUT_OF_MEMORY)            /* allocation failed (after all limits passed) */\
  X(16, invalid_argument, INVALID_ARGUMENT)      /* API misuse: null pointer, bad option */

/* Resource caps: X(index, member, jsName, NAME, type, default) — the index of RS_LIMIT_NAME in
 * the C ABI, the rigstream::Limits member, the key of the npm package's `limits` option, the
 * member's type and its default. Defaults suit a live sports feed (23 rigs, a few seconds per
 * segment) with generous headroom. */
#define RIGSTREAM_LIMITS(X)                                                                       \
  X(0, max_input_bytes, maxInputBytes, MAX_INPUT_BYTES, uint64_t, 256ull << 20)                   \
      /* whole segment JSON */                                                                    \
  X(1, max_rigs, maxRigs, MAX_RIGS, uint32_t, 100000)                                             \
      /* rigs in one segment */                                                                   \
  X(2, max_frames, maxFrames, MAX_FRAMES, uint64_t, 1ull << 20)                                   \
      /* frames in one segment (about 9.7 h at 30 fps) */                                         \
  X(3, max_joints, maxJoints, MAX_JOINTS, uint32_t, 1024)                                         \
      /* numRot, numOff, numLen each */                                                           \
  X(4, max_values_per_field, maxValuesPerField, MAX_VALUES_PER_FIELD, uint64_t, 64ull << 20)      \
      /* decoded floats in one field */                                                           \
  X(5, max_total_values, maxTotalValues, MAX_TOTAL_VALUES, uint64_t, 128ull << 20)                \
      /* decoded floats in one segment (512 MiB) */                                               \
  X(6, max_json_depth, maxJsonDepth, MAX_JSON_DEPTH, uint32_t, 64)                                \
      /* nesting of objects/arrays (root object = 1) */

/* A rig's float fields in arena order: X(index, name, NAME) — rigstream::Field::name (also the
 * JSON key), RS_FIELD_NAME. */
#define RIGSTREAM_FIELDS(X) \
  X(0, loc, LOC)            \
  X(1, boneRot, BONE_ROT)   \
  X(2, boneOff, BONE_OFF)   \
  X(3, boneLen, BONE_LEN)

/* A rig's strings: X(index, name, NAME) — the rigstream::Rig member (also the JSON key),
 * RS_STRING_NAME. */
#define RIGSTREAM_RIG_STRINGS(X) \
  X(0, id, ID)                   \
  X(1, type, TYPE)               \
  X(2, name, NAME)

/* A rig's joint counts: X(index, name, NAME) — the rigstream::Rig member (also the JSON key),
 * RS_NAME. */
#define RIGSTREAM_RIG_NUMS(X) \
  X(0, numRot, NUM_ROT)       \
  X(1, numOff, NUM_OFF)       \
  X(2, numLen, NUM_LEN)

/* The numeric options of rigstream::MetricsOptions (metrics.h) a host may set through
 * rs_metrics_set_option: X(index, member, jsName, NAME) — the MetricsOptions member (an lvalue
 * expression of it), the key of the npm package's createMetrics() options, RS_METRICS_NAME.
 * Team assignments, the ball type and fixed heatmap bounds are not settable this way. */
#define RIGSTREAM_METRICS_OPTIONS(X)                                                              \
  X(0, smoothing_seconds, smoothingSeconds, SMOOTHING_SECONDS) /* speed window, seconds */        \
  X(1, band_edges[0], jogSpeed, JOG_SPEED)                     /* walk < this <= jog, m/s */      \
  X(2, band_edges[1], runSpeed, RUN_SPEED)                     /* jog < this <= run */            \
  X(3, band_edges[2], sprintBandSpeed, SPRINT_BAND_SPEED)      /* run < this <= sprint band */    \
  X(4, sprint_speed, sprintSpeed, SPRINT_SPEED)                /* a sprint is speed >= this ... */\
  X(5, sprint_min_seconds, sprintMinSeconds, SPRINT_MIN_SECONDS) /* ... held this long */         \
  X(6, accel_threshold, accelThreshold, ACCEL_THRESHOLD)       /* m/s^2 */                        \
  X(7, accel_min_seconds, accelMinSeconds, ACCEL_MIN_SECONDS)                                     \
  X(8, max_person_speed, maxPersonSpeed, MAX_PERSON_SPEED)     /* faster steps are glitches */    \
  X(9, max_ball_speed, maxBallSpeed, MAX_BALL_SPEED)                                              \
  X(10, possession_radius, possessionRadius, POSSESSION_RADIUS) /* metres */                      \
  X(11, heatmap_cell, heatmapCell, HEATMAP_CELL)               /* metres */

/* The numeric figures of one rig as rs_metrics_rig_figures writes them, a row per rig:
 * X(index, value, jsName) — `value` an expression of `const rigstream::RigMetrics& r` and
 * `double fps`, the key of the npm package's metrics.figures() rows (the names of the metrics
 * JSON; the four bands by band name). Figures a rig does not have are -1 (lastFrame before any
 * sample, nearestRig of a player or of a ball with no player) or 0. */
#define RIGSTREAM_METRICS_RIG_FIGURES(X)                                                          \
  X(0, r.distance, distance)                                                                      \
  X(1, r.speed, speed)                                                                            \
  X(2, r.top_speed, topSpeed)                                                                     \
  X(3, r.sprints, sprints)                                                                        \
  X(4, r.band_distance[0], walk)                                                                  \
  X(5, r.band_distance[1], jog)                                                                   \
  X(6, r.band_distance[2], run)                                                                   \
  X(7, r.band_distance[3], sprint)                                                                \
  X(8, r.accelerations, accelerations)                                                            \
  X(9, r.decelerations, decelerations)                                                            \
  X(10, static_cast<double>(r.frames) / fps, seconds)                                             \
  X(11, static_cast<double>(r.glitches), glitches)                                                \
  X(12, r.frames ? static_cast<double>(r.last_frame) : -1.0, lastFrame)                           \
  X(13, r.x, x)                                                                                   \
  X(14, r.z, z)                                                                                   \
  X(15, r.possession_seconds, possessionSeconds)                                                  \
  X(16, static_cast<double>(r.nearest_rig), nearestRig)                                           \
  X(17, r.nearest_rig < 0 ? 0.0 : r.nearest_distance, nearestDistance)

/* The numeric figures of one team as rs_metrics_team_figures writes them: X(index, value,
 * jsName), `value` an expression of `const rigstream::TeamMetrics& t`. */
#define RIGSTREAM_METRICS_TEAM_FIGURES(X) \
  X(0, t.players, players)                \
  X(1, t.centroid[0], centroidX)          \
  X(2, t.centroid[1], centroidZ)          \
  X(3, t.width, width)                    \
  X(4, t.depth, depth)                    \
  X(5, t.mean_distance, meanDistance)     \
  X(6, t.average_width, averageWidth)     \
  X(7, t.average_depth, averageDepth)     \
  X(8, t.average_mean_distance, averageMeanDistance)

#endif /* RIGSTREAM_CODES_H */
