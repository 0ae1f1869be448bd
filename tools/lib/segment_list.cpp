// PATH -> ordered segment files (segment_list.h). simdjson On-Demand reads only the top-level
// keys and the header, skipping the rigs, so peeking at a large segment costs one scan.
#include "segment_list.h"

#include <sys/stat.h>

#include <simdjson.h>

#include <algorithm>

#include "dump_cli.h"
#include "manifest.h"
#include "segment_folder.h"

namespace rigstream {
namespace tools {
namespace {

namespace od = simdjson::ondemand;

Error fail(const std::string& file, const std::string& message) {
  return make_error(ErrorCode::bad_value, file, message);
}

Error syntax(const std::string& file, simdjson::error_code code) {
  return make_error(ErrorCode::json_syntax, file,
                    std::string("malformed JSON (") + simdjson::error_message(code) + ")");
}

bool read_int(od::value value, int64_t& out) { return value.get_int64().get(out) == simdjson::SUCCESS; }

// header.startFrame / endFrame, when both are integers.
bool read_header(od::value value, JsonPeek& peek) {
  od::object header;
  if (value.get_object().get(header)) return false;
  bool start = false, end = false;
  for (auto field : header) {
    std::string_view key;
    if (field.unescaped_key().get(key)) return false;
    if (key == "startFrame") start = read_int(field.value(), peek.startFrame);
    else if (key == "endFrame") end = read_int(field.value(), peek.endFrame);
  }
  return start && end;
}

bool is_directory(const std::string& path) {
  struct stat info;
  return stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

std::string folder_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash == 0 ? 1 : slash);
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// %XX escapes decoded (manifest writers percent-encode file names: "seg%201.json"); false for
// a malformed escape or an escaped NUL, which no file name can hold.
bool percent_decode(const std::string& in, std::string& out) {
  out.clear();
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out += in[i];
      continue;
    }
    const int hi = i + 2 < in.size() ? hex_value(in[i + 1]) : -1, lo = hi < 0 ? -1 : hex_value(in[i + 2]);
    if (lo < 0 || (hi == 0 && lo == 0)) return false;
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return true;
}

// A manifest uri as a local path (docs/manifest.md: resolved against the manifest).
bool resolve_uri(const std::string& folder, const std::string& uri, std::string& out) {
  if (uri.rfind("http://", 0) == 0 || uri.rfind("https://", 0) == 0) return false;
  std::string path;
  if (!percent_decode(uri.substr(0, uri.find_first_of("?#")), path) || path.empty()) return false;
  if (uri.rfind("file://", 0) == 0) {
    out = path.substr(7);
    return !out.empty() && out[0] == '/';
  }
  out = path[0] == '/' ? path : folder + "/" + path;
  return true;
}

void sort_by_start(std::vector<SegmentSource>& list) {
  std::stable_sort(list.begin(), list.end(), [](const SegmentSource& a, const SegmentSource& b) {
    return a.startFrame < b.startFrame;
  });
}

}  // namespace

Result<JsonPeek> peek_json(const std::string& text) {
  simdjson::padded_string padded(text);
  od::parser parser;
  od::document doc;
  if (auto code = parser.iterate(padded).get(doc)) return syntax("", code);
  od::object root;
  if (doc.get_object().get(root)) return make_error(ErrorCode::wrong_type, "", "not a JSON object");
  JsonPeek peek;
  bool segments = false, rigs = false;
  for (auto field : root) {
    std::string_view key;
    if (auto code = field.unescaped_key().get(key)) return syntax("", code);
    if (key == "header") peek.header = read_header(field.value(), peek);
    else if (key == "rigs") rigs = true;
    else if (key == "segments") segments = field.value().type() == od::json_type::array;
  }
  peek.manifest = segments && !rigs;
  return peek;
}

Result<std::vector<SegmentSource>> manifest_segments(const std::string& manifest_path,
                                                     const std::string& text) {
  // One reader of manifests (manifest.h); here only the uris become local paths.
  Result<Manifest> manifest = parse_manifest(text);
  if (!manifest) {
    const Error& e = manifest.error();
    return make_error(e.code, manifest_path, e.path.empty() ? e.message : e.path + ": " + e.message);
  }
  const std::string folder = folder_of(manifest_path);
  std::vector<SegmentSource> list;
  for (const ManifestEntry& entry : manifest.value().segments) {
    SegmentSource source{"", entry.startFrame, entry.endFrame};
    if (!resolve_uri(folder, entry.uri, source.path)) {
      return fail(manifest_path, "segments[" + std::to_string(list.size()) +
                                     "].uri: only local files can be read (a relative or absolute path, or file:///)");
    }
    list.push_back(std::move(source));
  }
  sort_by_start(list);
  return list;
}

Result<std::vector<SegmentSource>> folder_segments(const std::string& dir, uint64_t max_bytes) {
  // The same files `rigstream manifest` lists (segment_folder.h), ordered here by their headers.
  std::vector<folder::Candidate> candidates;
  if (Error e = folder::list_candidates(dir, candidates); e.code != ErrorCode::ok) return e;
  std::vector<std::string> names;
  for (const folder::Candidate& c : candidates) names.push_back(c.name);
  std::sort(names.begin(), names.end());  // the tie-break between equal startFrames
  std::vector<SegmentSource> list;
  for (const std::string& name : names) {
    const std::string path = dir + "/" + name;
    Result<std::string> text = read_input(path, max_bytes);
    if (!text) return text.error();
    Result<JsonPeek> peek = peek_json(text.value());
    if (!peek) return make_error(peek.error().code, path, peek.error().message);
    if (peek.value().manifest) continue;
    if (!peek.value().header) return fail(path, "not a segment: no integer header.startFrame and endFrame");
    list.push_back(SegmentSource{path, peek.value().startFrame, peek.value().endFrame});
  }
  if (list.empty()) return fail(dir, "no segment (*.json) in the folder");
  sort_by_start(list);
  return list;
}

Result<std::vector<SegmentSource>> resolve_segments(const std::string& path, uint64_t max_bytes) {
  if (is_directory(path)) return folder_segments(path, max_bytes);
  Result<std::string> text = read_input(path, max_bytes);
  if (!text) return text.error();
  Result<JsonPeek> peek = peek_json(text.value());
  // Not JSON, or not an object: one segment, whose decoding reports the problem exactly.
  if (peek && peek.value().manifest) return manifest_segments(path, text.value());
  SegmentSource one{path, 0, 0};
  if (peek && peek.value().header) one.startFrame = peek.value().startFrame, one.endFrame = peek.value().endFrame;
  return std::vector<SegmentSource>{one};
}

}  // namespace tools
}  // namespace rigstream
