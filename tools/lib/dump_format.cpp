// JSON text writers: std::to_chars gives the shortest round-trip form of a float without
// locale or printf precision guesswork.
#include "dump_format.h"

#include "rigstream/metrics.h"

#include <charconv>
#include <cmath>

namespace rigstream {
namespace tools {

void append_json_string(std::string& out, std::string_view text) {
  rigstream::append_json_string(out, text);  // the core's writer (metrics.h)
}

namespace {

// Returns true when `value` was non-finite and has been written as a string.
template <class T>
bool append_non_finite(std::string& out, T value) {
  if (std::isnan(value)) {
    out += "\"NaN\"";
  } else if (std::isinf(value)) {
    out += value > 0 ? "\"Infinity\"" : "\"-Infinity\"";
  } else {
    return false;
  }
  return true;
}

template <class T>
void append_shortest(std::string& out, T value) {
  if (append_non_finite(out, value)) return;
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

}  // namespace

void append_json_float(std::string& out, float value) { append_shortest(out, value); }
void append_json_double(std::string& out, double value) { append_shortest(out, value); }

void append_json_int(std::string& out, int64_t value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

}  // namespace tools
}  // namespace rigstream
