// `rigstream manifest DIR [--watch]` (tools/cli/cmd_manifest.cpp, docs/cli.md) run as the real
// binary on folders of segments written as the reference producer writes them (one file per
// segment, no manifest): ordering by the header, gaps and overlaps, files left out, exit
// statuses, and the live manifest of --watch as files arrive, are completed, and the stream ends.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "manifest.h"
#include "rigstream/segment.h"
#include "support/cli_run.h"
#include "support/producer_segment.h"

using namespace std::chrono_literals;
using rigstream::tools::Manifest;
using rigstream_test::CliProcess;
using rigstream_test::CliResult;
using rigstream_test::CliTempDir;
using rigstream_test::cli_read_file;
using rigstream_test::cli_write_file;
using rigstream_test::eventually;
using rigstream_test::run_cli;

namespace {

// A producer window of `frames` frames from `start` (rigs present unless `empty`).
std::string window(int64_t start, int64_t frames, bool empty = false, size_t nuls = 0) {
  return empty ? producer::empty_window(start, frames, nuls).json()
               : producer::match_window(start, frames, nuls).json();
}

Manifest read_manifest(const CliTempDir& dir) {
  const std::string text = cli_read_file(dir.file("manifest.json"));
  auto parsed = rigstream::tools::parse_manifest(text);
  INFO("manifest.json: " << text << "\n" << parsed.error().to_string());
  REQUIRE(parsed.ok());
  return parsed.take();
}

std::vector<std::string> uris(const Manifest& m) {
  std::vector<std::string> out;
  for (const auto& s : m.segments) out.push_back(s.uri);
  return out;
}

bool lists(const CliTempDir& dir, const std::string& name) {
  return cli_read_file(dir.file("manifest.json")).find("\"" + name + "\"") != std::string::npos;
}

std::vector<std::string> lines_with(const std::vector<std::string>& lines, const std::string& part) {
  std::vector<std::string> out;
  for (const std::string& line : lines)
    if (line.find(part) != std::string::npos) out.push_back(line);
  return out;
}

bool contains_all(const std::string& line, const std::vector<std::string>& parts) {
  for (const std::string& part : parts)
    if (line.find(part) == std::string::npos) return false;
  return true;
}

std::vector<std::string> err_lines(const CliProcess& process) {
  CliResult result;
  result.err = process.err();
  return result.err_lines();
}

std::string decoder_error(const std::string& text) {
  auto result = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(text.data()), text.size());
  REQUIRE_FALSE(result.ok());
  return result.error().to_string();
}

}  // namespace

TEST_CASE("manifest orders segments by the frames in their headers, not their names",
          "[cli][manifest]") {
  CliTempDir dir;
  const std::string seg = dir.path() + "/segs";
  mkdir(seg.c_str(), 0755);
  auto put = [&](const std::string& name, int64_t start) {
    cli_write_file(seg + "/" + name, window(start, 5));
  };
  put("seg_0.json", 0);
  put("seg_5.json", 5);
  put("seg_10.json", 10);   // before seg_5.json by name, after it by frames
  put("seg_15.json", 15);
  put("seg_100.json", 20);  // its name lies: the header says 20
  put("zzz_first.json", -5);
  cli_write_file(seg + "/seg_25.json.tmp", "half a segment");  // not *.json: ignored
  cli_write_file(seg + "/notes.txt", "not a segment");
  for (int run = 0; run < 2; ++run) {  // the second run finds its own manifest.json and skips it
    CAPTURE(run);
    const CliResult r = run_cli(dir, {"manifest", seg});
    INFO("stderr: " << r.err);
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK(r.out == seg + "/manifest.json: 6 segments, frames -5..24\n");
    const std::string text = cli_read_file(seg + "/manifest.json");
    auto parsed = rigstream::tools::parse_manifest(text);
    REQUIRE(parsed.ok());
    const Manifest& m = parsed.value();
    CHECK(uris(m) == std::vector<std::string>{"zzz_first.json", "seg_0.json", "seg_5.json",
                                              "seg_10.json", "seg_15.json", "seg_100.json"});
    CHECK(m.segments[5].startFrame == 20);
    CHECK(m.segments[5].endFrame == 24);
    CHECK(m.segments[0].startFrame == -5);
    CHECK((m.type == "recorded" && m.endList && m.has_fps && m.fps == 30.0));
    CHECK(text.rfind("{\"version\":1,\"type\":\"recorded\",\"fps\":30,\"segments\":[\n", 0) == 0);
    CHECK(text.find("\"endList\":true}\n") != std::string::npos);
    CHECK(text.find("targetLatency") == std::string::npos);
  }
}

TEST_CASE("manifest reports each gap and overlap naming both files and the frames",
          "[cli][manifest]") {
  CliTempDir dir;
  cli_write_file(dir.file("seg_0.json"), window(0, 10));
  cli_write_file(dir.file("seg_10.json"), window(10, 10));
  cli_write_file(dir.file("seg_25.json"), window(25, 10));  // 20..24 in no segment
  cli_write_file(dir.file("seg_30.json"), window(30, 10));  // 30..34 in two
  const CliResult r = run_cli(dir, {"manifest", dir.path(), "--target-latency", "2.5"});
  INFO("stderr: " << r.err);
  CHECK(r.status == 0);  // gaps and overlaps are allowed (docs/manifest.md)
  const std::vector<std::string> lines = r.err_lines();
  REQUIRE(lines.size() == 2);
  CHECK(contains_all(lines[0], {"rigstream: warning: gap of 5 frames (20..24) between",
                                "seg_10.json (frames 10..19)", "seg_25.json (frames 25..34)"}));
  CHECK(contains_all(lines[1], {"rigstream: warning: overlap of 5 frames (30..34) between",
                                "seg_25.json (frames 25..34)", "seg_30.json (frames 30..39)"}));
  const Manifest m = read_manifest(dir);
  CHECK(m.segments.size() == 4);
  CHECK(m.targetLatency == 2.5);
}

TEST_CASE("manifest leaves out files that do not decode, reports each, and exits 3",
          "[cli][manifest][errors]") {
  CliTempDir dir;
  const std::string good = window(0, 10);
  cli_write_file(dir.file("seg_0.json"), good);
  const std::string cut = good.substr(0, good.size() / 2);
  cli_write_file(dir.file("seg_10.json"), cut);
  // Well-formed JSON whose first loc stream lost its last 8 characters: a decoder error.
  std::string damaged = window(20, 10);
  const size_t loc = damaged.find("\"loc\":\"") + 7;
  damaged.erase(damaged.find('"', loc) - 8, 8);
  cli_write_file(dir.file("seg_20.json"), damaged);
  cli_write_file(dir.file("empty.json"), "");
  const CliResult r = run_cli(dir, {"manifest", dir.path()});
  INFO("stderr: " << r.err);
  CHECK(r.status == 3);
  const std::vector<std::string> lines = r.err_lines();
  REQUIRE(lines.size() == 3);
  // One line each, with the decoder's own error after the file's name.
  const auto cut_line = lines_with(lines, "seg_10.json");
  const auto damaged_line = lines_with(lines, "seg_20.json");
  REQUIRE((cut_line.size() == 1 && damaged_line.size() == 1));
  CHECK(cut_line[0] == "rigstream: error: seg_10.json: " + decoder_error(cut) +
                           " (left out of the manifest)");
  CHECK(damaged_line[0] == "rigstream: error: seg_20.json: " + decoder_error(damaged) +
                               " (left out of the manifest)");
  CHECK(damaged_line[0].find(": rigs[0].loc: ") != std::string::npos);
  CHECK(lines_with(lines, "rigstream: error: empty.json: ").size() == 1);
  const Manifest m = read_manifest(dir);
  CHECK(uris(m) == std::vector<std::string>{"seg_0.json"});
}

TEST_CASE("manifest lists rigs-null and NUL-terminated segments with their frame ranges",
          "[cli][manifest]") {
  CliTempDir dir;
  cli_write_file(dir.file("seg_0.json"), window(0, 10));
  cli_write_file(dir.file("seg_10.json"), window(10, 10, /*empty=*/true));
  cli_write_file(dir.file("seg_20.json"), window(20, 10, false, /*nuls=*/1));
  cli_write_file(dir.file("seg_30.json"), window(30, 10, /*empty=*/true, 1));
  const CliResult r = run_cli(dir, {"manifest", dir.path()});
  INFO("stderr: " << r.err);
  CHECK(r.status == 0);
  CHECK(r.err.empty());
  const Manifest m = read_manifest(dir);
  REQUIRE(m.segments.size() == 4);
  CHECK((m.segments[1].uri == "seg_10.json" && m.segments[1].startFrame == 10 &&
         m.segments[1].endFrame == 19));
  CHECK((m.segments[3].startFrame == 30 && m.segments[3].endFrame == 39));
  CHECK(m.fps == 30.0);
}

TEST_CASE("manifest: file names become relative URIs", "[cli][manifest]") {
  CliTempDir dir;
  cli_write_file(dir.file("seg 1#a:b.json"), window(0, 3, true));
  const CliResult r = run_cli(dir, {"manifest", dir.path()});
  CHECK(r.status == 0);
  CHECK(uris(read_manifest(dir)) == std::vector<std::string>{"seg%201%23a%3Ab.json"});
}

TEST_CASE("manifest: usage errors exit 2, a bad DIR exits 1", "[cli][manifest][usage]") {
  CliTempDir dir;
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"manifest"},
        {"manifest", dir.path(), dir.path()},
        {"manifest", dir.path(), "--poll-ms", "50"},  // only with --watch
        {"manifest", dir.path(), "--watch", "--poll-ms", "0"},
        {"manifest", dir.path(), "--watch", "--poll-ms", "x"},
        {"manifest", dir.path(), "--target-latency", "0"},
        {"manifest", dir.path(), "--target-latency", "600"},
        {"manifest", dir.path(), "--frobnicate"}}) {
    CAPTURE(args.size(), args.back());
    const CliResult r = run_cli(dir, args);
    CHECK(r.status == 2);
    CHECK(r.out.empty());
    CHECK(r.err.find("usage: rigstream manifest") != std::string::npos);
  }
  const CliResult help = run_cli(dir, {"manifest", "--help"});
  CHECK(help.status == 0);
  CHECK(help.out.find("--watch") != std::string::npos);
  CHECK(help.out.find("exit status") != std::string::npos);
  for (const std::string& bad : {dir.file("missing"), dir.file("cli.stdout")}) {
    CAPTURE(bad);
    const CliResult r = run_cli(dir, {"manifest", bad});
    CHECK(r.status == 1);
    CHECK(r.out.empty());
    REQUIRE(r.err_lines().size() == 1);
    CHECK(r.err_lines()[0].rfind("rigstream: error: " + bad + ": ", 0) == 0);
  }
}

TEST_CASE("manifest --end alone ends an existing manifest and keeps the rest", "[cli][manifest]") {
  CliTempDir dir;
  const CliResult none = run_cli(dir, {"manifest", dir.path(), "--end"});
  CHECK(none.status == 1);
  CHECK(none.err.find("manifest.json") != std::string::npos);
  cli_write_file(dir.file("manifest.json"),
                 "{\"version\":1,\"type\":\"live\",\"fps\":25,\"segments\":[\n"
                 "{\"uri\":\"a.json\",\"startFrame\":0,\"endFrame\":24}],\"endList\":false,"
                 "\"targetLatency\":4}\n");
  const CliResult r = run_cli(dir, {"manifest", dir.path(), "--end"});
  INFO("stderr: " << r.err);
  CHECK(r.status == 0);
  CHECK(cli_read_file(dir.file("manifest.json")) ==
        "{\"version\":1,\"type\":\"live\",\"fps\":25,\"segments\":[\n"
        "{\"uri\":\"a.json\",\"startFrame\":0,\"endFrame\":24}],\"endList\":true,"
        "\"targetLatency\":4}\n");
  cli_write_file(dir.file("manifest.json"), "{\"version\":2,\"segments\":[]}");
  const CliResult bad = run_cli(dir, {"manifest", dir.path(), "--end"});
  CHECK(bad.status == 1);
  CHECK(bad.err.find("version") != std::string::npos);
}

TEST_CASE("manifest --watch lists a file written in two halves only once it is complete, and "
          "SIGINT ends the manifest",
          "[cli][manifest][watch]") {
  CliTempDir dir;
  const std::string first = window(0, 10), second = window(10, 10, false, 1);
  cli_write_file(dir.file("seg_0.json"), first);
  CliProcess watch(dir, {"manifest", dir.path(), "--watch", "--poll-ms", "50", "--target-latency", "3"});
  REQUIRE(eventually([&] { return lists(dir, "seg_0.json"); }, 10s));
  Manifest m = read_manifest(dir);
  CHECK((m.type == "live" && !m.endList && m.targetLatency == 3));
  const std::string stream = m.stream;  // this watch's identity, the same in every write
  CHECK(stream.size() > 17);

  const size_t half = second.size() / 2;
  cli_write_file(dir.file("seg_10.json"), second.substr(0, half));
  std::this_thread::sleep_for(400ms);  // 8 polls: long enough to find the half stable
  CHECK(!lists(dir, "seg_10.json"));
  {
    std::ofstream rest(dir.file("seg_10.json"), std::ios::binary | std::ios::app);
    rest << second.substr(half);
  }
  REQUIRE(eventually([&] { return lists(dir, "seg_10.json"); }, 10s));
  m = read_manifest(dir);
  CHECK(uris(m) == std::vector<std::string>{"seg_0.json", "seg_10.json"});
  CHECK(!m.endList);
  CHECK(m.stream == stream);

  watch.signal(SIGINT);
  CHECK(watch.wait(10s) == 0);
  m = read_manifest(dir);
  CHECK((m.type == "live" && m.endList));
  CHECK(m.segments.size() == 2);
  INFO("stderr: " << watch.err());
  // At most the stable half, reported once as not listed; nothing else.
  const std::vector<std::string> lines = err_lines(watch);
  CHECK(lines.size() <= 1);
  CHECK(lines_with(lines, "rigstream: error: seg_10.json: ").size() == lines.size());
  CHECK(watch.out().empty());
}

TEST_CASE("manifest --watch never lists a file written a little at a time before it is complete",
          "[cli][manifest][watch]") {
  CliTempDir dir;
  CliProcess watch(dir, {"manifest", dir.path(), "--watch", "--poll-ms", "50"});
  REQUIRE(eventually([&] { return !cli_read_file(dir.file("manifest.json")).empty(); }, 10s));
  const std::string text = window(100, 20);
  bool listed_early = false;
  {
    std::ofstream out(dir.file("seg_100.json"), std::ios::binary);
    for (size_t at = 0; at < text.size(); at += 97) {
      out << text.substr(at, 97) << std::flush;
      listed_early = listed_early || lists(dir, "seg_100.json");
      std::this_thread::sleep_for(3ms);
    }
  }
  CHECK(!listed_early);
  CHECK(eventually([&] { return lists(dir, "seg_100.json"); }, 10s));
  watch.signal(SIGTERM);
  CHECK(watch.wait(10s) == 0);
  CHECK(read_manifest(dir).endList);
}

TEST_CASE("manifest --watch retries a bad file once it changes, keeps listed files without "
          "decoding them again, and drops removed ones",
          "[cli][manifest][watch]") {
  CliTempDir dir;
  const std::string good = window(0, 10);
  cli_write_file(dir.file("seg_0.json"), good);
  cli_write_file(dir.file("seg_10.json"), "{\"not\":\"a segment\"}");
  CliProcess watch(dir, {"manifest", dir.path(), "--watch", "--poll-ms", "50"});
  REQUIRE(eventually([&] { return lists(dir, "seg_0.json"); }, 10s));
  REQUIRE(eventually([&] { return watch.err().find("seg_10.json") != std::string::npos; }, 10s));
  std::this_thread::sleep_for(300ms);
  // Reported once, however many polls find it unchanged.
  CHECK(lines_with(err_lines(watch), "seg_10.json").size() == 1);
  cli_write_file(dir.file("seg_10.json"), window(10, 10));
  REQUIRE(eventually([&] { return lists(dir, "seg_10.json"); }, 10s));

  // Listed files are remembered by size, mtime and inode: same-size junk written in place with
  // the old mtime is not decoded again, so it stays listed.
  struct stat before {};
  REQUIRE(stat(dir.file("seg_0.json").c_str(), &before) == 0);
  {
    std::fstream in_place(dir.file("seg_0.json"), std::ios::in | std::ios::out | std::ios::binary);
    in_place << std::string(good.size(), 'x');
  }
  const timespec times[2] = {before.st_atim, before.st_mtim};
  REQUIRE(utimensat(AT_FDCWD, dir.file("seg_0.json").c_str(), times, 0) == 0);
  std::this_thread::sleep_for(300ms);
  CHECK(lists(dir, "seg_0.json"));

  std::remove(dir.file("seg_10.json").c_str());
  CHECK(eventually([&] { return !lists(dir, "seg_10.json"); }, 10s));
  watch.signal(SIGINT);
  CHECK(watch.wait(10s) == 0);
  CHECK(uris(read_manifest(dir)) == std::vector<std::string>{"seg_0.json"});
}

TEST_CASE("manifest --end while a watch runs ends the watch with its full listing",
          "[cli][manifest][watch]") {
  CliTempDir dir;
  // A previous run's ended manifest is not an end of this run.
  cli_write_file(dir.file("manifest.json"),
                 "{\"version\":1,\"type\":\"live\",\"segments\":[],\"endList\":true}\n");
  cli_write_file(dir.file("seg_0.json"), window(0, 10));
  CliProcess watch(dir, {"manifest", dir.path(), "--watch", "--poll-ms", "50"});
  REQUIRE(eventually([&] { return lists(dir, "seg_0.json"); }, 10s));
  CHECK(!read_manifest(dir).endList);
  CHECK(watch.running());
  cli_write_file(dir.file("seg_10.json"), window(10, 10));
  const CliResult end = run_cli(dir, {"manifest", dir.path(), "--end"});
  CHECK(end.status == 0);
  CHECK(watch.wait(10s) == 0);  // it stopped by itself
  const Manifest m = read_manifest(dir);
  CHECK((m.type == "live" && m.endList));
  CHECK(uris(m) == std::vector<std::string>{"seg_0.json", "seg_10.json"});
  CHECK(!m.stream.empty());  // --end keeps the stream identity
  // A new watch of the same folder is a new stream to its followers.
  CliProcess again(dir, {"manifest", dir.path(), "--watch", "--poll-ms", "50"});
  REQUIRE(eventually([&] { const Manifest n = read_manifest(dir); return !n.endList && !n.stream.empty(); }, 10s));
  CHECK(read_manifest(dir).stream != m.stream);
  again.signal(SIGINT);
  CHECK(again.wait(10s) == 0);
}

TEST_CASE("manifest --watch --end stops once every file present is listed or reported",
          "[cli][manifest][watch]") {
  CliTempDir dir;
  cli_write_file(dir.file("seg_0.json"), window(0, 10));
  cli_write_file(dir.file("seg_10.json"), window(10, 10, true));
  CliProcess ok(dir, {"manifest", dir.path(), "--watch", "--end", "--poll-ms", "50"});
  CHECK(ok.wait(10s) == 0);
  Manifest m = read_manifest(dir);
  CHECK((m.type == "live" && m.endList && m.segments.size() == 2));
  cli_write_file(dir.file("seg_20.json"), "{}");
  CliProcess left_out(dir, {"manifest", dir.path(), "--watch", "--end", "--poll-ms", "50"});
  CHECK(left_out.wait(10s) == 3);
  CHECK(read_manifest(dir).segments.size() == 2);
}

TEST_CASE("manifest handles a folder of thousands of segments", "[cli][manifest][watch]") {
  CliTempDir dir;
  const int count = 3000;
  for (int i = 0; i < count; ++i)
    cli_write_file(dir.file("seg_" + std::to_string(i * 30) + ".json"),
                   "{\"header\":{\"endFrame\":" + std::to_string(i * 30 + 29) +
                       ",\"fps\":30.0,\"startFrame\":" + std::to_string(i * 30) +
                       "},\"rigs\":null,\"version\":\"0.3.0\"}");
  const auto start = std::chrono::steady_clock::now();
  const CliResult r = run_cli(dir, {"manifest", dir.path()});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(r.status == 0);
  CHECK(r.err.empty());
  CHECK(seconds < 20);
  const Manifest m = read_manifest(dir);
  REQUIRE(m.segments.size() == static_cast<size_t>(count));
  CHECK(m.segments[9].uri == "seg_270.json");  // by frames, not "seg_1..." by name
  CHECK(m.segments.back().endFrame == count * 30 - 1);

  CliProcess watch(dir, {"manifest", dir.path(), "--watch", "--poll-ms", "50"});
  auto live = [&] { return cli_read_file(dir.file("manifest.json")).find("\"live\"") != std::string::npos; };
  REQUIRE(eventually(live, 20s));
  cli_write_file(dir.file("seg_90000.json"), window(90000, 10));
  CHECK(eventually([&] { return lists(dir, "seg_90000.json"); }, 10s));
  watch.signal(SIGINT);
  CHECK(watch.wait(10s) == 0);
  CHECK(read_manifest(dir).segments.size() == static_cast<size_t>(count + 1));
}
