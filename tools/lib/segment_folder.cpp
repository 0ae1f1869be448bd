// The segment files of a folder (tools/lib/segment_folder.h).
#include "segment_folder.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <tuple>
#include <utility>

#include "dump_cli.h"
#include "dump_format.h"

namespace rigstream {
namespace tools {
namespace folder {
namespace {

bool ends_with(const std::string& text, const char* suffix) {
  const size_t n = std::strlen(suffix);
  return text.size() >= n && text.compare(text.size() - n, n, suffix) == 0;
}

bool is_segment_name(const std::string& name) {
  return ends_with(name, ".json") && name != "manifest.json";
}

Stamp stamp_of(const struct stat& st) {
  Stamp s;
  s.size = static_cast<uint64_t>(st.st_size);
  s.inode = static_cast<uint64_t>(st.st_ino);
  s.mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  return s;
}

struct DirCloser {
  void operator()(DIR* d) const { closedir(d); }
};

// "a.json (frames 0..29)"
std::string described(const Listed& s) {
  return s.name + " (frames " + std::to_string(s.startFrame) + ".." + std::to_string(s.endFrame) + ")";
}

std::string frames_between(const char* what, uint64_t count, int64_t first, int64_t last,
                           const Listed& a, const Listed& b) {
  return std::string(what) + " of " + std::to_string(count) + " frame" + (count == 1 ? "" : "s") +
         " (" + std::to_string(first) + ".." + std::to_string(last) + ") between " + described(a) +
         " and " + described(b);
}

std::string fps_text(double fps) {
  std::string text;
  append_json_double(text, fps);  // shortest round trip: 29.97, not 29.969999999999999
  return text;
}

// Decodes dir/name and keeps its header. Returns the stamp the file had after it was read, so
// the caller can tell a file that changed while it was read.
Error read_header(const std::string& dir, const std::string& name, SegmentDecoder& decoder,
                  Listed& out, Stamp& after) {
  const std::string path = dir + "/" + name;
  Result<std::string> text = read_input(path, decoder.options().limits.max_input_bytes);
  if (!stamp_file(path, after)) after = Stamp{};
  if (!text) {
    Error e = text.error();
    e.path.clear();  // the caller names the file
    return e;
  }
  const std::string& json = text.value();
  Result<Segment> segment = decoder.decode(reinterpret_cast<const uint8_t*>(json.data()), json.size());
  if (!segment) return segment.error();
  out.name = name;
  out.startFrame = segment.value().startFrame;
  out.endFrame = segment.value().endFrame;
  out.fps = segment.value().fps;
  return {};
}

}  // namespace

bool stamp_file(const std::string& path, Stamp& out) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  out = stamp_of(st);
  return true;
}

Error list_candidates(const std::string& dir, std::vector<Candidate>& out) {
  out.clear();
  std::unique_ptr<DIR, DirCloser> d(opendir(dir.c_str()));
  if (!d)
    return make_error(ErrorCode::invalid_argument, dir,
                      std::string("cannot read the folder (") + std::strerror(errno) + ")");
  const int fd = dirfd(d.get());
  while (const dirent* entry = readdir(d.get())) {
    const std::string name = entry->d_name;
    if (!is_segment_name(name)) continue;
    struct stat st {};
    // fstatat follows links, so a link to a segment counts; folders named *.json do not.
    if (fstatat(fd, name.c_str(), &st, 0) != 0 || !S_ISREG(st.st_mode)) continue;
    out.push_back({name, stamp_of(st)});
  }
  return {};
}

void sort_listing(std::vector<Listed>& listing) {
  std::sort(listing.begin(), listing.end(), [](const Listed& a, const Listed& b) {
    return std::tie(a.startFrame, a.endFrame, a.name) < std::tie(b.startFrame, b.endFrame, b.name);
  });
}

std::vector<std::string> continuity_notes(const std::vector<Listed>& sorted) {
  std::vector<std::string> notes;
  if (sorted.empty()) return notes;
  // The segment reaching furthest so far: a short segment inside a long one leaves no gap.
  const Listed* reach = &sorted[0];
  for (size_t i = 1; i < sorted.size(); ++i) {
    const Listed& next = sorted[i];
    // Unsigned differences are exact for any int64 frames.
    const uint64_t after_reach =
        static_cast<uint64_t>(next.startFrame) - static_cast<uint64_t>(reach->endFrame);
    if (next.startFrame > reach->endFrame && after_reach > 1) {
      notes.push_back(frames_between("gap", after_reach - 1, reach->endFrame + 1, next.startFrame - 1,
                                     *reach, next));
    } else if (next.startFrame <= reach->endFrame) {
      const int64_t last = std::min(reach->endFrame, next.endFrame);
      const uint64_t count = static_cast<uint64_t>(last) - static_cast<uint64_t>(next.startFrame) + 1;
      notes.push_back(frames_between("overlap", count, next.startFrame, last, *reach, next));
    }
    if (next.fps != sorted[0].fps)
      notes.push_back(next.name + " has fps " + fps_text(next.fps) + ", the manifest gives " +
                      fps_text(sorted[0].fps) + " (the first segment's)");
    if (next.endFrame > reach->endFrame) reach = &next;
  }
  return notes;
}

Watcher::Watcher(std::string dir, const DecodeOptions& options, bool wait_until_stable)
    : dir_(std::move(dir)), decoder_(options), wait_until_stable_(wait_until_stable) {}

bool Watcher::settled() const {
  for (const auto& entry : files_)
    if (entry.second.state == State::pending) return false;
  return true;
}

size_t Watcher::failed_count() const {
  size_t n = 0;
  for (const auto& entry : files_) n += entry.second.state == State::failed;
  return n;
}

// Decodes a file whose stamp held since the previous poll (or a new one, without the wait).
void Watcher::check(const Candidate& file, Tracked& tracked, Poll& poll) {
  Listed header;
  Stamp after;
  const Error error = read_header(dir_, file.name, decoder_, header, after);
  if (wait_until_stable_ && after != file.stamp) {  // written to while read: look again later
    tracked.stamp = after;
    return;
  }
  if (error.code != ErrorCode::ok) {
    tracked.state = State::failed;
    poll.errors.push_back(file.name + ": " + error.to_string());
    return;
  }
  tracked.state = State::listed;
  tracked.header = std::move(header);
  poll.changed = true;
}

void Watcher::forget_vanished(Poll& poll) {
  for (auto it = files_.begin(); it != files_.end();) {
    if (it->second.seen == polls_) {
      ++it;
      continue;
    }
    if (it->second.state == State::listed) {
      poll.changed = true;
      poll.notes.push_back(it->first + " was removed; it is no longer listed");
    }
    it = files_.erase(it);
  }
}

void Watcher::rebuild_listing() {
  listing_.clear();
  for (const auto& entry : files_)
    if (entry.second.state == State::listed) listing_.push_back(entry.second.header);
  sort_listing(listing_);
}

Watcher::Poll Watcher::poll(const volatile std::sig_atomic_t* stop) {
  Poll poll;
  std::vector<Candidate> found;
  if (Error e = list_candidates(dir_, found); e.code != ErrorCode::ok) {
    poll.folder_error = e;
    return poll;
  }
  ++polls_;
  for (const Candidate& file : found) {
    auto [it, is_new] = files_.try_emplace(file.name);
    Tracked& tracked = it->second;
    tracked.seen = polls_;
    const bool changed = !is_new && tracked.stamp != file.stamp;
    if (changed && tracked.state == State::listed) {
      poll.changed = true;
      poll.notes.push_back(file.name + " changed after it was listed; it is left out until it "
                                       "decodes again (listed segments should never change)");
    }
    if (is_new || changed) {
      tracked.stamp = file.stamp;
      tracked.state = State::pending;  // a failed file is retried once it changes
      if (wait_until_stable_) continue;
    }
    if (tracked.state == State::pending && !(stop && *stop)) check(file, tracked, poll);
  }
  forget_vanished(poll);
  if (poll.changed) rebuild_listing();
  return poll;
}

}  // namespace folder
}  // namespace tools
}  // namespace rigstream
