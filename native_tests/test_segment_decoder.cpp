// SegmentDecoder (include/rigstream/segment.h): one decoder reused for many segments must give
// exactly what decode_segment gives for each of them (values, metadata, errors), whatever came
// before: valid segments (checked against libzfp), cut and corrupted ones, sizes above the
// retention cap, changed options and released memory.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <string>

#include "rigstream/segment.h"
#include "support/random_segment.h"
#include "support/same_segment.h"

namespace {

using rigstream::DecodeOptions;
using rigstream::Result;
using rigstream::Segment;
using rigstream::SegmentDecoder;

Result<Segment> one_shot(const std::string& text, const DecodeOptions& options) {
  return rigstream::decode_segment(reinterpret_cast<const uint8_t*>(text.data()), text.size(),
                                   options);
}

Result<Segment> reused(SegmentDecoder& decoder, const std::string& text) {
  return decoder.decode(reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

// Both results equal: the same segment bit for bit, or the same error code, path and message.
void require_same(const Result<Segment>& want, const Result<Segment>& got) {
  REQUIRE(want.ok() == got.ok());
  if (want.ok()) {
    CHECK(rigstream_test::same_segment(want.value(), got.value()));
  } else {
    CHECK(rigstream::error_code_name(want.error().code) == rigstream::error_code_name(got.error().code));
    CHECK(want.error().path == got.error().path);
    CHECK(want.error().message == got.error().message);
  }
}

// A damaged copy of `text`: cut short, a byte overwritten, or a byte range deleted.
std::string damage(std::mt19937_64& rng, const std::string& text) {
  std::uniform_int_distribution<size_t> at(0, text.size() - 1);
  std::string out = text;
  switch (rng() % 3) {
    case 0: out.resize(at(rng)); break;
    case 1: out[at(rng)] = static_cast<char>(rng() & 0xff); break;
    default: {
      const size_t from = at(rng);
      out.erase(from, 1 + rng() % 64);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("a reused SegmentDecoder decodes every segment as decode_segment does",
          "[segment][decoder]") {
  std::mt19937_64 rng(1213);
  SegmentDecoder decoder;
  const DecodeOptions defaults;
  int valid = 0, failed = 0;
  for (int s = 0; s < 200; ++s) {
    const rigstream_test::RandomSegment segment = rigstream_test::random_segment(rng);
    INFO("segment " << s);
    Result<Segment> got = reused(decoder, segment.json);
    require_same(one_shot(segment.json, defaults), got);
    REQUIRE(got.ok());
    ++valid;
    // The values are libzfp's, not merely the same as the one-shot decoder's.
    for (size_t r = 0; r < segment.rigs.size(); ++r)
      for (int f = 0; f < rigstream::kFieldCount; ++f) {
        const std::vector<float>& want = segment.rigs[r].fields[f].expected;
        const rigstream::FieldRange& range = got.value().rigs[r].fields[f];
        REQUIRE(range.count == want.size());
        if (!want.empty())
          CHECK(std::memcmp(got.value().data(range), want.data(), want.size() * sizeof(float)) == 0);
      }
    // A damaged copy right after (errors must not leave state behind), then the intact one.
    const std::string damaged = damage(rng, segment.json);
    const Result<Segment> bad = reused(decoder, damaged);
    require_same(one_shot(damaged, defaults), bad);
    failed += bad.ok() ? 0 : 1;
    require_same(one_shot(segment.json, defaults), reused(decoder, segment.json));
  }
  CHECK(valid == 200);
  CHECK(failed > 100);  // most damage is detected; the rest must still decode identically
}

TEST_CASE("SegmentDecoder: inputs above the retention cap, released memory, changed options",
          "[segment][decoder]") {
  std::mt19937_64 rng(7);
  const rigstream_test::RandomSegment segment = rigstream_test::random_segment(rng);
  // Trailing whitespace is valid JSON: the same segment, larger than the decoder keeps buffers for.
  const std::string big = segment.json + std::string(SegmentDecoder::kMaxRetainedInputBytes + 1, ' ');
  SegmentDecoder decoder;
  const DecodeOptions defaults;
  require_same(one_shot(segment.json, defaults), reused(decoder, segment.json));
  require_same(one_shot(big, defaults), reused(decoder, big));
  require_same(one_shot(segment.json, defaults), reused(decoder, segment.json));
  decoder.release_memory();
  require_same(one_shot(segment.json, defaults), reused(decoder, segment.json));

  decoder.options().limits.max_input_bytes = segment.json.size() - 1;
  const Result<Segment> too_large = reused(decoder, segment.json);
  REQUIRE_FALSE(too_large.ok());
  CHECK(too_large.error().code == rigstream::ErrorCode::input_too_large);
  require_same(one_shot(segment.json, decoder.options()), too_large);

  SegmentDecoder moved = std::move(decoder);
  moved.options().limits = rigstream::Limits{};
  require_same(one_shot(segment.json, defaults), reused(moved, segment.json));

  const Result<Segment> null_input = moved.decode(nullptr, 3);
  REQUIRE_FALSE(null_input.ok());
  CHECK(null_input.error().code == rigstream::ErrorCode::invalid_argument);
  require_same(one_shot("", defaults), moved.decode(nullptr, 0));
}
