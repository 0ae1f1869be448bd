// Base64 (RFC 4648 section 4, standard alphabet, '=' padding) for rigstream field payloads.
//
// Decoding rules (docs/format.md): the length must be a multiple of 4; '=' may appear only as the
// last one or two characters; no whitespace or other characters; the unused low bits of the last
// data character must be zero (canonical encoding), so each byte string has exactly one text.
#include "rigstream/base64.h"

#include <array>
#include <cstdio>

namespace rigstream {
namespace base64 {
namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

// Bit 24 marks a character outside the alphabet; OR-ing four lookups keeps it visible.
constexpr uint32_t kInvalid = 1u << 24;

// One table per position in a 4-character group, each holding the 6-bit value already shifted to
// its place in the 24-bit group, so a group decodes with four loads and three ORs.
struct Tables {
  std::array<uint32_t, 256> at[4];
};

constexpr Tables make_tables() {
  Tables t{};
  for (int pos = 0; pos < 4; ++pos)
    for (int c = 0; c < 256; ++c) t.at[pos][c] = kInvalid;
  for (uint32_t v = 0; v < 64; ++v) {
    const auto c = static_cast<unsigned char>(kAlphabet[v]);
    t.at[0][c] = v << 18;
    t.at[1][c] = v << 12;
    t.at[2][c] = v << 6;
    t.at[3][c] = v;
  }
  return t;
}

constexpr Tables kTables = make_tables();

inline uint32_t group_value(const unsigned char* s) {
  return kTables.at[0][s[0]] | kTables.at[1][s[1]] | kTables.at[2][s[2]] | kTables.at[3][s[3]];
}

inline bool in_alphabet(unsigned char c) { return kTables.at[0][c] != kInvalid; }

Error bad_character(const char* text, size_t offset) {
  const auto c = static_cast<unsigned char>(text[offset]);
  char buffer[112];
  if (c == '=') {
    std::snprintf(buffer, sizeof buffer,
                  "base64 has padding '=' at offset %zu; '=' may only end the text", offset);
  } else if (c >= 0x20 && c < 0x7f) {
    std::snprintf(buffer, sizeof buffer, "base64 has a bad character '%c' at offset %zu",
                  static_cast<char>(c), offset);
  } else {
    std::snprintf(buffer, sizeof buffer, "base64 has a bad byte 0x%02x at offset %zu",
                  static_cast<unsigned>(c), offset);
  }
  return make_error(ErrorCode::base64_invalid, "", buffer);
}

// The first character of the group at `group_start` (length `count`) outside the alphabet.
size_t first_bad_offset(const char* text, size_t group_start, size_t count) {
  for (size_t i = 0; i < count; ++i)
    if (!in_alphabet(static_cast<unsigned char>(text[group_start + i]))) return group_start + i;
  return group_start;  // not reached for a group that failed
}

size_t padding_count(const char* text, size_t size) {
  if (size < 4 || text[size - 1] != '=') return 0;
  return text[size - 2] == '=' ? 2 : 1;
}

Error nonzero_trailing_bits(size_t offset) {
  char buffer[120];
  std::snprintf(buffer, sizeof buffer,
                "base64 character at offset %zu has non-zero unused bits (not canonical base64)",
                offset);
  return make_error(ErrorCode::base64_invalid, "", buffer);
}

// The final group: 4 data characters, or 3 / 2 followed by one / two '='.
Error decode_last_group(const char* text, size_t start, size_t pad, uint8_t* out) {
  const auto* s = reinterpret_cast<const unsigned char*>(text + start);
  const size_t data_chars = 4 - pad;
  uint32_t v = 0;
  for (size_t i = 0; i < data_chars; ++i) v |= kTables.at[i][s[i]];
  if (v & kInvalid) return bad_character(text, first_bad_offset(text, start, data_chars));
  out[0] = static_cast<uint8_t>(v >> 16);
  if (pad == 2) {
    if (v & 0xffffu) return nonzero_trailing_bits(start + 1);
    return {};
  }
  out[1] = static_cast<uint8_t>(v >> 8);
  if (pad == 1) {
    if (v & 0xffu) return nonzero_trailing_bits(start + 2);
    return {};
  }
  out[2] = static_cast<uint8_t>(v);
  return {};
}

}  // namespace

size_t decoded_size(const char* text, size_t size) noexcept {
  if (size % 4 != 0) return 0;
  return size / 4 * 3 - padding_count(text, size);
}

size_t size_without_trailing_nuls(const char* text, size_t size) noexcept {
  while (size > 0 && text[size - 1] == '\0') --size;
  return size;
}

namespace {

Error bad_length(size_t size) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "base64 length %zu is not a multiple of 4", size);
  return make_error(ErrorCode::base64_invalid, "", buffer);
}

// Decodes a non-empty text whose length is a multiple of 4 and whose last group holds `pad`
// '=' into `dst` (room for size / 4 * 3 - pad bytes).
Error decode_groups(const char* text, size_t size, size_t pad, uint8_t* dst) {
  const auto* src = reinterpret_cast<const unsigned char*>(text);
  const size_t full_groups = size / 4 - 1;  // the last group may hold padding
  for (size_t g = 0; g < full_groups; ++g, src += 4, dst += 3) {
    const uint32_t v = group_value(src);
    if (v & kInvalid) return bad_character(text, first_bad_offset(text, g * 4, 4));
    dst[0] = static_cast<uint8_t>(v >> 16);
    dst[1] = static_cast<uint8_t>(v >> 8);
    dst[2] = static_cast<uint8_t>(v);
  }
  return decode_last_group(text, size - 4, pad, dst);
}

// Both decode() overloads: sizes `out`, then writes every byte of it (or clears it on error).
template <class Bytes>
Error decode_into(const char* text, size_t size, Bytes& out) {
  out.clear();
  if (size == 0) return {};
  if (size % 4 != 0) return bad_length(size);
  const size_t pad = padding_count(text, size);
  out.resize(size / 4 * 3 - pad);
  Error e = decode_groups(text, size, pad, out.data());
  if (e.code != ErrorCode::ok) out.clear();
  return e;
}

}  // namespace

Error decode(const char* text, size_t size, uint8_t* out, size_t capacity, size_t& written) {
  written = 0;
  if (size == 0) return {};
  if (size % 4 != 0) return bad_length(size);
  const size_t pad = padding_count(text, size);
  const size_t bytes = size / 4 * 3 - pad;
  if (bytes > capacity)
    return make_error(ErrorCode::invalid_argument, "", "base64 output does not fit the buffer given");
  Error e = decode_groups(text, size, pad, out);
  if (e.code == ErrorCode::ok) written = bytes;
  return e;
}

Error decode(const char* text, size_t size, std::vector<uint8_t>& out) {
  return decode_into(text, size, out);
}

Error decode(const char* text, size_t size, ByteBuffer& out) {
  return decode_into(text, size, out);
}

std::string encode(const uint8_t* data, size_t size) {
  std::string text;
  text.reserve((size + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= size; i += 3) {
    const uint32_t v = uint32_t{data[i]} << 16 | uint32_t{data[i + 1]} << 8 | data[i + 2];
    text += kAlphabet[v >> 18];
    text += kAlphabet[(v >> 12) & 63];
    text += kAlphabet[(v >> 6) & 63];
    text += kAlphabet[v & 63];
  }
  if (size - i == 1) {
    const uint32_t v = uint32_t{data[i]} << 16;
    text += kAlphabet[v >> 18];
    text += kAlphabet[(v >> 12) & 63];
    text += "==";
  } else if (size - i == 2) {
    const uint32_t v = uint32_t{data[i]} << 16 | uint32_t{data[i + 1]} << 8;
    text += kAlphabet[v >> 18];
    text += kAlphabet[(v >> 12) & 63];
    text += kAlphabet[(v >> 6) & 63];
    text += '=';
  }
  return text;
}

}  // namespace base64
}  // namespace rigstream
