// src/segment/payload_cut.h — the segment's JSON with its payload strings cut out, for the JSON
// parser (internal to the segment decoder; docs/format.md, "How a segment is parsed").
//
// A segment is almost all base64 text. simdjson has no WebAssembly kernel: its portable stage 1
// looks at every byte one at a time, which made the JSON pass cost as much as base64 decoding
// in WASM. So the parser is given a compact copy of the document in which the contents of each
// plain payload string are cut out (`"loc": "AAAA...="` becomes `"loc": ""`), found by a scan of
// 16 bytes at a time (src/simd/simd.h); the payloads are then read from the original text.
//
// Cut are only strings that are, lexically, the value of a payload key ("loc", "boneRot", "rot",
// "boneOff", "boneLen" written without escapes, then ':', JSON whitespace allowed between), and
// whose contents are printable ASCII other than '"' and '\' (0x20-0x7e): such contents are valid
// in any JSON string, so the compact text is well-formed JSON exactly when the original is, with
// the same tokens in the same order. Strings are found as simdjson's stage 1 finds them: a
// backslash anywhere escapes the next byte. Every other byte is copied unchanged, so every error
// is the same but for byte offsets, which original_offset() maps back.
#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

#include "rigstream/buffer.h"

namespace rigstream {
namespace json {

class PayloadCut {
 public:
  // Writes the compact text of `input` into `out` (resized; followed by `padding` zero bytes)
  // and remembers where each cut string was; `input` must outlive the lookups below. With
  // `enabled` false nothing is cut: `out` is a padded copy of `input`.
  void cut(const char* input, size_t size, size_t padding, bool enabled, ByteBuffer& out);

  size_t compact_size() const noexcept { return compact_size_; }

  // The original contents of a cut string, given where its (empty) contents are in the compact
  // text (just after its opening quote): true and `out` set for a cut string, else false.
  bool original_contents(const char* compact_position, std::string_view& out) const;

  // The offset in the original text of a position in the compact text (from its start to its
  // end; a token position, so never inside cut contents).
  size_t original_offset(const char* compact_position) const;

 private:
  struct Span {
    size_t compact;       // offset of the cut string's contents (its closing quote) in the compact text
    size_t original;      // offset of its contents in the original
    size_t cut_through;   // bytes cut up to and including this string
  };
  void record(size_t compact, size_t original, size_t length);

  const char* input_ = nullptr;
  const char* compact_ = nullptr;
  size_t compact_size_ = 0;
  std::vector<Span> spans_;
};

}  // namespace json
}  // namespace rigstream
