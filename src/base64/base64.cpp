// Base64 (RFC 4648 section 4, standard alphabet, '=' padding) for rigstream field payloads.
//
// Decoding rules (docs/format.md): the length must be a multiple of 4; '=' may appear only as the
// last one or two characters; no whitespace or other characters; the unused low bits of the last
// data character must be zero (canonical encoding), so each byte string has exactly one text.
//
// Two inner loops decode the groups before the last one: the scalar table loop (the reference,
// and what finds and reports every error) and, where the build has the vector layer
// (src/simd/simd.h), a loop of 16 characters at a time that stops at the first block holding any
// character outside the alphabet and hands that block to the scalar loop. So both accept and
// reject exactly the same texts with the same errors.
#include "rigstream/base64.h"

#include <array>
#include <cstdio>

#include "simd/simd.h"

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

#if defined(RIGSTREAM_SIMD_BYTE_LOOKUP)
// The tables of the SIMD loop (below), with external linkage so that no compiler turns them into
// constants (see LoopTables).
extern uint8_t g_loop_tables[5][16];
alignas(16) uint8_t g_loop_tables[5][16] = {
    {0x15, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x13, 0x1a, 0x1b, 0x1b, 0x1b, 0x1a},
    {0x10, 0x10, 0x01, 0x02, 0x04, 0x08, 0x04, 0x08, 0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x10},
    {0, 16, 19, 4, 0xbf, 0xbf, 0xb9, 0xb9, 0, 0, 0, 0, 0, 0, 0, 0},  // 0, 16, 19, 4, -65, -65, -71, -71
    {0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f, 0x0f},
    {'/', '/', '/', '/', '/', '/', '/', '/', '/', '/', '/', '/', '/', '/', '/', '/'}};

#endif

namespace {

Error bad_length(size_t size) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "base64 length %zu is not a multiple of 4", size);
  return make_error(ErrorCode::base64_invalid, "", buffer);
}

#if defined(RIGSTREAM_HAVE_SIMD)
using Isa = simd::SimdIsa;

#if defined(RIGSTREAM_SIMD_BYTE_LOOKUP)
// Classification by nibbles, with byte lookups (the method of Muła and Lemire): the bits of
// by_low[c & 15] & by_high[c >> 4] are all zero exactly for the 64 characters of the alphabet,
// and shift[c >> 4] holds what to add to each range ('A'-'Z', 'a'-'z', '0'-'9', '+'), '/'
// sharing its row with '+' but reading the one before. The tables sit in a writable array on
// purpose: a WebAssembly engine builds each vector constant of a loop body anew on every
// iteration, while values loaded once before the loop stay in registers.
struct LoopTables {
  Isa::Bytes by_low = Isa::load_bytes(g_loop_tables[0]), by_high = Isa::load_bytes(g_loop_tables[1]);
  Isa::Bytes shift = Isa::load_bytes(g_loop_tables[2]), low_nibble = Isa::load_bytes(g_loop_tables[3]);
  Isa::Bytes slash = Isa::load_bytes(g_loop_tables[4]);
};

// The 6-bit values of 16 characters, or false when any of them is outside the alphabet.
RIGSTREAM_INLINE bool sextets_of(Isa::Bytes c, const LoopTables& t, Isa::Bytes& out) {
  const Isa::Bytes high = Isa::high_nibbles(c);
  const Isa::Bytes bad = Isa::bit_and(Isa::lookup16(t.by_low, Isa::bit_and(c, t.low_nibble)),
                                      Isa::lookup16(t.by_high, high));
  if (Isa::any_lanes(bad)) return false;
  const Isa::Bytes row = Isa::add(high, Isa::equal(c, t.slash));  // '/': one row back
  out = Isa::add(c, Isa::lookup16(t.shift, row));
  return true;
}
#else
struct LoopTables {};  // SSE2 compares against immediate constants, which x86 loads cheaply

// The 6-bit values of 16 characters, or false when any of them is outside the alphabet.
RIGSTREAM_INLINE bool sextets_of(Isa::Bytes c, const LoopTables&, Isa::Bytes& out) {
  const auto in = [&](char first, char last) {  // signed compares: bytes >= 0x80 are in no range
    return Isa::bit_and(Isa::greater(c, Isa::splat_bytes(static_cast<uint8_t>(first - 1))),
                        Isa::less(c, Isa::splat_bytes(static_cast<uint8_t>(last + 1))));
  };
  const auto is = [&](char x) { return Isa::equal(c, Isa::splat_bytes(static_cast<uint8_t>(x))); };
  const Isa::Bytes upper = in('A', 'Z'), lower = in('a', 'z'), digit = in('0', '9');
  const Isa::Bytes plus = is('+'), slash = is('/');
  if (!Isa::all_lanes(Isa::bit_or(Isa::bit_or(Isa::bit_or(upper, lower), Isa::bit_or(digit, plus)), slash)))
    return false;
  // What to add to each character for its value: 'A' -> 0, 'a' -> 26, '0' -> 52, '+' -> 62, '/' -> 63.
  const auto offset = [&](Isa::Bytes mask, int add) {
    return Isa::bit_and(mask, Isa::splat_bytes(static_cast<uint8_t>(add)));
  };
  const Isa::Bytes add = Isa::bit_or(Isa::bit_or(offset(upper, -'A'), offset(lower, 26 - 'a')),
                                     Isa::bit_or(offset(digit, 52 - '0'),
                                                 Isa::bit_or(offset(plus, 62 - '+'), offset(slash, 63 - '/'))));
  out = Isa::add(c, add);
  return true;
}
#endif

// Decodes blocks of 4 groups from the start of `src` (`groups` groups, writing at most `room`
// bytes at `dst`) until a block holds a character outside the alphabet or fewer than 16 bytes of
// room are left (store_sextet_groups writes 16); returns the groups decoded.
size_t decode_blocks_simd(const unsigned char* src, size_t groups, uint8_t* dst, size_t room) {
  size_t g = 0;
  const LoopTables tables;
  for (; g + 4 <= groups && g / 4 * 12 + 16 <= room; g += 4) {
    Isa::Bytes sextets;
    if (!sextets_of(Isa::load_bytes(src + 4 * g), tables, sextets)) break;
    Isa::store_sextet_groups(sextets, dst + g / 4 * 12);
  }
  return g;
}
#endif

// Decodes a non-empty text whose length is a multiple of 4 and whose last group holds `pad`
// '=' into `dst` (room for size / 4 * 3 - pad bytes).
Error decode_groups(const char* text, size_t size, size_t pad, uint8_t* dst, Kernel kernel) {
  const auto* src = reinterpret_cast<const unsigned char*>(text);
  const size_t full_groups = size / 4 - 1;  // the last group may hold padding
  size_t g = 0;
#if defined(RIGSTREAM_HAVE_SIMD)
  if (kernel == Kernel::automatic) {
    g = decode_blocks_simd(src, full_groups, dst, size / 4 * 3 - pad);
    src += 4 * g;
    dst += 3 * g;
  }
#else
  (void)kernel;
#endif
  for (; g < full_groups; ++g, src += 4, dst += 3) {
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
  Error e = decode_groups(text, size, pad, out.data(), Kernel::automatic);
  if (e.code != ErrorCode::ok) out.clear();
  return e;
}

}  // namespace

bool simd_available() noexcept {
#if defined(RIGSTREAM_HAVE_SIMD)
  return true;
#else
  return false;
#endif
}

Error decode(const char* text, size_t size, uint8_t* out, size_t capacity, size_t& written,
             Kernel kernel) {
  written = 0;
  if (size == 0) return {};
  if (size % 4 != 0) return bad_length(size);
  const size_t pad = padding_count(text, size);
  const size_t bytes = size / 4 * 3 - pad;
  if (bytes > capacity)
    return make_error(ErrorCode::invalid_argument, "", "base64 output does not fit the buffer given");
  Error e = decode_groups(text, size, pad, out, kernel);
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
