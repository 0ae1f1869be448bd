// tools/lib/dump_format.h — small JSON text writers shared by the segment encoder and `dump`.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace rigstream {
namespace tools {

// Appends `text` as a JSON string literal: quote, backslash and control characters (< 0x20)
// escaped, every other byte (UTF-8 included) copied unchanged.
void append_json_string(std::string& out, std::string_view text);

// Appends the shortest decimal text that parses back to exactly `value` as a float32 ("-0" for
// negative zero). Non-finite values, which JSON cannot hold, become the strings "NaN",
// "Infinity" and "-Infinity".
void append_json_float(std::string& out, float value);

// Appends the shortest decimal text that parses back to exactly `value` as a double; non-finite
// values as append_json_float does.
void append_json_double(std::string& out, double value);

void append_json_int(std::string& out, int64_t value);

}  // namespace tools
}  // namespace rigstream
