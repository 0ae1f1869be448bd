// Base64 decoding (src/base64): RFC 4648 vectors, round trips, and every kind of malformed text.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "rigstream/base64.h"

using rigstream::ErrorCode;
namespace base64 = rigstream::base64;

namespace {

std::vector<uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }

rigstream::Error decode_text(const std::string& text, std::vector<uint8_t>& out) {
  return base64::decode(text.data(), text.size(), out);
}

// A bit-at-a-time reference decoder for well-formed text, independent of the table decoder.
std::vector<uint8_t> reference_decode(const std::string& text) {
  static const std::string alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    acc = (acc << 6) | static_cast<uint32_t>(alphabet.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>(acc >> bits));
    }
  }
  return out;
}

}  // namespace

TEST_CASE("base64 decodes the RFC 4648 test vectors", "[base64]") {
  const std::pair<const char*, const char*> vectors[] = {
      {"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},        {"foo", "Zm9v"},
      {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : vectors) {
    CAPTURE(encoded);
    std::vector<uint8_t> out{1, 2, 3};  // stale content must be replaced
    REQUIRE(decode_text(encoded, out).code == ErrorCode::ok);
    CHECK(out == bytes_of(plain));
    CHECK(base64::encode(reinterpret_cast<const uint8_t*>(plain), std::strlen(plain)) == encoded);
    CHECK(base64::decoded_size(encoded, std::strlen(encoded)) == std::strlen(plain));
  }
}

TEST_CASE("base64 round-trips random buffers of every length from 0 to 200", "[base64]") {
  std::mt19937 rng(20261213);
  for (size_t length = 0; length <= 200; ++length) {
    CAPTURE(length);
    std::vector<uint8_t> data(length);
    for (auto& b : data) b = static_cast<uint8_t>(rng());
    const std::string text = base64::encode(data.data(), data.size());
    REQUIRE(text.size() == (length + 2) / 3 * 4);
    CHECK(reference_decode(text) == data);
    CHECK(base64::decoded_size(text.data(), text.size()) == length);
    std::vector<uint8_t> out;
    REQUIRE(decode_text(text, out).code == ErrorCode::ok);
    CHECK(out == data);
  }
}

TEST_CASE("base64 decodes every byte value in every position of a group", "[base64]") {
  for (int value = 0; value < 256; ++value) {
    for (size_t offset = 0; offset < 3; ++offset) {
      std::vector<uint8_t> data(5, 0x5a);
      data[offset] = static_cast<uint8_t>(value);
      std::vector<uint8_t> out;
      const std::string text = base64::encode(data.data(), data.size());
      REQUIRE(decode_text(text, out).code == ErrorCode::ok);
      REQUIRE(out == data);
    }
  }
}

TEST_CASE("base64 rejects a character outside the alphabet at every position, naming its offset",
          "[base64]") {
  std::vector<uint8_t> data(40);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 37 + 11);
  const std::string valid = base64::encode(data.data(), data.size() - 1);  // ends with one '='
  const char bad_chars[] = {' ', '\n', '\t', '\0', '-', '_', '.', '!', '"', '\\', '~', '\x7f'};
  const unsigned char bad_bytes[] = {0x80, 0xc3, 0xff};
  std::vector<char> all_bad(std::begin(bad_chars), std::end(bad_chars));
  for (unsigned char b : bad_bytes) all_bad.push_back(static_cast<char>(b));
  for (size_t pos = 0; pos + 1 < valid.size(); ++pos) {  // the final '=' is covered below
    for (char bad : all_bad) {
      std::string text = valid;
      text[pos] = bad;
      CAPTURE(pos, static_cast<int>(static_cast<unsigned char>(bad)));
      std::vector<uint8_t> out;
      const rigstream::Error error = decode_text(text, out);
      REQUIRE(error.code == ErrorCode::base64_invalid);
      CHECK(error.message.find("at offset " + std::to_string(pos)) != std::string::npos);
      CHECK(out.empty());
    }
  }
}

TEST_CASE("base64 rejects padding anywhere but the last two characters", "[base64]") {
  const char* bad[] = {"====", "A===", "=AAA", "AB=C", "A=BC", "AA==AAAA", "AAA=AAAA",
                       "AA=A", "Zm9v====", "Zm9vZ==="};
  for (const char* text : bad) {
    CAPTURE(text);
    std::vector<uint8_t> out;
    CHECK(decode_text(text, out).code == ErrorCode::base64_invalid);
  }
}

TEST_CASE("base64 rejects non-zero unused bits before the padding", "[base64]") {
  // "Zg==" and "Zm8=" are canonical; changing the final data character keeps the decoded bytes'
  // high bits but sets bits an encoder always leaves zero.
  const char* bad[] = {"Zh==", "Zv==", "Zm9=", "Zm+="};
  for (const char* text : bad) {
    CAPTURE(text);
    std::vector<uint8_t> out;
    const rigstream::Error error = decode_text(text, out);
    CHECK(error.code == ErrorCode::base64_invalid);
    CHECK(error.message.find("unused bits") != std::string::npos);
  }
}

TEST_CASE("base64 rejects lengths that are not a multiple of 4", "[base64]") {
  const std::string long_text = base64::encode(bytes_of("rigstream rig json").data(), 18);
  for (size_t length : {1, 2, 3, 5, 6, 7, 9, 10, 11, 23}) {
    CAPTURE(length);
    std::vector<uint8_t> out;
    const rigstream::Error error = base64::decode(long_text.data(), length, out);
    CHECK(error.code == ErrorCode::base64_invalid);
    CHECK(error.message.find("length " + std::to_string(length)) != std::string::npos);
    CHECK(base64::decoded_size(long_text.data(), length) == 0);
  }
}

TEST_CASE("base64 decodes empty input to zero bytes", "[base64]") {
  std::vector<uint8_t> out{9};
  CHECK(base64::decode("", 0, out).code == ErrorCode::ok);
  CHECK(out.empty());
  CHECK(base64::decoded_size("", 0) == 0);
}

TEST_CASE("size_without_trailing_nuls drops NULs at the end only", "[base64]") {
  using std::string;
  auto trimmed = [](const string& text) {
    return text.substr(0, base64::size_without_trailing_nuls(text.data(), text.size()));
  };
  CHECK(trimmed(string("Zm8=") + '\0') == "Zm8=");
  CHECK(trimmed(string("Zm8=") + string(5, '\0')) == "Zm8=");
  CHECK(trimmed(string(3, '\0')).empty());
  CHECK(trimmed("").empty());
  CHECK(base64::size_without_trailing_nuls(nullptr, 0) == 0);
  CHECK(trimmed(string("Zm") + '\0' + "8=") == string("Zm") + '\0' + "8=");
  CHECK(trimmed(string("Zm") + '\0' + "8=" + '\0') == string("Zm") + '\0' + "8=");
  CHECK(trimmed(string(1, '\0') + "Zm8=") == string(1, '\0') + "Zm8=");
}

TEST_CASE("base64 itself still rejects every NUL, trailing ones included", "[base64]") {
  // Trailing NULs are a field payload rule (segment decoding), not base64: decode() stays strict.
  std::vector<uint8_t> out;
  const std::string nul_last = std::string("Zm8") + '\0';
  rigstream::Error error = base64::decode(nul_last.data(), nul_last.size(), out);
  CHECK(error.code == ErrorCode::base64_invalid);
  CHECK(error.message == "base64 has a bad byte 0x00 at offset 3");
  const std::string nul_after = std::string("Zm8=") + '\0';
  error = base64::decode(nul_after.data(), nul_after.size(), out);
  CHECK(error.message == "base64 length 5 is not a multiple of 4");
}

namespace {

// Both kernels on `text`: the same error (code and message) or the same bytes.
void check_kernels_agree(const std::string& text) {
  const size_t capacity = text.size() / 4 * 3;
  std::vector<uint8_t> simd(capacity + 16, 0xcc), scalar(capacity + 16, 0xcc);
  size_t simd_written = 0, scalar_written = 0;
  const rigstream::Error a = base64::decode(text.data(), text.size(), simd.data(), capacity,
                                            simd_written, base64::Kernel::automatic);
  const rigstream::Error b = base64::decode(text.data(), text.size(), scalar.data(), capacity,
                                            scalar_written, base64::Kernel::scalar);
  CAPTURE(text.size(), a.message, b.message);
  REQUIRE(a.code == b.code);
  REQUIRE(a.message == b.message);
  REQUIRE(simd_written == scalar_written);
  REQUIRE(std::equal(simd.begin(), simd.begin() + simd_written, scalar.begin()));
  // Nothing written past the decoded bytes (the buffer is shared by many payloads).
  for (size_t i = simd_written; a.code == ErrorCode::ok && i < simd.size(); ++i) REQUIRE(simd[i] == 0xcc);
}

}  // namespace

TEST_CASE("the SIMD and scalar base64 kernels agree on valid and corrupted text of every length",
          "[base64]") {
  if (!base64::simd_available()) WARN("this build has no SIMD base64 kernel: both runs are scalar");
  std::mt19937 rng(20261220);
  const char special[] = {'=', '+', '/', '\0', ' ', '-', '_', '\n', '\x7f', '\x80', '\xff', 'A', 'z', '9', '@', '[', '`', '{'};
  for (size_t length = 0; length <= 600; ++length) {
    std::vector<uint8_t> data(length);
    for (auto& b : data) b = static_cast<uint8_t>(rng());
    const std::string text = base64::encode(data.data(), data.size());
    check_kernels_agree(text);
    for (int damage = 0; damage < 8 && !text.empty(); ++damage) {
      std::string bad = text;
      for (int k = 0; k <= damage % 3; ++k) {
        const size_t pos = rng() % bad.size();
        bad[pos] = damage < 4 ? static_cast<char>(rng()) : special[rng() % sizeof special];
      }
      check_kernels_agree(bad);
    }
  }
}

TEST_CASE("the SIMD base64 kernel reports a bad character at every offset like the scalar one",
          "[base64]") {
  std::vector<uint8_t> data(100);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 91 + 7);
  const std::string valid = base64::encode(data.data(), data.size());
  for (size_t pos = 0; pos < valid.size(); ++pos) {
    for (char bad : {'=', '\0', '.', '\x80'}) {
      std::string text = valid;
      text[pos] = bad;
      check_kernels_agree(text);
    }
  }
}

TEST_CASE("the SIMD base64 kernel classifies every byte value in every lane like the scalar one",
          "[base64]") {
  std::vector<uint8_t> data(60);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 53 + 3);
  const std::string valid = base64::encode(data.data(), data.size());  // 80 characters, 5 blocks
  for (size_t pos = 16; pos < 32; ++pos) {
    for (int value = 0; value < 256; ++value) {
      std::string text = valid;
      text[pos] = static_cast<char>(value);
      check_kernels_agree(text);
    }
  }
}
