// fuzz/fuzz_base64.cpp — base64::decode on arbitrary bytes.
// Invariants: a success produces exactly decoded_size() bytes and (the decoder accepts only
// canonical text) encodes back to the identical text, so it never holds a NUL; a failure is
// base64_invalid with a message. The field payload rule (size_without_trailing_nuls, the
// reference producer's "\u0000" terminators) drops only NULs at the very end, and a payload that
// still holds a NUL never decodes. The SIMD kernel (Kernel::automatic, where the build has one)
// must give exactly the scalar kernel's error or bytes.
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_input.h"
#include "rigstream/base64.h"

using namespace rigstream;

namespace {

// What a segment decodes of a field payload: `text` without the NULs that end it.
void check_payload_rule(const char* text, size_t size) {
  const size_t kept = base64::size_without_trailing_nuls(text, size);
  fuzz::require(kept <= size, "the payload is longer than its text");
  fuzz::require(kept == 0 || text[kept - 1] != '\0', "a trailing NUL was kept");
  for (size_t i = kept; i < size; ++i)
    fuzz::require(text[i] == '\0', "a character that is not a NUL was dropped");
  std::vector<uint8_t> out;
  const Error e = base64::decode(text, kept, out);
  if (std::memchr(text, '\0', kept) != nullptr)
    fuzz::require(e.code == ErrorCode::base64_invalid, "a NUL inside a payload was accepted");
}

// Both kernels decode `text` alike: same code and message, same bytes, and nothing written past them.
void check_kernels_agree(const char* text, size_t size) {
  const size_t capacity = size / 4 * 3;
  std::vector<uint8_t> simd(capacity + 16, 0xa5), scalar(capacity + 16, 0xa5);
  size_t simd_written = 0, scalar_written = 0;
  const Error a = base64::decode(text, size, simd.data(), capacity, simd_written, base64::Kernel::automatic);
  const Error b = base64::decode(text, size, scalar.data(), capacity, scalar_written, base64::Kernel::scalar);
  fuzz::require(a.code == b.code && a.message == b.message, "the base64 kernels disagree on the error",
                a.message.c_str());
  fuzz::require(simd_written == scalar_written &&
                    std::memcmp(simd.data(), scalar.data(), simd_written) == 0,
                "the base64 kernels decode different bytes");
  for (size_t i = simd_written; a.code == ErrorCode::ok && i < simd.size(); ++i)
    fuzz::require(simd[i] == 0xa5, "the SIMD base64 kernel wrote past its output");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  check_payload_rule(text, size);
  check_kernels_agree(text, size);
  std::vector<uint8_t> out;
  const Error e = base64::decode(text, size, out);
  if (e.code != ErrorCode::ok) {
    fuzz::require(e.code == ErrorCode::base64_invalid, "base64 failed with another code",
                  e.message.c_str());
    fuzz::require(!e.message.empty(), "base64 error without a message");
    return 0;
  }
  fuzz::require(out.size() == base64::decoded_size(text, size), "decoded size differs");
  fuzz::require(std::memchr(text, '\0', size) == nullptr, "base64 with a NUL was accepted");
  fuzz::require(base64::encode(out.data(), out.size()) == std::string(text, size),
                "accepted text is not the canonical encoding of its bytes");
  return 0;
}
