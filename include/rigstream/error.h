// rigstream/error.h — the one error enum of rigstream and its result type.
//
// Every failure the decoder can report is one of these codes. Codes are stable: the C ABI,
// the CLI and the npm package (RigDecodeError.code, as the name from error_code_name()) all
// use them, and tests assert them exactly. Nothing in the decoder throws.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

namespace rigstream {

enum class ErrorCode : int32_t {
  ok = 0,
  // input as a whole
  input_too_large = 1,      // more bytes than Limits::max_input_bytes
  json_syntax = 2,          // not well-formed JSON (or not UTF-8)
  // segment structure
  missing_key = 3,          // a required key is absent
  wrong_type = 4,           // a key holds the wrong JSON type
  bad_value = 5,            // a value of the right type is out of its domain (negative count, ...)
  unsupported_version = 6,  // "version" is not 0.3.x
  bad_frame_range = 7,      // endFrame < startFrame, or a rig's range outside the header's
  count_mismatch = 8,       // a field's value count differs from what the JSON implies
  limit_exceeded = 9,       // a count exceeds a configured Limits cap
  // field payloads
  base64_invalid = 10,      // bad character, bad padding or bad length
  zfp_bad_magic = 11,       // stream lacks the zfp magic and no header-less parameters apply
  zfp_bad_header = 12,      // corrupt or unsupported zfp header field (type, dims, mode)
  zfp_truncated = 13,       // stream ends before its last block
  zfp_trailing_data = 14,   // bytes beyond the final 64-bit stream word
  out_of_memory = 15,       // allocation failed (after all limits passed)
  invalid_argument = 16,    // API misuse: null pointer, bad option
};

// Stable upper-snake-case name of a code ("ZFP_TRUNCATED"); "UNKNOWN" for values outside the enum.
const char* error_code_name(ErrorCode code) noexcept;

// An error: a code, the JSON path where it happened ("rigs[1].boneRot", "" for the whole input)
// and a sentence for people.
struct Error {
  ErrorCode code = ErrorCode::ok;
  std::string path;
  std::string message;

  // "rigs[1].boneRot: base64 has a bad character at offset 12" (or just the message without a path).
  std::string to_string() const;
};

// Either a value or an Error. Deliberately small: no exceptions, checked access by convention.
template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Error error) : error_(std::move(error)) {}  // NOLINT
  bool ok() const { return error_.code == ErrorCode::ok; }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return error_; }
  T& value() { return value_; }
  const T& value() const { return value_; }
  T take() { return std::move(value_); }

 private:
  T value_{};
  Error error_{};
};

inline Error make_error(ErrorCode code, std::string path, std::string message) {
  return Error{code, std::move(path), std::move(message)};
}

}  // namespace rigstream
