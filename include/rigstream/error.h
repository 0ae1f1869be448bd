// rigstream/error.h — the one error enum of rigstream and its result type.
//
// Every failure the decoder can report is one of these codes. Codes are stable: the C ABI,
// the CLI and the npm package (RigDecodeError.code, as the name from error_code_name()) all
// use them, and tests assert them exactly. Nothing in the decoder throws.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "rigstream/codes.h"

namespace rigstream {

// The codes of RIGSTREAM_ERROR_CODES (rigstream/codes.h, where each one is explained).
enum class ErrorCode : int32_t {
#define RIGSTREAM_X_ENUMERATOR(value, name, upper) name = value,
  RIGSTREAM_ERROR_CODES(RIGSTREAM_X_ENUMERATOR)
#undef RIGSTREAM_X_ENUMERATOR
};

// Number of codes: they run from 0 (ok) to kErrorCodeCount - 1.
#define RIGSTREAM_X_COUNT(value, name, upper) +1
constexpr int32_t kErrorCodeCount = 0 RIGSTREAM_ERROR_CODES(RIGSTREAM_X_COUNT);
#undef RIGSTREAM_X_COUNT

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
