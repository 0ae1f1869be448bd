// DecodeOptions::fields, ::rigs and ::partial (docs/format.md, "Selecting fields and rigs" and
// "Partial decodes"), on the seed example whose payloads libzfp compressed.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "rigstream/metrics.h"
#include "rigstream/segment.h"
#include "support/same_segment.h"
#include "support/decode_exact.h"
#include "support/segment_builder.h"

using rigstream::DecodeOptions;
using rigstream::ErrorCode;
using rigstream::Field;
using rigstream::field_bit;
using rigstream::Rig;
using rigstream::Segment;
using segtest::decode;
using segtest::quoted;
using segtest::to_base64;

namespace {


DecodeOptions with_fields(uint32_t mask) {
  DecodeOptions options;
  options.fields = mask;
  return options;
}

DecodeOptions partial() {
  DecodeOptions options;
  options.partial = true;
  return options;
}

// The values of one field of `rig`, copied out of its segment's arena.
std::vector<float> values(const Segment& seg, const Rig& rig, Field field) {
  const rigstream::FieldRange& range = rig.field(field);
  return std::vector<float>(seg.data(range), seg.data(range) + range.count);
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 4) == 0);
}

// Every rig of `a` equals the rig of the same id in `b`, field by field, bit for bit.
void require_same_rigs(const Segment& a, const Segment& b) {
  REQUIRE(a.rigs.size() == b.rigs.size());
  for (size_t r = 0; r < a.rigs.size(); ++r) {
    INFO("rig " << a.rigs[r].id);
    REQUIRE(a.rigs[r].id == b.rigs[r].id);
    for (int f = 0; f < rigstream::kFieldCount; ++f)
      CHECK(same_bits(values(a, a.rigs[r], Field(f)), values(b, b.rigs[r], Field(f))));
  }
}

}  // namespace

TEST_CASE("fields: loc only decodes loc bit-identical and leaves the rest undecoded", "[segment_options]") {
  segtest::SeedExample example;
  const auto full = decode(example.json());
  const auto loc = decode(example.json(), with_fields(field_bit(Field::loc)));
  REQUIRE(full.ok());
  REQUIRE(loc.ok());
  const Segment &f = full.value(), &l = loc.value();
  REQUIRE(l.rigs.size() == 3);
  size_t loc_values = 0;
  for (size_t r = 0; r < 3; ++r) {
    const Rig& rig = l.rigs[r];
    CHECK(rig.decoded(Field::loc));
    CHECK(same_bits(values(l, rig, Field::loc), values(f, f.rigs[r], Field::loc)));
    for (Field other : {Field::boneRot, Field::boneOff, Field::boneLen}) {
      CHECK_FALSE(rig.decoded(other));
      CHECK(rig.field(other).count == 0);
      CHECK_FALSE(rig.info[static_cast<int>(other)].present);
    }
    CHECK(rigstream::missing_fields(rig) != 0);  // every seed rig has rotations
    loc_values += rig.field(Field::loc).count;
  }
  CHECK(l.arena.size() == loc_values);  // nothing but loc was decoded
  for (const Rig& rig : f.rigs) {
    CHECK(rig.decoded_fields == rigstream::kAllFields);
    CHECK(rigstream::missing_fields(rig) == 0);
  }
}

TEST_CASE("fields: no field decodes the metadata only; a rig without values misses nothing", "[segment_options]") {
  segtest::SeedExample example;
  example.ball.remove("boneRot").set("numRot", "0");
  const auto none = decode(example.json(), with_fields(0));
  REQUIRE(none.ok());
  CHECK(none.value().arena.empty());
  CHECK(none.value().rigs[0].numRot == 20);
  const auto loc = decode(example.json(), with_fields(field_bit(Field::loc)));
  REQUIRE(loc.ok());
  CHECK(rigstream::missing_fields(loc.value().rigs[2]) == 0);  // the ball: loc is all it has
  CHECK(rigstream::missing_fields(loc.value().rigs[0]) ==
        (field_bit(Field::boneRot) | field_bit(Field::boneOff) | field_bit(Field::boneLen)));
}

TEST_CASE("fields and rigs: a malformed document is rejected the same way whatever is selected", "[segment_options]") {
  std::vector<DecodeOptions> selections = {DecodeOptions{}, with_fields(0),
                                           with_fields(field_bit(Field::loc))};
  DecodeOptions ball_only;
  ball_only.rigs.types = {"ball"};
  selections.push_back(ball_only);
  DecodeOptions one_id = with_fields(field_bit(Field::boneRot));
  one_id.rigs.ids = {"player2"};
  selections.push_back(one_id);

  auto bad_json = [] { segtest::SeedExample e; return e.json().substr(0, 200) + "}"; };
  auto wrong_type = [] { segtest::SeedExample e; e.player1.set("numOff", "\"4\""); return e.json(); };
  auto missing_rot = [] { segtest::SeedExample e; e.player1.remove("boneRot"); return e.json(); };
  auto duplicate = [] { segtest::SeedExample e; e.player2.set("id", quoted("player1")); return e.json(); };
  auto range = [] { segtest::SeedExample e; e.player2.set("endFrame", "150"); return e.json(); };
  auto too_many = [] { segtest::SeedExample e; e.player1.set("numRot", "2000"); return e.json(); };
  auto trailing = [] { segtest::SeedExample e; return e.json() + " 1"; };
  for (const std::string& text : {bad_json(), wrong_type(), missing_rot(), duplicate(), range(),
                                  too_many(), trailing()}) {
    const auto strict = decode(text);
    REQUIRE_FALSE(strict.ok());
    for (const DecodeOptions& selection : selections) {
      const auto selected = decode(text, selection);
      INFO(strict.error().to_string());
      REQUIRE_FALSE(selected.ok());
      CHECK(rigstream_test::same_error(strict.error(), selected.error()));
    }
  }
}

TEST_CASE("fields: a corrupt payload of a field not decoded is not looked at", "[segment_options]") {
  segtest::SeedExample example;
  example.player1.set("boneRot", quoted("!!!!"));
  CHECK(decode(example.json()).error().code == ErrorCode::base64_invalid);
  const auto loc = decode(example.json(), with_fields(field_bit(Field::loc)));
  REQUIRE(loc.ok());
  CHECK(loc.value().rigs.size() == 3);
}

TEST_CASE("rigs: by id or by type, the others left out; the union when both are given", "[segment_options]") {
  segtest::SeedExample example;
  const auto full = decode(example.json());
  REQUIRE(full.ok());
  DecodeOptions by_type;
  by_type.rigs.types = {"ball"};
  const auto ball = decode(example.json(), by_type);
  REQUIRE(ball.ok());
  REQUIRE(ball.value().rigs.size() == 1);
  CHECK(ball.value().rigs[0].id == "ball");
  CHECK(same_bits(values(ball.value(), ball.value().rigs[0], Field::boneRot),
                  values(full.value(), full.value().rigs[2], Field::boneRot)));
  CHECK(ball.value().arena.size() == 90 + 120);

  DecodeOptions both = by_type;
  both.rigs.ids = {"player2", "nobody"};
  const auto two = decode(example.json(), both);
  REQUIRE(two.ok());
  REQUIRE(two.value().rigs.size() == 2);
  CHECK(two.value().rigs[0].id == "player2");
  CHECK(two.value().rigs[1].id == "ball");

  DecodeOptions nobody;
  nobody.rigs.ids = {"nobody"};
  const auto empty = decode(example.json(), nobody);
  REQUIRE(empty.ok());
  CHECK(empty.value().rigs.empty());
  CHECK(empty.value().arena.empty());
}

TEST_CASE("fields: a loc-only segment feeds the motion metrics exactly as the full one", "[segment_options]") {
  segtest::SeedExample example;
  const auto full = decode(example.json());
  const auto loc = decode(example.json(), with_fields(field_bit(Field::loc)));
  REQUIRE(full.ok());
  REQUIRE(loc.ok());
  rigstream::MotionMetrics a{rigstream::MetricsOptions{}}, b{rigstream::MetricsOptions{}};
  REQUIRE(a.add(full.value()).code == ErrorCode::ok);
  REQUIRE(b.add(loc.value()).code == ErrorCode::ok);
  CHECK(rigstream::metrics_json(a, {}) == rigstream::metrics_json(b, {}));
}

TEST_CASE("partial: one corrupt rig stream leaves the others bit-identical to a strict decode without it", "[segment_options]") {
  struct Corruption {
    const char* name;
    std::string rot;  // player2's new boneRot text
    ErrorCode code;
  };
  segtest::SeedExample good;
  const std::string rot = to_base64(good.p2_rot.bytes);
  const std::vector<Corruption> corruptions = {
      {"bad base64", "!" + rot.substr(1), ErrorCode::base64_invalid},
      {"truncated stream", rot.substr(0, rot.size() / 2 / 4 * 4), ErrorCode::zfp_truncated},
      {"not zfp", to_base64(std::vector<uint8_t>(16, 7)), ErrorCode::zfp_bad_magic},
  };
  segtest::SeedExample without = good;
  without.player2 = without.ball;
  without.include_rigs = false;
  without.root.set("rigs", "[" + good.player1.str() + ", " + good.ball.str() + "]");
  const auto reference = decode(without.json());
  REQUIRE(reference.ok());
  for (const Corruption& c : corruptions) {
    INFO(c.name);
    segtest::SeedExample bad = good;
    bad.player2.set("boneRot", quoted(c.rot));
    const auto strict = decode(bad.json());
    REQUIRE_FALSE(strict.ok());
    CHECK(strict.error().code == c.code);
    CHECK(strict.error().path == "rigs[1].boneRot");
    const auto kept = decode(bad.json(), partial());
    REQUIRE(kept.ok());
    require_same_rigs(kept.value(), reference.value());
    CHECK(rigstream_test::same_segment(kept.value(), reference.value()));  // arena compacted
    REQUIRE(kept.value().errors.size() == 1);
    CHECK(rigstream_test::same_error(kept.value().errors[0], strict.error()));
  }
}

TEST_CASE("partial: rig-level errors are collected in rig order; segment errors still fail", "[segment_options]") {
  segtest::SeedExample example;
  example.player1.remove("id");
  example.ball.set("loc", quoted("AAAA"));
  example.player2.set("startFrame", "100");
  const auto kept = decode(example.json(), partial());
  REQUIRE(kept.ok());
  CHECK(kept.value().rigs.empty());
  REQUIRE(kept.value().errors.size() == 3);
  CHECK(kept.value().errors[0].path == "rigs[0].id");
  CHECK(kept.value().errors[1].path == "rigs[1].startFrame");
  CHECK(kept.value().errors[1].code == ErrorCode::bad_frame_range);
  CHECK(kept.value().errors[2].path == "rigs[2].loc");

  auto fails_alike = [](const std::string& text) {
    const auto strict = decode(text), part = decode(text, partial());
    REQUIRE_FALSE(strict.ok());
    REQUIRE_FALSE(part.ok());
    CHECK(rigstream_test::same_error(strict.error(), part.error()));
  };
  segtest::SeedExample version;
  version.root.set("version", quoted("0.4.0"));
  fails_alike(version.json());
  segtest::SeedExample header;
  header.header.set("endFrame", "100");
  fails_alike(header.json());
  segtest::SeedExample limit;
  limit.player2.set("numRot", "5000");
  fails_alike(limit.json());
  segtest::SeedExample syntax;
  fails_alike(syntax.json() + ",");
  DecodeOptions small = partial();
  small.limits.max_values_per_field = 100;  // player1's boneRot needs 2400
  segtest::SeedExample capped;
  const auto capped_strict = decode(capped.json(), [] { DecodeOptions o; o.limits.max_values_per_field = 100; return o; }());
  const auto capped_partial = decode(capped.json(), small);
  REQUIRE_FALSE(capped_partial.ok());
  CHECK(rigstream_test::same_error(capped_strict.error(), capped_partial.error()));
}

TEST_CASE("partial: a good segment decodes exactly as strict, with no errors", "[segment_options]") {
  segtest::SeedExample example;
  const auto strict = decode(example.json());
  const auto part = decode(example.json(), partial());
  REQUIRE(strict.ok());
  REQUIRE(part.ok());
  CHECK(rigstream_test::same_segment(strict.value(), part.value()));
  CHECK(part.value().errors.empty());
  CHECK(strict.value().errors.empty());
}

TEST_CASE("partial with fields: a corrupt field not decoded does not drop its rig", "[segment_options]") {
  segtest::SeedExample example;
  example.player1.set("boneOff", quoted("AAAA"));
  DecodeOptions options = with_fields(field_bit(Field::loc) | field_bit(Field::boneRot));
  options.partial = true;
  const auto kept = decode(example.json(), options);
  REQUIRE(kept.ok());
  CHECK(kept.value().rigs.size() == 3);
  CHECK(kept.value().errors.empty());
  options.fields |= field_bit(Field::boneOff);
  const auto dropped = decode(example.json(), options);
  REQUIRE(dropped.ok());
  CHECK(dropped.value().rigs.size() == 2);
  REQUIRE(dropped.value().errors.size() == 1);
  CHECK(dropped.value().errors[0].path == "rigs[0].boneOff");
}

TEST_CASE("options: a SegmentDecoder reused across selections gives what decode_segment gives", "[segment_options]") {
  segtest::SeedExample example;
  example.ball.set("loc", quoted("AAAA"));
  const std::string text = example.json();
  rigstream::SegmentDecoder decoder;
  for (uint32_t mask = 0; mask <= rigstream::kAllFields; ++mask) {
    for (bool part : {false, true}) {
      DecodeOptions options = with_fields(mask);
      options.partial = part;
      decoder.options() = options;
      const auto fresh = decode(text, options);
      const auto reused = decoder.decode(reinterpret_cast<const uint8_t*>(text.data()), text.size());
      INFO("mask " << mask << " partial " << part);
      REQUIRE(fresh.ok() == reused.ok());
      if (fresh.ok()) {
        CHECK(rigstream_test::same_segment(fresh.value(), reused.value()));
      } else {
        CHECK(rigstream_test::same_error(fresh.error(), reused.error()));
      }
    }
  }
}

TEST_CASE("payloads: read in place unless escaped, the same values either way", "[segment_options]") {
  segtest::SeedExample plain;
  const auto reference = decode(plain.json());
  REQUIRE(reference.ok());
  // The same document with JSON escapes in every payload: "\/" for '/', "\u0041" for 'A' and a
  // trailing "\u0000" (the reference producer's terminator), which the parser must unescape.
  auto escaped = [](std::string text) {
    std::string out;
    for (char c : text) out += c == '/' ? std::string("\\/") : c == 'A' ? std::string("\\u0041") : std::string(1, c);
    return out.substr(0, out.size() - 1) + "\\u0000";
  };
  segtest::SeedExample e;
  e.player1.set("boneRot", quoted(escaped(to_base64(e.p1_rot.bytes) + "x")));
  e.ball.set("loc", quoted(escaped(to_base64(e.ball_loc.bytes) + "x")));
  const auto decoded = decode(e.json());
  REQUIRE(decoded.ok());
  CHECK(rigstream_test::same_segment(decoded.value(), reference.value()));
  // A raw control character inside a payload is malformed JSON whichever way it would be read.
  segtest::SeedExample bad;
  std::string rot = to_base64(bad.p1_rot.bytes);
  rot[4] = '\t';
  bad.player1.set("boneRot", quoted(rot));
  CHECK(decode(bad.json()).error().code == ErrorCode::json_syntax);
}
