// tools/lib/segment_folder.h — the segment files of a folder as a sorted listing, for
// `rigstream manifest DIR [--watch]` (docs/cli.md).
//
// A producer writes one file per segment into a folder while the game goes on, without a
// manifest. A Watcher looks at the folder again and again: it remembers every file by name and
// stamp (size, mtime, inode), decodes a file with the real decoder only when it is new or has
// changed, and lists it only once it decodes. With wait_until_stable a file must also keep its
// stamp from one look to the next, so a file still being written is never listed half-written.
// Decoded segments are not kept, only their headers, so folders of thousands of files are cheap.
#pragma once

#include <csignal>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "rigstream/error.h"
#include "rigstream/segment.h"

namespace rigstream {
namespace tools {
namespace folder {

// What changes when a file is written to, replaced or truncated.
struct Stamp {
  uint64_t size = 0, inode = 0;
  int64_t mtime_ns = 0;
  bool operator==(const Stamp& o) const {
    return size == o.size && inode == o.inode && mtime_ns == o.mtime_ns;
  }
  bool operator!=(const Stamp& o) const { return !(*this == o); }
};

// The stamp of the regular file at `path`; false when there is none.
bool stamp_file(const std::string& path, Stamp& out);

struct Candidate {
  std::string name;
  Stamp stamp;
};

// The segment files of `dir`: regular files (or links to them) whose name ends in ".json",
// except "manifest.json"; temporary files ("manifest.json.tmp") do not end in ".json". In no
// particular order. Errors: invalid_argument with `dir` as the path.
Error list_candidates(const std::string& dir, std::vector<Candidate>& out);

// A segment file that decodes, and its header.
struct Listed {
  std::string name;
  int64_t startFrame = 0, endFrame = 0;
  double fps = 0;
};

// Orders by the header's startFrame, then endFrame, then file name.
void sort_listing(std::vector<Listed>& listing);

// Sentences (no prefix) about a sorted listing: each gap and overlap between a segment and the
// ones before it ("gap of 10 frames (30..39) between a.json (frames 0..29) and b.json (frames
// 40..69)"), and each fps that differs from the first segment's.
std::vector<std::string> continuity_notes(const std::vector<Listed>& sorted);

class Watcher {
 public:
  Watcher(std::string dir, const DecodeOptions& options, bool wait_until_stable);

  struct Poll {
    bool changed = false;              // the listing differs from the previous poll's
    Error folder_error;                // the folder could not be read: nothing else happened
    std::vector<std::string> errors;   // "<file>: <decoder error>", once per failure
    std::vector<std::string> notes;    // listed files that changed or vanished
  };

  // One look at the folder. Stops decoding early (leaving files pending) once `*stop` is set.
  Poll poll(const volatile std::sig_atomic_t* stop = nullptr);

  // Sorted by sort_listing; rebuilt only by a poll that changed it.
  const std::vector<Listed>& listing() const { return listing_; }
  bool settled() const;         // no file is waiting to be checked
  size_t failed_count() const;  // files left out because they do not decode
  uint64_t polls() const { return polls_; }

 private:
  enum class State { pending, listed, failed };
  struct Tracked {
    Stamp stamp;
    State state = State::pending;
    Listed header;
    uint64_t seen = 0;  // the poll that last saw the file
  };

  void check(const Candidate& file, Tracked& tracked, Poll& poll);
  void forget_vanished(Poll& poll);
  void rebuild_listing();

  std::string dir_;
  SegmentDecoder decoder_;
  bool wait_until_stable_;
  uint64_t polls_ = 0;
  std::unordered_map<std::string, Tracked> files_;
  std::vector<Listed> listing_;
};

}  // namespace folder
}  // namespace tools
}  // namespace rigstream
