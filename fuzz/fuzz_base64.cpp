// fuzz/fuzz_base64.cpp — base64::decode on arbitrary bytes.
// Invariants: a success produces exactly decoded_size() bytes and (the decoder accepts only
// canonical text) encodes back to the identical text; a failure is base64_invalid with a message.
#include <string>
#include <vector>

#include "fuzz_input.h"
#include "rigstream/base64.h"

using namespace rigstream;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  std::vector<uint8_t> out;
  const Error e = base64::decode(text, size, out);
  if (e.code != ErrorCode::ok) {
    fuzz::require(e.code == ErrorCode::base64_invalid, "base64 failed with another code",
                  e.message.c_str());
    fuzz::require(!e.message.empty(), "base64 error without a message");
    return 0;
  }
  fuzz::require(out.size() == base64::decoded_size(text, size), "decoded size differs");
  fuzz::require(base64::encode(out.data(), out.size()) == std::string(text, size),
                "accepted text is not the canonical encoding of its bytes");
  return 0;
}
