// tools/lib/segment_list.h — turning a command-line PATH into the segment files it stands for:
// a segment file, a manifest (docs/manifest.md) or a folder of segments, ordered by startFrame.
// Shared by the CLI subcommands that read whole streams (`metrics`, and any listing command).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigstream/error.h"

namespace rigstream {
namespace tools {

struct SegmentSource {
  std::string path;
  int64_t startFrame = 0, endFrame = 0;  // the manifest's range, or the segment header's
};

// What a JSON text looks like at its top level, without decoding any stream.
struct JsonPeek {
  bool manifest = false;  // an object with a `segments` array and no `rigs` (docs/manifest.md)
  bool header = false;    // `header.startFrame` and `header.endFrame` are integers
  int64_t startFrame = 0, endFrame = 0;
};
Result<JsonPeek> peek_json(const std::string& text);

// The segments a manifest lists (read by parse_manifest of manifest.h), uris resolved relative
// to the manifest's folder (absolute paths and file: uris are kept; http(s) uris are an error:
// the tools read local files only), ordered by startFrame (stable). Any invalid entry is an
// error whose message starts with its JSON path (`segments[3].endFrame: ...`).
Result<std::vector<SegmentSource>> manifest_segments(const std::string& manifest_path,
                                                     const std::string& text);

// The segment files of a folder: the files `rigstream manifest` considers (folder::
// list_candidates: regular `*.json` files but manifest.json) that are not manifests, ordered by
// header startFrame, then by name. Each file is read once to peek at its
// header (within max_bytes). A .json file that is neither a segment header nor a manifest is an
// error naming it.
Result<std::vector<SegmentSource>> folder_segments(const std::string& dir, uint64_t max_bytes);

// PATH as the user gave it: a folder (folder_segments), a manifest (manifest_segments) or one
// segment file. Every error's path is the file it concerns (so report_error prints
// `rigstream: error: <file>: <what>`).
Result<std::vector<SegmentSource>> resolve_segments(const std::string& path, uint64_t max_bytes);

}  // namespace tools
}  // namespace rigstream
