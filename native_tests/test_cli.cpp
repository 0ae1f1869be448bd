// The `rigstream` CLI as outside users see it: the real binary, run in a shell.
//  - `dump` agrees bit for bit with libzfp on segments from an independent generator;
//  - `encode` then `dump` round-trips within the tolerance (exactly when reversible);
//  - the error contract: exit 1, nothing on stdout, one `rigstream: error: <path>: ...` line;
//    exit 2 for usage errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "encoder.h"
#include "support/cli_run.h"
#include "support/random_segment.h"

using rigstream::ErrorCode;
using rigstream::tools::RawRig;
using rigstream::tools::RawSegment;
using rigstream_test::CliResult;
using rigstream_test::CliTempDir;
using rigstream_test::cli_read_file;
using rigstream_test::cli_write_file;
using rigstream_test::run_cli;

namespace {

bool same_float(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  uint32_t x, y;
  std::memcpy(&x, &a, 4);
  std::memcpy(&y, &b, 4);
  return x == y;
}

// Index of the first value that differs, or -1.
long first_difference(const std::vector<float>& expected, const std::vector<float>& actual) {
  if (expected.size() != actual.size()) return 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    if (!same_float(expected[i], actual[i])) return static_cast<long>(i);
  }
  return -1;
}

RawSegment parse_stdout(const CliResult& result) {
  auto parsed = rigstream::tools::parse_dump_json(result.out);
  INFO(parsed.error().to_string());
  REQUIRE(parsed.ok());
  return parsed.take();
}

void require_single_error_line(const CliResult& result, const std::string& prefix) {
  CHECK(result.status == 1);
  CHECK(result.out.empty());
  const std::vector<std::string> lines = result.err_lines();
  INFO("stderr: " << result.err);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].rfind(prefix, 0) == 0);
  CHECK(result.err.back() == '\n');
}

// A smooth raw segment (as the encoder's input), with a per-rig override and a ball.
RawSegment smooth_raw_segment(std::mt19937_64& rng, int64_t frames) {
  RawSegment segment;
  segment.startFrame = 120;
  segment.endFrame = 120 + frames - 1;
  std::uniform_real_distribution<float> phase(0, 6.28f);
  auto curve = [&](std::vector<float>& out, uint64_t count, float scale) {
    const float p = phase(rng);
    for (uint64_t i = 0; i < count; ++i) out.push_back(scale * std::sin(0.05f * i + p));
  };
  RawRig player{"player1", "athelete", "johnny \"boy\"", false, 0, 0, 20, 4, 20, {}, {}, {}, {}};
  curve(player.loc, 3 * frames, 5);
  curve(player.boneRot, 80 * frames, 0.7f);
  curve(player.boneOff, 12 * frames, 0.2f);
  curve(player.boneLen, 20, 0.4f);
  RawRig late{"player2", "athelete", "late", true, 121, segment.endFrame - 1, 20, 0, 0, {}, {}, {}, {}};
  curve(late.loc, 3 * (frames - 2), 3);
  curve(late.boneRot, 80 * (frames - 2), 0.5f);
  RawRig ball{"ball", "ball", "ball", false, 0, 0, 1, 0, 0, {}, {}, {}, {}};
  curve(ball.loc, 3 * frames, 10);
  curve(ball.boneRot, 4 * frames, 1);
  segment.rigs = {player, late, ball};
  return segment;
}

int64_t rig_start(const RawSegment& s, const RawRig& r) { return r.has_range ? r.startFrame : s.startFrame; }
int64_t rig_end(const RawSegment& s, const RawRig& r) { return r.has_range ? r.endFrame : s.endFrame; }

// Structure equal, every value within `tolerance` (0: bit for bit).
void require_round_trip(const RawSegment& in, const RawSegment& out, double tolerance) {
  REQUIRE(out.rigs.size() == in.rigs.size());
  CHECK(out.version == in.version);
  CHECK(out.startFrame == in.startFrame);
  CHECK(out.endFrame == in.endFrame);
  CHECK(out.fps == in.fps);
  for (size_t r = 0; r < in.rigs.size(); ++r) {
    const RawRig &a = in.rigs[r], &b = out.rigs[r];
    CHECK(b.id == a.id);
    CHECK(b.name == a.name);
    CHECK(b.startFrame == rig_start(in, a));
    CHECK(b.endFrame == rig_end(in, a));
    CHECK(b.numRot == a.numRot);
    const std::vector<float>* fa[4] = {&a.loc, &a.boneRot, &a.boneOff, &a.boneLen};
    const std::vector<float>* fb[4] = {&b.loc, &b.boneRot, &b.boneOff, &b.boneLen};
    for (int f = 0; f < 4; ++f) {
      REQUIRE(fb[f]->size() == fa[f]->size());
      double worst = 0;
      for (size_t i = 0; i < fa[f]->size(); ++i) {
        if (tolerance == 0) {
          INFO("rig " << r << " field " << f << " value " << i);
          REQUIRE(same_float((*fa[f])[i], (*fb[f])[i]));
        }
        worst = std::max(worst, std::fabs(double((*fa[f])[i]) - double((*fb[f])[i])));
      }
      INFO("rig " << r << " field " << f);
      CHECK(worst <= tolerance);
    }
  }
}

// `rigstream encode` of `raw` with `flags`, then `rigstream dump`.
RawSegment encode_then_dump(const CliTempDir& dir, const RawSegment& raw, std::vector<std::string> flags) {
  cli_write_file(dir.file("raw.json"), rigstream::tools::dump_json(raw));
  std::vector<std::string> args = {"encode", dir.file("raw.json"), "-o", dir.file("seg.json")};
  args.insert(args.end(), flags.begin(), flags.end());
  const CliResult encoded = run_cli(dir, args);
  INFO("encode stderr: " << encoded.err);
  REQUIRE(encoded.status == 0);
  CHECK(encoded.out.empty());
  const CliResult dumped = run_cli(dir, {"dump", dir.file("seg.json")});
  INFO("dump stderr: " << dumped.err);
  REQUIRE(dumped.status == 0);
  CHECK(dumped.err.empty());
  return parse_stdout(dumped);
}

const char kValidSegmentHead[] =
    "{\"version\":\"0.3.0\",\"header\":{\"startFrame\":0,\"endFrame\":1,\"fps\":30},"
    "\"rigs\":[{\"id\":\"a\",\"type\":\"ball\",\"name\":\"b\",\"numRot\":0,\"loc\":\"";

}  // namespace

TEST_CASE("dump agrees bit for bit with libzfp on independently generated segments", "[cli][differential]") {
  CliTempDir dir;
  std::mt19937_64 rng(20261213);
  const int kSegments = 150;
  for (int s = 0; s < kSegments; ++s) {
    const rigstream_test::RandomSegment segment = rigstream_test::random_segment(rng);
    cli_write_file(dir.file("random.json"), segment.json);
    const CliResult result = run_cli(dir, {"dump", dir.file("random.json")});
    std::string recipes;
    for (size_t r = 0; r < segment.rigs.size(); ++r) {
      for (int f = 0; f < 4; ++f) {
        if (segment.rigs[r].fields[f].expected.empty()) continue;
        recipes += "rigs[" + std::to_string(r) + "]." + rigstream::field_name(static_cast<rigstream::Field>(f)) +
                   ": " + segment.rigs[r].fields[f].recipe.describe() + "\n";
      }
    }
    INFO("segment " << s << " (fields: " << recipes << ")\nstderr: " << result.err);
    REQUIRE(result.status == 0);
    CHECK(result.err.empty());
    const RawSegment dumped = parse_stdout(result);
    CHECK(dumped.version == segment.version);
    CHECK(dumped.startFrame == segment.startFrame);
    CHECK(dumped.endFrame == segment.endFrame);
    CHECK(dumped.fps == segment.fps);
    REQUIRE(dumped.rigs.size() == segment.rigs.size());
    for (size_t r = 0; r < segment.rigs.size(); ++r) {
      const rigstream_test::RandomRig& want = segment.rigs[r];
      const RawRig& got = dumped.rigs[r];
      CHECK(got.id == want.id);
      CHECK(got.type == want.type);
      CHECK(got.name == want.name);
      CHECK(got.startFrame == want.startFrame);
      CHECK(got.endFrame == want.endFrame);
      CHECK(got.numRot == want.numRot);
      CHECK(got.numOff == want.numOff);
      CHECK(got.numLen == want.numLen);
      const std::vector<float>* arrays[4] = {&got.loc, &got.boneRot, &got.boneOff, &got.boneLen};
      for (int f = 0; f < 4; ++f) {
        INFO("rig " << r << " field " << f << ": " << want.fields[f].recipe.describe());
        CHECK(first_difference(want.fields[f].expected, *arrays[f]) == -1);
      }
    }
  }
}

TEST_CASE("dump reads a segment from standard input with -", "[cli]") {
  CliTempDir dir;
  std::mt19937_64 rng(7);
  const rigstream_test::RandomSegment segment = rigstream_test::random_segment(rng);
  cli_write_file(dir.file("in.json"), segment.json);
  const CliResult from_file = run_cli(dir, {"dump", dir.file("in.json")});
  const CliResult from_stdin = run_cli(dir, {"dump", "-"}, dir.file("in.json"));
  REQUIRE(from_file.status == 0);
  REQUIRE(from_stdin.status == 0);
  CHECK(from_stdin.out == from_file.out);
}

TEST_CASE("encode then dump stays within the accuracy tolerance in every layout", "[cli][roundtrip]") {
  CliTempDir dir;
  std::mt19937_64 rng(11);
  const RawSegment raw = smooth_raw_segment(rng, 30);
  for (const char* layout : {"auto", "1d", "2d", "3d"}) {
    for (double tolerance : {1e-4, 1e-2}) {
      INFO("layout " << layout << " tolerance " << tolerance);
      const RawSegment out = encode_then_dump(
          dir, raw, {"--layout", layout, "--tolerance", std::to_string(tolerance)});
      require_round_trip(raw, out, tolerance);
    }
  }
  const RawSegment wide = encode_then_dump(dir, raw, {"--double", "--tolerance", "1e-5"});
  require_round_trip(raw, wide, 1e-5);
}

TEST_CASE("encode then dump is exact in reversible mode, float32 and float64", "[cli][roundtrip]") {
  CliTempDir dir;
  std::mt19937_64 rng(12);
  RawSegment raw = smooth_raw_segment(rng, 17);
  raw.rigs[0].loc[0] = -0.0f;
  raw.rigs[0].loc[1] = 1e-45f;        // smallest denormal
  raw.rigs[0].loc[2] = 3.4028235e38f;  // largest float
  require_round_trip(raw, encode_then_dump(dir, raw, {"--mode", "reversible"}), 0);
  require_round_trip(raw, encode_then_dump(dir, raw, {"--mode", "reversible", "--double"}), 0);
  require_round_trip(raw, encode_then_dump(dir, raw, {"--mode", "reversible", "--layout", "3d"}), 0);
}

TEST_CASE("encode honours precision and rate modes, as info reports", "[cli][roundtrip]") {
  CliTempDir dir;
  std::mt19937_64 rng(13);
  const RawSegment raw = smooth_raw_segment(rng, 12);
  // Precision 32 on float32 input of magnitude <= 10: each block keeps all its bit planes.
  require_round_trip(raw, encode_then_dump(dir, raw, {"--mode", "precision", "--precision", "32"}), 1e-5);
  const CliResult info_precision = run_cli(dir, {"info", dir.file("seg.json")});
  REQUIRE(info_precision.status == 0);
  CHECK(info_precision.out.find(rigstream::zfp::mode_name(rigstream::zfp::Mode::fixed_precision)) != std::string::npos);
  CHECK(info_precision.out.find("precision 32 bit planes") != std::string::npos);

  const RawSegment rate = encode_then_dump(dir, raw, {"--mode", "rate", "--rate", "16", "--layout", "2d"});
  require_round_trip(raw, rate, 0.05);
  const CliResult info_rate = run_cli(dir, {"info", dir.file("seg.json")});
  REQUIRE(info_rate.status == 0);
  CHECK(info_rate.out.find(rigstream::zfp::mode_name(rigstream::zfp::Mode::fixed_rate)) != std::string::npos);
  CHECK(info_rate.out.find("rate 16 bits/value") != std::string::npos);
  CHECK(info_rate.out.find("(2D)") != std::string::npos);
}

TEST_CASE("info summarises rigs, ranges and compression", "[cli]") {
  CliTempDir dir;
  std::mt19937_64 rng(14);
  const RawSegment raw = smooth_raw_segment(rng, 30);
  encode_then_dump(dir, raw, {"--tolerance", "1e-3"});
  const CliResult info = run_cli(dir, {"info", dir.file("seg.json")});
  INFO(info.out << info.err);
  REQUIRE(info.status == 0);
  CHECK(info.out.find("3 rigs") != std::string::npos);
  CHECK(info.out.find("frames 121..148 (28)") != std::string::npos);
  CHECK(info.out.find(rigstream::zfp::mode_name(rigstream::zfp::Mode::fixed_accuracy)) != std::string::npos);
  CHECK(info.out.find("tolerance 2^-10") != std::string::npos);  // 1e-3 rounds down to 2^-10
  CHECK(info.out.find("ratio") != std::string::npos);
}

TEST_CASE("decode --repeat reports throughput and prints no data", "[cli]") {
  CliTempDir dir;
  std::mt19937_64 rng(15);
  cli_write_file(dir.file("a.json"), rigstream_test::random_segment(rng).json);
  cli_write_file(dir.file("b.json"), rigstream_test::random_segment(rng).json);
  const CliResult result = run_cli(dir, {"decode", dir.file("a.json"), dir.file("b.json"), "--repeat", "3"});
  INFO(result.err);
  REQUIRE(result.status == 0);
  CHECK(result.out.find("6 segments") != std::string::npos);
  CHECK(result.out.find("MB/s of JSON") != std::string::npos);
  CHECK(result.out.find("values/s") != std::string::npos);
  CHECK(result.out.find("segments/s") != std::string::npos);
  const CliResult fresh = run_cli(dir, {"decode", "--no-reuse", dir.file("a.json"), "--repeat=2"});
  INFO(fresh.err);
  REQUIRE(fresh.status == 0);
  CHECK(fresh.out.find("2 segments") != std::string::npos);
}

TEST_CASE("a corrupt field exits 1 with one error line naming its path", "[cli][errors]") {
  CliTempDir dir;
  SECTION("bad base64 character") {
    cli_write_file(dir.file("bad.json"), std::string(kValidSegmentHead) + "AAA*\"}]}");
  }
  SECTION("not a zfp stream") {
    cli_write_file(dir.file("bad.json"), std::string(kValidSegmentHead) + "AAAAAAAAAAAAAAAA\"}]}");
  }
  SECTION("a truncated zfp stream") {
    std::vector<float> loc = {1, 2, 3, 4, 5, 6};
    rigstream::tools::ZfpSettings settings;
    std::vector<uint8_t> stream = rigstream::tools::compress_field(loc.data(), 6, 3, 2, settings);
    REQUIRE(stream.size() > 16);
    stream.resize(stream.size() - 8);
    cli_write_file(dir.file("bad.json"), std::string(kValidSegmentHead) +
                                             rigstream_test::random_segment_base64(stream) + "\"}]}");
  }
  SECTION("a stream with the wrong value count") {
    std::vector<float> loc = {1, 2, 3};
    rigstream::tools::ZfpSettings settings;
    std::vector<uint8_t> stream = rigstream::tools::compress_field(loc.data(), 3, 3, 1, settings);
    cli_write_file(dir.file("bad.json"), std::string(kValidSegmentHead) +
                                             rigstream_test::random_segment_base64(stream) + "\"}]}");
  }
  require_single_error_line(run_cli(dir, {"dump", dir.file("bad.json")}), "rigstream: error: rigs[0].loc: ");
  require_single_error_line(run_cli(dir, {"info", dir.file("bad.json")}), "rigstream: error: rigs[0].loc: ");
  require_single_error_line(run_cli(dir, {"decode", dir.file("bad.json")}), "rigstream: error: rigs[0].loc: ");
}

TEST_CASE("input errors without a JSON path name the file", "[cli][errors]") {
  CliTempDir dir;
  cli_write_file(dir.file("syntax.json"), "{\"version\": ");
  require_single_error_line(run_cli(dir, {"dump", dir.file("syntax.json")}),
                            "rigstream: error: " + dir.file("syntax.json") + ": ");
  require_single_error_line(run_cli(dir, {"dump", dir.file("missing.json")}),
                            "rigstream: error: " + dir.file("missing.json") + ": cannot open");
  cli_write_file(dir.file("big.json"), std::string(100, ' ') + "{}");
  require_single_error_line(run_cli(dir, {"dump", "--max-input-bytes", "50", dir.file("big.json")}),
                            "rigstream: error: " + dir.file("big.json") + ": ");
  cli_write_file(dir.file("version.json"),
                 "{\"version\":\"0.4.0\",\"header\":{\"startFrame\":0,\"endFrame\":0,\"fps\":30},\"rigs\":[]}");
  require_single_error_line(run_cli(dir, {"dump", dir.file("version.json")}), "rigstream: error: version: ");
  const CliResult relaxed = run_cli(dir, {"dump", "--any-version", dir.file("version.json")});
  CHECK(relaxed.status == 0);
  CHECK(relaxed.out.find("\"version\":\"0.4.0\"") != std::string::npos);
}

TEST_CASE("encode rejects a bad raw file with one error line", "[cli][errors]") {
  CliTempDir dir;
  cli_write_file(dir.file("raw.json"),
                 "{\"version\":\"0.3.0\",\"startFrame\":0,\"endFrame\":1,\"fps\":30,\"rigs\":"
                 "[{\"id\":\"a\",\"loc\":[1,2,3]}]}");
  const CliResult result = run_cli(dir, {"encode", dir.file("raw.json"), "-o", dir.file("out.json")});
  require_single_error_line(result, "rigstream: error: rigs[0].loc: ");
}

TEST_CASE("usage errors exit 2 and print nothing on stdout", "[cli][usage]") {
  CliTempDir dir;
  cli_write_file(dir.file("x.json"), "{}");
  const std::vector<std::vector<std::string>> cases = {
      {},
      {"frobnicate"},
      {"dump"},
      {"dump", dir.file("x.json"), dir.file("x.json")},
      {"dump", "--bogus", dir.file("x.json")},
      {"dump", "--max-rigs", "many", dir.file("x.json")},
      {"dump", dir.file("x.json"), "--max-frames"},
      {"info"},
      {"decode"},
      {"decode", dir.file("x.json"), "--repeat", "0"},
      {"decode", dir.file("x.json"), "--repeat"},
      {"encode"},
      {"encode", dir.file("x.json"), "--mode", "lossy"},
      {"encode", dir.file("x.json"), "--precision", "65"},
      {"encode", dir.file("x.json"), "--tolerance", "-1"},
      {"encode", dir.file("x.json"), "--rate", "0"},
      {"encode", dir.file("x.json"), "--layout", "4d"},
      {"encode", dir.file("x.json"), "-o"},
  };
  for (const auto& args : cases) {
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    INFO("rigstream " << joined);
    const CliResult result = run_cli(dir, args);
    CHECK(result.status == 2);
    CHECK(result.out.empty());
    CHECK(result.err.find("usage: rigstream") != std::string::npos);
  }
}

TEST_CASE("--help and --version succeed on stdout", "[cli][usage]") {
  CliTempDir dir;
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--help"}, {"dump", "--help"}, {"info", "--help"}, {"encode", "--help"}, {"decode", "--help"}}) {
    const CliResult result = run_cli(dir, args);
    CHECK(result.status == 0);
    CHECK(result.out.find("usage: rigstream") != std::string::npos);
  }
  const CliResult version = run_cli(dir, {"--version"});
  CHECK(version.status == 0);
  CHECK(version.out.rfind("rigstream 0.", 0) == 0);
}

TEST_CASE("corrupted segments never crash dump: exit 0 with JSON or exit 1 with one line", "[cli][errors]") {
  CliTempDir dir;
  std::mt19937_64 rng(31);
  const char alphabet[] = "AQgw+/=\"{}[],:0123456789-.e \\\x01\xff";
  int rejected = 0;
  const int kRounds = 200;
  for (int i = 0; i < kRounds; ++i) {
    std::string text = rigstream_test::random_segment(rng).json;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % text.size();
      switch (rng() % 4) {
        case 0: text[at] = alphabet[rng() % (sizeof alphabet - 1)]; break;
        case 1: text.erase(at, 1 + rng() % 16); break;
        case 2: text.insert(at, 1, alphabet[rng() % (sizeof alphabet - 1)]); break;
        default: text.resize(at); break;  // truncation
      }
      if (text.empty()) text = "{";
    }
    cli_write_file(dir.file("corrupt.json"), text);
    const CliResult result = run_cli(dir, {"dump", dir.file("corrupt.json")});
    INFO("round " << i << " stderr: " << result.err);
    REQUIRE((result.status == 0 || result.status == 1));
    if (result.status == 0) {
      CHECK(result.err.empty());
      CHECK(rigstream::tools::parse_dump_json(result.out).ok());
    } else {
      ++rejected;
      CHECK(result.out.empty());
      const std::vector<std::string> lines = result.err_lines();
      REQUIRE(lines.size() == 1);
      CHECK(lines[0].rfind("rigstream: error: ", 0) == 0);
    }
  }
  CHECK(rejected > kRounds / 2);
}
