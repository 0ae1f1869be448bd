// Names and text forms of rigstream errors (include/rigstream/error.h).
#include "rigstream/error.h"

namespace rigstream {

namespace {

// Codes run 0, 1, 2, ... in list order, so that a value indexes the JavaScript ERROR_CODES array
// and kErrorCodeCount bounds them.
constexpr bool codes_are_consecutive() {
  int32_t next = 0;
  bool consecutive = true;
#define RIGSTREAM_X_CHECK(value, name, upper) consecutive = consecutive && (value) == next++;
  RIGSTREAM_ERROR_CODES(RIGSTREAM_X_CHECK)
#undef RIGSTREAM_X_CHECK
  return consecutive && next == kErrorCodeCount;
}
static_assert(codes_are_consecutive(), "RIGSTREAM_ERROR_CODES must number its codes 0, 1, 2, ...");

}  // namespace

const char* error_code_name(ErrorCode code) noexcept {
  switch (code) {
#define RIGSTREAM_X_NAME(value, name, upper) \
  case ErrorCode::name: return #upper;
    RIGSTREAM_ERROR_CODES(RIGSTREAM_X_NAME)
#undef RIGSTREAM_X_NAME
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
