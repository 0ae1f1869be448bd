// The segment decoder hands the JSON parser a copy of the document with the payload strings cut
// out (docs/format.md, "How a segment is parsed"). DecodeOptions::cut_payloads = false parses the
// whole text instead: both must give the same segment or the same error (code, path, message,
// byte offsets included) on valid segments and on every kind of damage near and inside payloads,
// under each of simdjson's kernels (the WebAssembly modules run its fallback one).
#include <catch2/catch.hpp>

#include <random>
#include <string>
#include <vector>

#include "rigstream/segment.h"
#include "support/json_kernels.h"
#include "support/random_segment.h"
#include "support/same_segment.h"

using rigstream::DecodeOptions;
using rigstream::ErrorCode;
using rigstream::Result;
using rigstream::Segment;

namespace {

Result<Segment> decode_text(const std::string& text, bool cut) {
  DecodeOptions options;
  options.cut_payloads = cut;
  return rigstream::decode_segment(reinterpret_cast<const uint8_t*>(text.data()), text.size(), options);
}

// Both ways agree on `text` under every JSON kernel; returns the outcome of the cut one under
// the default kernel.
Result<Segment> check_same(const std::string& text) {
  Result<Segment> result = decode_text(text, true);
  for (const simdjson::implementation* kernel : rigstream_test::json_kernels()) {
    rigstream_test::with_json_kernel(kernel, [&] {
      const Result<Segment> cut = decode_text(text, true);
      const Result<Segment> whole = decode_text(text, false);
      INFO(kernel->name() << ": " << text.substr(0, 300));
      REQUIRE(cut.ok() == whole.ok());
      if (cut.ok()) {
        CHECK(rigstream_test::same_segment(cut.value(), whole.value()));
      } else {
        INFO(cut.error().to_string() << " / " << whole.error().to_string());
        CHECK(rigstream_test::same_error(cut.error(), whole.error()));
      }
    });
  }
  return result;
}

// A valid segment of one rig whose "loc" payload (already base64) is `payload`, written under `key`.
std::string one_rig(const std::string& key, const std::string& payload) {
  return "{\"version\": \"0.3.0\", \"header\": {\"startFrame\": 0, \"endFrame\": 1, \"fps\": 30},\n"
         " \"rigs\": [{\"id\": \"a\", \"type\": \"ball\", \"numRot\": 0, \"" + key + "\" :\t\"" + payload + "\"}]}";
}

// Positions worth damaging in `text`: every byte within 24 of a quote (where strings, keys and
// payloads begin and end) and about 600 more spread over the rest.
std::vector<size_t> damage_positions(const std::string& text) {
  std::vector<bool> near_quote(text.size(), false);
  for (size_t q = text.find('"'); q != std::string::npos; q = text.find('"', q + 1))
    for (size_t pos = q < 24 ? 0 : q - 24; pos <= q + 24 && pos < text.size(); ++pos) near_quote[pos] = true;
  std::vector<size_t> positions;
  const size_t stride = text.size() / 600 + 1;
  for (size_t pos = 0; pos < text.size(); ++pos)
    if (near_quote[pos] || pos % stride == 0) positions.push_back(pos);
  return positions;
}

}  // namespace

TEST_CASE("the payload cut is checked under the fallback JSON kernel too", "[segment][payload_cut]") {
  const auto kernels = rigstream_test::json_kernels();
  std::string names;
  for (const auto* kernel : kernels) names += " " + kernel->name();
  WARN("JSON kernels:" << names);
  CHECK(kernels.back()->name() == "fallback");
}

TEST_CASE("cut and whole parsing agree on random valid segments", "[segment][payload_cut]") {
  std::mt19937_64 rng(20261220);
  for (int i = 0; i < 40; ++i) {
    const auto segment = rigstream_test::random_segment(rng);
    const Result<Segment> result = check_same(segment.json);
    CHECK(result.ok());
  }
}

TEST_CASE("cut and whole parsing agree on a segment damaged anywhere", "[segment][payload_cut]") {
  std::mt19937_64 rng(7);
  const std::string valid = rigstream_test::random_segment(rng).json;
  const char replacements[] = {'"', '\\', ':', ' ', 'x', '=', '}', ',', '\x01', '\x7f', '\xc3', '\0'};
  size_t checked = 0;
  for (size_t pos : damage_positions(valid)) {
    for (size_t r = 0; r < sizeof replacements; ++r) {
      if (r >= 4 && (pos * 7 + r) % 4 != 0) continue;  // the rarer replacements at some positions
      std::string text = valid;
      text[pos] = replacements[r];
      check_same(text);
      ++checked;
    }
    check_same(valid.substr(0, pos) + valid.substr(pos + 1));
    if (pos % 3 == 0) check_same(valid.substr(0, pos));
  }
  CHECK(checked > 1000);
}

TEST_CASE("a syntax error after a cut payload names its offset in the input", "[segment][payload_cut]") {
  const std::string payload(400, 'A');
  std::string text = one_rig("loc", payload);
  text.insert(text.size() - 3, ", \"numLen\": 1x");
  const Result<Segment> result = check_same(text);
  REQUIRE(result.error().code == ErrorCode::json_syntax);
  CHECK(result.error().path == "rigs[0].numLen");
  CHECK(result.error().message.find("at byte " + std::to_string(text.find("1x"))) != std::string::npos);
}

TEST_CASE("payload strings that are not cut decode as before", "[segment][payload_cut]") {
  const std::string payload(64, 'A');
  // An escaped key, escapes inside the payload, characters outside printable ASCII, "rot" and a
  // payload key that is not a rig's: the same results as a parse of the whole text.
  for (const std::string& key : {std::string("lo\\u0063"), std::string("loc"), std::string("rot"), std::string("boneLen")}) {
    check_same(one_rig(key, payload));
    check_same(one_rig(key, payload + "\\u0000"));
    check_same(one_rig(key, payload.substr(4) + "\\/AAA"));
    check_same(one_rig(key, payload + "\xc3\xa9"));
    check_same(one_rig(key, payload + "\x01"));
    check_same(one_rig(key, payload + "A\"A"));
    check_same(one_rig(key, payload + "\\"));
  }
  check_same("{\"loc\": \"" + payload + "\", \"rigs\": {\"loc\": \"" + payload + "\"}}");
  check_same("[\"loc\": \"" + payload + "\"]");
  check_same("{\\\"loc\": \"" + payload + "\"}");
  check_same("\"loc\": \"" + payload);
}
