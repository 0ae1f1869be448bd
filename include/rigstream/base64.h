// rigstream/base64.h — standard-alphabet base64 (RFC 4648 section 4) with '=' padding.
//
// Safe for untrusted input: the decoded size is computed and checked before writing, and bad
// characters, bad padding and lengths that are not a multiple of 4 are rejected with the offset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rigstream/buffer.h"
#include "rigstream/error.h"

namespace rigstream {
namespace base64 {

// Exact decoded size of a well-formed input of `size` characters (padding counted); 0 if the
// length is not a multiple of 4.
size_t decoded_size(const char* text, size_t size) noexcept;

// Decodes into `out` (resized; empty after an error). Errors: base64_invalid with a message
// naming the offset. The ByteBuffer form skips zero-filling the bytes it is about to write.
Error decode(const char* text, size_t size, std::vector<uint8_t>& out);
Error decode(const char* text, size_t size, ByteBuffer& out);
// The inner loop of a decode: `automatic` runs 16 characters at a time with the 128-bit vector
// layer where the build has it (SSE2, NEON, WASM SIMD; simd_available()), `scalar` the table
// loop only. Both accept and reject exactly the same texts, with the same errors and bytes; the
// scalar one is the reference the tests and fuzz target compare the other with.
enum class Kernel : uint8_t { automatic, scalar };
bool simd_available() noexcept;

// Decodes into `capacity` bytes at `out` (a buffer shared by many payloads), storing the
// decoded size in `written` (0 after an error). Errors as above; invalid_argument when the
// decoded bytes would not fit (text.size() / 4 * 3 always does). Writes only the decoded bytes.
Error decode(const char* text, size_t size, uint8_t* out, size_t capacity, size_t& written,
             Kernel kernel = Kernel::automatic);

// `size` without the NUL characters that end `text`. A field payload is decoded from this much
// of its JSON string: one common base64 encoder (APR's) counts the C string's terminator in the
// length it returns, so producers built with it end every payload with "\u0000", which the JSON
// parser hands over as a NUL byte (docs/format.md, "Reference producer conventions"). Only NULs
// at the very end are dropped: decode() still rejects a NUL anywhere before other characters.
size_t size_without_trailing_nuls(const char* text, size_t size) noexcept;

// Encoding, for tools and tests.
std::string encode(const uint8_t* data, size_t size);

}  // namespace base64
}  // namespace rigstream
