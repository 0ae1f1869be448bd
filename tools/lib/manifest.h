// tools/lib/manifest.h — segment stream manifests (docs/manifest.md, version 1): writing,
// reading back, atomic replacement. Used by `rigstream simulate` and `rigstream manifest`.
//
// {"version":1,"type":"recorded"|"live","fps":30,
//  "segments":[{"uri":"seg-00000.json","startFrame":0,"endFrame":29}],"endList":true}
// uris are relative to the manifest. A live manifest is rewritten atomically (temp + rename)
// after each segment, with endList false until the stream ends.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigstream/error.h"

namespace rigstream {
namespace tools {

struct ManifestEntry {
  std::string uri;
  int64_t startFrame = 0, endFrame = 0;
};

struct Manifest {
  std::string type = "recorded";  // "recorded" or "live"
  bool has_fps = true;            // false: "fps" is left out (no segment to take it from yet)
  double fps = 30;
  std::vector<ManifestEntry> segments;
  bool endList = true;
  double targetLatency = 0;  // seconds; written only when > 0
  std::string push;          // written only when not empty
  // Live: the identity of this run of the stream (docs/manifest.md, "Restarts"); a writer that
  // starts over writes a new one. Written only when not empty; at most kMaxStreamId bytes.
  std::string stream;
};

constexpr size_t kMaxStreamId = 256;

// A fresh stream identity: the UTC start time and 64 random bits ("20261216T204500Z-9f3c…"),
// so two runs of a writer never share one.
std::string new_stream_id();

// The manifest as JSON text, one segment per line, ending in a newline.
std::string manifest_json(const Manifest& manifest);

// Reads a manifest back (what manifest_json writes, or any valid version 1 manifest). Unknown
// fields are dropped. Errors: json_syntax, wrong_type, bad_value, missing_key, with the path of
// the offending field ("segments[3].endFrame").
Result<Manifest> parse_manifest(const std::string& text);

// A file name as a relative URI: every byte outside RFC 3986's unreserved characters and
// "!$&'()*+,;=@" percent-encoded ("seg 1.json" -> "seg%201.json"; ':' too, which would
// otherwise read as a scheme).
std::string uri_for_file_name(const std::string& name);

// Writes `content` to `path` through `path.tmp` and rename(), so readers never see half a file.
bool write_file_atomic(const std::string& path, const std::string& content, std::string& error);

}  // namespace tools
}  // namespace rigstream
