// rigstream manifest DIR [--watch [--poll-ms N]] [--end] [--target-latency S] : turns a folder of
// segment files, as a producer writes them without a manifest, into DIR/manifest.json
// (docs/manifest.md, version 1; docs/cli.md). Recorded by default; --watch keeps it live while
// files arrive; --end or SIGINT/SIGTERM close a live one.
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <set>
#include <string>
#include <vector>

#include "commands.h"
#include "dump_cli.h"
#include "manifest.h"
#include "segment_folder.h"

namespace rigstream {
namespace cli {
namespace {

using tools::folder::Listed;
using tools::folder::Watcher;

constexpr int kLeftOut = 3;  // exit status: the manifest was written without some files

volatile std::sig_atomic_t g_stop = 0;
void on_stop_signal(int) { g_stop = 1; }

struct Settings {
  std::string dir;
  bool watch = false, end = false, poll_given = false;
  uint64_t poll_ms = 250;
  double target_latency = 0;  // 0: not written
  DecodeOptions decode;
  std::string stream;         // --watch: this watch's stream identity (written into the manifest)
};

std::string usage() {
  return std::string(
             "usage: rigstream manifest [OPTIONS] DIR [--watch [--poll-ms N]] [--end] "
             "[--target-latency S]\n"
             "Writes DIR/manifest.json (docs/manifest.md, version 1) listing the segment files of "
             "DIR\n"
             "(every *.json but manifest.json) that decode, ordered by the startFrame in each "
             "file's\n"
             "header; gaps, overlaps and files left out are reported on stderr.\n"
             "options:\n"
             "  --watch             keep running and keep a live manifest (\"type\": \"live\",\n"
             "                      \"endList\": false) as files are added; a file is listed once "
             "its\n"
             "                      size and mtime held for one poll and it decodes; SIGINT or "
             "SIGTERM\n"
             "                      write it with \"endList\": true and exit 0\n"
             "  --poll-ms N         with --watch: look at DIR every N ms (default 250)\n"
             "  --end               with --watch: stop once every file present is listed or "
             "reported,\n"
             "                      ending the manifest; alone: set \"endList\": true in the "
             "existing\n"
             "                      DIR/manifest.json (a --watch of DIR then ends too)\n"
             "  --target-latency S  write \"targetLatency\": S seconds (0 < S < 600)\n") +
         tools::kDecodeOptionsUsage +
         "exit status: 0 every segment file listed; 3 written, but files that do not decode were\n"
         "left out; 1 DIR or the manifest cannot be read or written; 2 usage error\n";
}

int parse_value(tools::ArgCursor& args, const std::string& text, Settings& s, bool& taken) {
  std::string value, problem;
  taken = true;
  if (args.take_value("--poll-ms", value, problem)) {
    s.poll_given = true;
    if (problem.empty() && (!tools::parse_u64(value, s.poll_ms) || s.poll_ms < 1 || s.poll_ms > 3600000))
      problem = "--poll-ms needs milliseconds from 1 to 3600000, got '" + value + "'";
  } else if (args.take_value("--target-latency", value, problem)) {
    if (problem.empty() && (!tools::parse_double(value, s.target_latency) ||
                            !(s.target_latency > 0 && s.target_latency < 600)))
      problem = "--target-latency needs seconds above 0 and below 600, got '" + value + "'";
  } else if (!tools::take_decode_option(args, s.decode, problem)) {
    taken = false;
  }
  return problem.empty() ? -1 : tools::usage_error(problem, text.c_str());
}

// Returns -1 when the command should go on, else its exit status.
int parse_arguments(int argc, char** argv, const std::string& text, Settings& s) {
  tools::ArgCursor args(argc, argv);
  std::vector<std::string> dirs;
  while (!args.done()) {
    if (args.take_end_of_options()) continue;
    if (!args.at_option()) {
      dirs.push_back(args.take());
      continue;
    }
    if (args.take_flag("--help")) {
      std::fputs(text.c_str(), stdout);
      return 0;
    }
    if (args.take_flag("--watch")) {
      s.watch = true;
      continue;
    }
    if (args.take_flag("--end")) {
      s.end = true;
      continue;
    }
    bool taken = false;
    if (int status = parse_value(args, text, s, taken); status >= 0) return status;
    if (!taken)
      return tools::usage_error("unknown option '" + std::string(args.current()) + "'", text.c_str());
  }
  if (dirs.size() != 1) return tools::usage_error("manifest takes exactly one DIR", text.c_str());
  if (s.poll_given && !s.watch) return tools::usage_error("--poll-ms needs --watch", text.c_str());
  s.dir = dirs[0];
  while (s.dir.size() > 1 && s.dir.back() == '/') s.dir.pop_back();
  return -1;
}

void print_line(const char* kind, const std::string& text) {
  std::string line = "rigstream: " + std::string(kind) + ": " + text;
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  line += '\n';
  std::fputs(line.c_str(), stderr);
}

// Prints what a poll found: every decode failure, and each note the first time it comes up
// (a watch recomputes the same gaps after every change).
class Reporter {
 public:
  void poll(const Watcher::Poll& poll, const char* consequence) {
    std::vector<std::string> errors = poll.errors;
    std::sort(errors.begin(), errors.end());  // by file name, whatever order the folder lists
    for (const std::string& error : errors) print_line("error", error + " (" + consequence + ")");
    for (const std::string& note : poll.notes) print_line("warning", note);
  }
  void notes(const std::vector<std::string>& notes) {
    for (const std::string& note : notes)
      if (said_.insert(note).second) print_line("warning", note);
  }
  // A poll of --watch: a folder that cannot be read is reported once until it can again.
  void watched(const Watcher::Poll& p, const Watcher& watcher) {
    const bool folder_failed = p.folder_error.code != ErrorCode::ok;
    if (folder_failed && !folder_failed_)
      print_line("error", p.folder_error.to_string() + " (still watching)");
    folder_failed_ = folder_failed;
    poll(p, "not listed; checked again when the file changes");
    if (p.changed) notes(tools::folder::continuity_notes(watcher.listing()));
  }

 private:
  std::set<std::string> said_;
  bool folder_failed_ = false;
};

std::string manifest_path(const Settings& s) { return s.dir + "/manifest.json"; }

tools::Manifest make_manifest(const std::vector<Listed>& sorted, bool live, bool ended,
                              const Settings& s) {
  tools::Manifest m;
  m.type = live ? "live" : "recorded";
  m.has_fps = !sorted.empty();  // the first segment's fps; none before there is one
  m.fps = sorted.empty() ? 0 : sorted.front().fps;
  for (const Listed& l : sorted)
    m.segments.push_back({tools::uri_for_file_name(l.name), l.startFrame, l.endFrame});
  m.endList = ended;
  m.targetLatency = s.target_latency;
  m.stream = live ? s.stream : std::string();
  return m;
}

bool write_manifest(const Settings& s, const tools::Manifest& m) {
  std::string error;
  if (tools::write_file_atomic(manifest_path(s), tools::manifest_json(m), error)) return true;
  print_line("error", error);
  return false;
}

// DIR/manifest.json as a watcher last left it, so that it can tell when someone else replaced it:
// `rigstream manifest DIR --end` run while the watch goes on ends the watch.
class OwnManifest {
 public:
  explicit OwnManifest(const Settings& s) : settings_(s) {
    tools::folder::stamp_file(manifest_path(s), seen_);  // a previous run's manifest is not news
  }

  bool write(const tools::Manifest& m) {
    if (!write_manifest(settings_, m)) return false;
    tools::folder::stamp_file(manifest_path(settings_), seen_);
    return true;
  }

  // The file changed since this watcher wrote (or last examined) it and now says endList true.
  bool ended_elsewhere() {
    tools::folder::Stamp now;
    if (!tools::folder::stamp_file(manifest_path(settings_), now) || now == seen_) return false;
    seen_ = now;
    Result<std::string> text = tools::read_input(manifest_path(settings_), uint64_t{256} << 20);
    if (!text) return false;
    Result<tools::Manifest> manifest = tools::parse_manifest(text.value());
    return manifest.ok() && manifest.value().endList;
  }

 private:
  const Settings& settings_;
  tools::folder::Stamp seen_;
};

bool is_directory(const std::string& dir) {
  struct stat st {};
  if (stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return true;
  print_line("error", dir + ": not a folder (" + (errno ? std::strerror(errno) : "not a directory") +
                          "); give the folder the segment files are written to");
  return false;
}

std::string summary(const std::vector<Listed>& sorted) {
  std::string text = std::to_string(sorted.size()) + " segment" + (sorted.size() == 1 ? "" : "s");
  if (!sorted.empty())
    text += ", frames " + std::to_string(sorted.front().startFrame) + ".." +
            std::to_string(sorted.back().endFrame);
  return text;
}

int run_recorded(const Settings& s) {
  Watcher watcher(s.dir, s.decode, /*wait_until_stable=*/false);
  const Watcher::Poll poll = watcher.poll();
  if (poll.folder_error.code != ErrorCode::ok) {
    print_line("error", poll.folder_error.to_string());
    return 1;
  }
  Reporter reporter;
  reporter.poll(poll, "left out of the manifest");
  reporter.notes(tools::folder::continuity_notes(watcher.listing()));
  if (!write_manifest(s, make_manifest(watcher.listing(), false, true, s))) return 1;
  std::printf("%s: %s\n", manifest_path(s).c_str(), summary(watcher.listing()).c_str());
  return watcher.failed_count() > 0 ? kLeftOut : 0;
}

// --end alone: the existing manifest, with endList true.
int run_end(const Settings& s) {
  const std::string path = manifest_path(s);
  Result<std::string> text = tools::read_input(path, uint64_t{256} << 20);
  if (!text) {
    print_line("error", path + ": " + text.error().message +
                            "; --end alone ends an existing manifest (write one with --watch first)");
    return 1;
  }
  Result<tools::Manifest> manifest = tools::parse_manifest(text.value());
  if (!manifest) {
    print_line("error", path + ": " + manifest.error().to_string() +
                            " (not a version 1 manifest; rewrite it with rigstream manifest DIR)");
    return 1;
  }
  tools::Manifest m = manifest.take();
  m.endList = true;
  if (s.target_latency > 0) m.targetLatency = s.target_latency;
  if (!write_manifest(s, m)) return 1;
  std::printf("%s: ended, %zu segments\n", path.c_str(), m.segments.size());
  return 0;
}

void install_stop_handlers(bool on) {
  struct sigaction action {};
  action.sa_handler = on ? on_stop_signal : SIG_DFL;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a signal cuts the sleep between polls short
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void sleep_ms(uint64_t ms) {
  timespec left{static_cast<time_t>(ms / 1000), static_cast<long>(ms % 1000) * 1000000};
  while (!g_stop && nanosleep(&left, &left) != 0 && errno == EINTR) {
  }
}

int run_watch(const Settings& given) {
  Settings s = given;
  s.stream = tools::new_stream_id();  // a watch started again is a new stream to its followers
  g_stop = 0;
  install_stop_handlers(true);
  Watcher watcher(s.dir, s.decode, /*wait_until_stable=*/true);
  OwnManifest own(s);
  Reporter reporter;
  bool dirty = true, ended_elsewhere = false;
  for (;;) {
    const Watcher::Poll poll = watcher.poll(&g_stop);
    reporter.watched(poll, watcher);
    dirty = dirty || poll.changed;
    // Checked right before a write, so that the live listing does not undo someone's end; the
    // files already there (the producer's last ones) are still listed before the watch closes.
    ended_elsewhere = ended_elsewhere || own.ended_elsewhere();
    const bool ending = s.end || ended_elsewhere;
    if (g_stop || (ending && watcher.polls() >= 2 && watcher.settled())) break;
    // Files present at the start are checked on the second poll: write no empty list before.
    if (dirty && !ending && watcher.polls() >= 2)
      dirty = !own.write(make_manifest(watcher.listing(), true, false, s));
    sleep_ms(s.poll_ms);
    if (g_stop) break;
  }
  install_stop_handlers(false);
  // Closed from outside, not by --end (whose status tells whether files were left out).
  const bool closed = g_stop != 0 || ended_elsewhere;
  if (!own.write(make_manifest(watcher.listing(), true, true, s))) return 1;
  return !closed && watcher.failed_count() > 0 ? kLeftOut : 0;
}

}  // namespace

int run_manifest(int argc, char** argv) {
  const std::string text = usage();
  Settings s;
  if (int status = parse_arguments(argc, argv, text, s); status >= 0) return status;
  errno = 0;
  if (!is_directory(s.dir)) return 1;
  if (s.watch) return run_watch(s);
  if (s.end) return run_end(s);
  return run_recorded(s);
}

}  // namespace cli
}  // namespace rigstream
