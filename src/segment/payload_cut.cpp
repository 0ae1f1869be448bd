// Cutting payload strings out of a segment's JSON (payload_cut.h).
#include "segment/payload_cut.h"

#include <algorithm>
#include <cstring>

#include "rigstream/segment.h"
#include "segment/raw_segment.h"
#include "simd/simd.h"

namespace rigstream {
namespace json {
namespace {

bool is_json_space(unsigned char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// A byte that ends the plain part of a string: a quote, a backslash, or anything outside 0x20-0x7e.
bool ends_plain(unsigned char c) { return c == '"' || c == '\\' || c < 0x20 || c > 0x7e; }

}  // namespace

#if defined(RIGSTREAM_HAVE_SIMD)
// The bytes plain_end() compares with, 16 of each, in writable memory with external linkage on
// purpose: loaded once before its loop they stay in registers, where a WebAssembly engine would
// build each vector constant of the loop body anew on every iteration (src/base64/base64.cpp).
extern uint8_t g_plain_end_bytes[4][16];
alignas(16) uint8_t g_plain_end_bytes[4][16] = {
    {'"', '"', '"', '"', '"', '"', '"', '"', '"', '"', '"', '"', '"', '"', '"', '"'},
    {'\\', '\\', '\\', '\\', '\\', '\\', '\\', '\\', '\\', '\\', '\\', '\\', '\\', '\\', '\\', '\\'},
    {0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20},
    {0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f, 0x7f}};
#endif

namespace {

// The first byte at or after `i` that ends_plain(); `size` when none.
size_t plain_end(const unsigned char* s, size_t i, size_t size) {
#if defined(RIGSTREAM_HAVE_SIMD)
  using Isa = simd::SimdIsa;
  const Isa::Bytes quote = Isa::load_bytes(g_plain_end_bytes[0]), backslash = Isa::load_bytes(g_plain_end_bytes[1]);
  const Isa::Bytes space = Isa::load_bytes(g_plain_end_bytes[2]), del = Isa::load_bytes(g_plain_end_bytes[3]);
  for (; i + 16 <= size; i += 16) {
    const Isa::Bytes c = Isa::load_bytes(s + i);
    // Signed compares: bytes from 0x80 up are below the space too.
    const Isa::Bytes stop = Isa::bit_or(Isa::bit_or(Isa::equal(c, quote), Isa::equal(c, backslash)),
                                        Isa::bit_or(Isa::less(c, space), Isa::equal(c, del)));
    const uint32_t lane = Isa::first_lane(stop);
    if (lane < 16) return i + lane;
  }
#endif
  for (; i < size; ++i)
    if (ends_plain(s[i])) return i;
  return size;
}

// The closing quote of a string whose contents continue at `i`, honouring escapes; `size` when
// the input ends first.
size_t string_end(const unsigned char* s, size_t i, size_t size) {
  while (i < size) {
    if (s[i] == '"') return i;
    i = s[i] == '\\' ? i + 2 : i + 1;
    if (i < size) i = plain_end(s, i, size);
  }
  return size;
}

// The keys whose string values are payloads: the field names and the alias of boneRot.
bool is_payload_key(const unsigned char* key, size_t size) {
  const std::string_view k(reinterpret_cast<const char*>(key), size);
  if (k == detail::kBoneRotAlias) return true;
  for (int f = 0; f < kFieldCount; ++f)
    if (k == field_name(static_cast<Field>(f))) return true;
  return false;
}

// What the last tokens were, lexically: a string that may be a payload key, or that and ':'.
enum class After { other, payload_key, payload_colon };

}  // namespace

void PayloadCut::record(size_t compact, size_t original, size_t length) {
  const size_t before = spans_.empty() ? 0 : spans_.back().cut_through;
  spans_.push_back(Span{compact, original, before + length});
}

void PayloadCut::cut(const char* input, size_t size, size_t padding, bool enabled, ByteBuffer& out) {
  input_ = input;
  spans_.clear();
  out.resize(size + padding);
  compact_ = reinterpret_cast<const char*>(out.data());
  uint8_t* dst = out.data();
  const auto* in = reinterpret_cast<const unsigned char*>(input);
  size_t o = 0;
  if (!enabled) {
    if (size != 0) std::memcpy(dst, in, size);
    o = size;
  }
  After after = After::other;
  for (size_t i = enabled ? 0 : size; i < size;) {
    const unsigned char c = in[i];
    if (c == '"') {
      const size_t start = i + 1;
      size_t end = plain_end(in, start, size);
      const bool plain = end < size && in[end] == '"';
      if (!plain) end = string_end(in, end, size);
      if (plain && after == After::payload_colon && end > start) {
        dst[o++] = '"';
        record(o, start, end - start);
        dst[o++] = '"';
        after = After::other;
      } else {
        const size_t stop = end < size ? end + 1 : size;
        std::memcpy(dst + o, in + i, stop - i);
        o += stop - i;
        after = plain && is_payload_key(in + start, end - start) ? After::payload_key : After::other;
      }
      i = end < size ? end + 1 : size;
      continue;
    }
    dst[o++] = c;
    ++i;
    if (c == '\\') {  // escapes the next byte, inside a string or not (as simdjson's stage 1)
      if (i < size) dst[o++] = in[i++];
      after = After::other;
    } else if (!is_json_space(c)) {
      after = c == ':' && after == After::payload_key ? After::payload_colon : After::other;
    }
  }
  compact_size_ = o;
  std::memset(dst + o, 0, padding);
}

bool PayloadCut::original_contents(const char* compact_position, std::string_view& out) const {
  const size_t offset = static_cast<size_t>(compact_position - compact_);
  const auto it = std::lower_bound(spans_.begin(), spans_.end(), offset,
                                   [](const Span& s, size_t x) { return s.compact < x; });
  if (it == spans_.end() || it->compact != offset) return false;
  const size_t before = it == spans_.begin() ? 0 : (it - 1)->cut_through;
  out = std::string_view(input_ + it->original, it->cut_through - before);
  return true;
}

size_t PayloadCut::original_offset(const char* compact_position) const {
  const size_t offset = static_cast<size_t>(compact_position - compact_);
  // The last cut at or before the position: a position at a cut string's closing quote lies
  // after its contents.
  const auto it = std::upper_bound(spans_.begin(), spans_.end(), offset,
                                   [](size_t x, const Span& s) { return x < s.compact; });
  return it == spans_.begin() ? offset : offset + (it - 1)->cut_through;
}

}  // namespace json
}  // namespace rigstream
