// Resource limits against hostile segments (docs/format.md, "Limits"): tiny inputs that claim huge
// counts are rejected before the decoder allocates for them (peak memory measured, both in this
// process and in the CLI as a child process), extreme JSON nesting, 100k tiny rigs, frame ranges of
// 2^31, and limits changed by the caller through C++ and CLI flags (the C ABI's
// rs_decoder_set_limit is tested in test_c_api.cpp, the JS option in
// tests/node/malformed-corpus.test.mjs).
#include <catch2/catch.hpp>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zfp.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "rigstream/base64.h"
#include "rigstream/segment.h"
#include "support/cli_run.h"
#include "support/segment_builder.h"

using rigstream::DecodeOptions;
using rigstream::ErrorCode;

namespace {

// ---- peak memory ----------------------------------------------------------------------------

// A field of /proc/self/status in KiB ("VmHWM", "VmRSS"); -1 when unreadable.
long status_kib(const char* field) {
  std::ifstream in("/proc/self/status");
  const std::string prefix = std::string(field) + ":";
  for (std::string line; std::getline(in, line);)
    if (line.compare(0, prefix.size(), prefix) == 0) return std::stol(line.substr(prefix.size()));
  return -1;
}

// Resets the process's peak RSS to its current RSS (Linux: "5" into /proc/self/clear_refs).
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

// How far the process's resident memory peaked above its level before `work` ran, in KiB.
template <class Work>
long peak_growth_kib(Work&& work) {
  REQUIRE(reset_peak_rss());
  const long before = status_kib("VmRSS");
  work();
  const long peak = status_kib("VmHWM");
  REQUIRE(before > 0);
  REQUIRE(peak > 0);
  return peak - before;
}

// Runs `rigstream dump FILE` and returns the child's peak RSS in KiB (wait4's ru_maxrss).
long cli_dump_max_rss_kib(const std::string& file, int& exit_status) {
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(RIGSTREAM_CLI_PATH, "rigstream", "dump", file.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  REQUIRE(wait4(pid, &status, 0, &usage) == pid);
  exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return usage.ru_maxrss;
}

constexpr long kMiB = 1024;  // in KiB

// ---- hostile segments -----------------------------------------------------------------------

// A zfp stream that is only a full header claiming `count` float values in 1D (libzfp writes it).
std::vector<uint8_t> header_only_stream(size_t count) {
  zfp_field* field = zfp_field_1d(nullptr, zfp_type_float, count);
  zfp_stream* zfp = zfp_stream_open(nullptr);
  zfp_stream_set_accuracy(zfp, 1e-3);
  std::vector<uint8_t> buffer(64);
  bitstream* stream = stream_open(buffer.data(), buffer.size());
  zfp_stream_set_bit_stream(zfp, stream);
  zfp_stream_rewind(zfp);
  REQUIRE(zfp_write_header(zfp, field, ZFP_HEADER_FULL) != 0);
  zfp_stream_flush(zfp);
  buffer.resize(zfp_stream_compressed_size(zfp));
  zfp_field_free(field);
  zfp_stream_close(zfp);
  stream_close(stream);
  return buffer;
}

std::string b64(const std::vector<uint8_t>& bytes) { return rigstream::base64::encode(bytes.data(), bytes.size()); }

// One rig over frames 0..frames-1 whose loc stream claims frames*3 values and whose numRot and
// boneRot the caller chooses.
std::string claiming_segment(uint64_t frames, uint32_t num_rot, const std::string& bone_rot) {
  std::string text = "{\"version\":\"0.3.0\",\"header\":{\"startFrame\":0,\"endFrame\":" +
                     std::to_string(frames - 1) + ",\"fps\":30},\"rigs\":[{\"id\":\"a\",\"type\":\"x\"," +
                     "\"numRot\":" + std::to_string(num_rot) + ",\"loc\":\"" +
                     b64(header_only_stream(frames * 3)) + "\"";
  if (!bone_rot.empty()) text += ",\"boneRot\":\"" + bone_rot + "\"";
  return text + "}]}";
}

rigstream::Result<rigstream::Segment> decode(const std::string& text, const DecodeOptions& o = {}) {
  return rigstream::decode_segment(reinterpret_cast<const uint8_t*>(text.data()), text.size(), o);
}

// A rig JSON object with one frame of loc compressed by libzfp (3 values).
std::string tiny_rig(size_t index, const std::string& loc_b64) {
  return "{\"id\":\"r" + std::to_string(index) + "\",\"type\":\"ball\",\"loc\":\"" + loc_b64 + "\"}";
}

std::string rigs_segment(size_t count, const std::string& loc_b64) {
  std::string text = "{\"version\":\"0.3.0\",\"header\":{\"startFrame\":7,\"endFrame\":7,\"fps\":30},\"rigs\":[";
  text.reserve(text.size() + count * (loc_b64.size() + 40));
  for (size_t i = 0; i < count; ++i) {
    if (i) text += ',';
    text += tiny_rig(i, loc_b64);
  }
  return text + "]}";
}

// A segment under 1 KB whose loc stream claims more values than its bytes can hold must fail
// at that stream, with the process's peak memory growing by less than 4 MiB.
void check_loc_claim_rejected_small(const std::string& text) {
  REQUIRE(text.size() < 1024);
  rigstream::Error error;
  const long growth = peak_growth_kib([&] { error = decode(text).error(); });
  CHECK(error.code == ErrorCode::zfp_truncated);
  CHECK(error.path == "rigs[0].loc");
  CHECK(growth < 4 * kMiB);
}

}  // namespace

TEST_CASE("a 1 KB segment claiming billions of values is rejected without allocating",
          "[limits][memory]") {
  // 2^20 frames (the default max_frames) x 1000 rotations x 4 = 4.2e9 boneRot values. The loc
  // stream's header claims its 3 x 2^20 values in a few bytes, which is caught first: a block
  // costs at least a bit. (Limits on counts: test_segment.cpp's limit tests.)
  const std::string text = claiming_segment(uint64_t{1} << 20, 1000, "AAAA");
  check_loc_claim_rejected_small(text);

  // The same through the CLI: a child process whose whole life stays small.
  rigstream_test::CliTempDir dir;
  rigstream_test::cli_write_file(dir.file("huge.json"), text);
  rigstream_test::cli_write_file(dir.file("tiny.json"), claiming_segment(1, 0, ""));
  int status_tiny = 0, status_huge = 0;
  const long tiny = cli_dump_max_rss_kib(dir.file("tiny.json"), status_tiny);
  const long huge = cli_dump_max_rss_kib(dir.file("huge.json"), status_huge);
  CHECK(status_huge == 1);
  CHECK(status_tiny == 1);  // its loc claims 3 values but holds none: zfp_truncated
  CHECK(huge - tiny < 8 * kMiB);
}

TEST_CASE("a stream claiming more values than its bytes can encode is rejected before the arena "
          "is allocated",
          "[limits][memory]") {
  // Every zfp block costs at least one bit, so a 24-byte loc stream cannot hold 3 x 2^20
  // values: decode_segment must say so before it sizes the arena from the header (12 MiB here,
  // up to Limits::max_total_values x 4 = 512 MiB for a 1 KB input).
  const std::string text = claiming_segment(uint64_t{1} << 20, 0, "");
  check_loc_claim_rejected_small(text);
}

TEST_CASE("a frame range of 2^31 is limit_exceeded by default and by values once frames are allowed",
          "[limits]") {
  const std::string loc = "\"loc\":\"AAAA\"";
  const std::string text =
      R"({"version":"0.3.0","header":{"startFrame":-1073741824,"endFrame":1073741824,"fps":30},)"
      R"("rigs":[{"id":"a",)" + loc + "}]}";
  const long growth = peak_growth_kib([&] {
    const rigstream::Error error = decode(text).error();
    CHECK(error.code == ErrorCode::limit_exceeded);
    CHECK(error.path == "header.endFrame");
  });
  CHECK(growth < 4 * kMiB);

  DecodeOptions wide;
  wide.limits.max_frames = uint64_t{1} << 32;  // the caller allows the range...
  const rigstream::Error error = decode(text, wide).error();
  CHECK(error.code == ErrorCode::limit_exceeded);  // ...but 3 x (2^31 + 1) loc values are too many
  CHECK(error.path == "rigs[0].loc");

  // A rig may claim 2^31 frames of its own inside a header that allows them.
  const std::string rig_range =
      R"({"version":"0.3.0","header":{"startFrame":0,"endFrame":4294967295,"fps":30},)"
      R"("rigs":[{"id":"a","startFrame":0,"endFrame":2147483647,"numRot":1,)" + loc + "}]}";
  const rigstream::Error rig_error = decode(rig_range, wide).error();
  CHECK(rig_error.code == ErrorCode::limit_exceeded);
  CHECK(rig_error.path == "rigs[0].loc");
}

TEST_CASE("deep JSON nesting is limit_exceeded at the configured depth and never overflows the stack",
          "[limits][json]") {
  auto nested = [](size_t depth) {
    return R"({"version":"0.3.0","deep":)" + std::string(depth, '[') + std::string(depth, ']') +
           R"(,"header":{"startFrame":0,"endFrame":0,"fps":30},"rigs":[]})";
  };
  // The default limit (64, the root object being level 1) lets an unknown key nest 63 levels.
  CHECK(decode(nested(63)).ok());
  rigstream::Error error = decode(nested(64)).error();
  CHECK(error.code == ErrorCode::limit_exceeded);
  CHECK(error.path.compare(0, 5, "deep[") == 0);
  // Far past any recursion a stack could take: rejected, balanced or not.
  for (size_t depth : {size_t{100000}, size_t{1000000}}) {
    INFO("depth " << depth);
    const ErrorCode code = decode(nested(depth)).error().code;
    CHECK((code == ErrorCode::limit_exceeded || code == ErrorCode::json_syntax));
    const std::string open_only = "{\"deep\":" + std::string(depth, '[');
    CHECK(decode(open_only).error().code == ErrorCode::json_syntax);
  }
  // The caller raises the limit: 150 levels pass, 64 is no longer the cap.
  DecodeOptions deep;
  deep.limits.max_json_depth = 200;
  CHECK(decode(nested(150), deep).ok());
}

TEST_CASE("100k tiny rigs decode, one more is limit_exceeded, and the caller may lower the cap",
          "[limits][rigs]") {
  const segtest::Field loc = segtest::make_field({3}, 11);
  const std::string loc_b64 = segtest::to_base64(loc.bytes);
  const std::string text = rigs_segment(100000, loc_b64);
  auto result = decode(text);
  REQUIRE(result.ok());
  const rigstream::Segment& seg = result.value();
  REQUIRE(seg.rigs.size() == 100000);
  REQUIRE(seg.arena.size() == 300000);
  for (size_t i : {size_t{0}, size_t{4242}, size_t{99999}}) {
    const rigstream::Rig& rig = seg.rigs[i];
    CHECK(rig.id == "r" + std::to_string(i));
    const float* values = seg.data(rig.field(rigstream::Field::loc));
    for (size_t k = 0; k < 3; ++k) CHECK(values[k] == loc.expected[k]);
  }

  const rigstream::Error over = decode(rigs_segment(100001, loc_b64)).error();
  CHECK(over.code == ErrorCode::limit_exceeded);
  CHECK(over.path == "rigs");

  DecodeOptions few;
  few.limits.max_rigs = 1000;
  CHECK(decode(rigs_segment(1000, loc_b64), few).ok());
  const rigstream::Error lowered = decode(rigs_segment(1001, loc_b64), few).error();
  CHECK(lowered.code == ErrorCode::limit_exceeded);
  CHECK(lowered.path == "rigs");
}

TEST_CASE("CLI limit flags change the decoder's caps and bad values are usage errors", "[limits][cli]") {
  rigstream_test::CliTempDir dir;
  const std::string loc_b64 = segtest::to_base64(segtest::make_field({3}, 9).bytes);
  const std::string file = dir.file("two.json");
  rigstream_test::cli_write_file(file, rigs_segment(2, loc_b64));

  auto ok = rigstream_test::run_cli(dir, {"dump", "--max-rigs", "2", file});
  CHECK(ok.status == 0);
  auto limited = rigstream_test::run_cli(dir, {"dump", "--max-rigs", "1", file});
  CHECK(limited.status == 1);
  CHECK(limited.out.empty());
  REQUIRE(limited.err_lines().size() == 1);
  CHECK(limited.err_lines()[0].compare(0, 24, "rigstream: error: rigs: ") == 0);

  auto small_input = rigstream_test::run_cli(dir, {"dump", "--max-input-bytes", "100", file});
  CHECK(small_input.status == 1);
  CHECK(small_input.out.empty());
  CHECK(small_input.err_lines().size() == 1);

  // the rig objects sit at depth 3 and hold nothing deeper; "extra" adds two more levels
  const std::string deep_file = dir.file("deep.json");
  std::string deep = rigs_segment(1, loc_b64);
  deep.insert(deep.find("\"loc\""), "\"extra\":[[1]],");
  rigstream_test::cli_write_file(deep_file, deep);
  CHECK(rigstream_test::run_cli(dir, {"dump", "--max-json-depth", "5", deep_file}).status == 0);
  auto too_deep = rigstream_test::run_cli(dir, {"dump", "--max-json-depth", "4", deep_file});
  CHECK(too_deep.status == 1);
  REQUIRE(too_deep.err_lines().size() == 1);
  CHECK(too_deep.err_lines()[0].compare(0, 36, "rigstream: error: rigs[0].extra[0]: ") == 0);

  for (const char* bad : {"-1", "abc", "4294967296", ""}) {
    INFO("--max-rigs '" << bad << "'");
    auto usage = rigstream_test::run_cli(dir, {"dump", "--max-rigs", bad, file});
    CHECK(usage.status == 2);
    CHECK(usage.out.empty());
  }
}
