// Names and text forms of rigstream errors (include/rigstream/error.h).
#include "rigstream/error.h"

namespace rigstream {

const char* error_code_name(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::ok: return "OK";
    case ErrorCode::input_too_large: return "INPUT_TOO_LARGE";
    case ErrorCode::json_syntax: return "JSON_SYNTAX";
    case ErrorCode::missing_key: return "MISSING_KEY";
    case ErrorCode::wrong_type: return "WRONG_TYPE";
    case ErrorCode::bad_value: return "BAD_VALUE";
    case ErrorCode::unsupported_version: return "UNSUPPORTED_VERSION";
    case ErrorCode::bad_frame_range: return "BAD_FRAME_RANGE";
    case ErrorCode::count_mismatch: return "COUNT_MISMATCH";
    case ErrorCode::limit_exceeded: return "LIMIT_EXCEEDED";
    case ErrorCode::base64_invalid: return "BASE64_INVALID";
    case ErrorCode::zfp_bad_magic: return "ZFP_BAD_MAGIC";
    case ErrorCode::zfp_bad_header: return "ZFP_BAD_HEADER";
    case ErrorCode::zfp_truncated: return "ZFP_TRUNCATED";
    case ErrorCode::zfp_trailing_data: return "ZFP_TRAILING_DATA";
    case ErrorCode::out_of_memory: return "OUT_OF_MEMORY";
    case ErrorCode::invalid_argument: return "INVALID_ARGUMENT";
  }
  // Values cast from integers outside the enum (the C ABI passes plain int32).
  return "UNKNOWN";
}

std::string Error::to_string() const {
  if (path.empty()) return message;
  std::string text;
  text.reserve(path.size() + 2 + message.size());
  text += path;
  text += ": ";
  text += message;
  return text;
}

}  // namespace rigstream
