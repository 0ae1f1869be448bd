// Segment stream manifests (tools/lib/manifest.h).
#include "manifest.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <random>
#include <utility>

#include "dump_format.h"
#include "simdjson.h"

namespace rigstream {
namespace tools {
namespace {

namespace od = simdjson::ondemand;

void append_entry(std::string& out, const ManifestEntry& e) {
  out += "{\"uri\":";
  append_json_string(out, e.uri);
  out += ",\"startFrame\":";
  append_json_int(out, e.startFrame);
  out += ",\"endFrame\":";
  append_json_int(out, e.endFrame);
  out += '}';
}

Error field_error(ErrorCode code, const std::string& path, const char* what) {
  return make_error(code, path, what);
}

// A manifest field of the wrong kind: a JSON type error, or malformed JSON.
Error read_error(simdjson::error_code code, const std::string& path, const char* what) {
  if (code == simdjson::INCORRECT_TYPE || code == simdjson::NUMBER_OUT_OF_RANGE)
    return field_error(ErrorCode::wrong_type, path, what);
  return field_error(ErrorCode::json_syntax, path, simdjson::error_message(code));
}

Error parse_entry(od::value value, const std::string& path, ManifestEntry& entry) {
  od::object object;
  if (auto code = value.get_object().get(object)) return read_error(code, path, "must be an object");
  bool has_uri = false, has_start = false, has_end = false;
  for (auto result : object) {
    od::field field;
    std::string_view key;
    if (auto code = std::move(result).get(field)) return read_error(code, path, "bad member");
    if (auto code = field.unescaped_key().get(key)) return read_error(code, path, "bad key");
    if (key == "uri") {
      std::string_view uri;
      if (auto code = field.value().get_string().get(uri))
        return read_error(code, path + ".uri", "must be a string");
      entry.uri.assign(uri);
      has_uri = !uri.empty();
    } else if (key == "startFrame" || key == "endFrame") {
      const bool start = key == "startFrame";
      int64_t frame = 0;
      if (auto code = field.value().get_int64().get(frame))
        return read_error(code, path + "." + std::string(key), "must be an integer frame");
      (start ? entry.startFrame : entry.endFrame) = frame;
      (start ? has_start : has_end) = true;
    }
  }
  if (!has_uri) return field_error(ErrorCode::missing_key, path + ".uri", "must be a non-empty string");
  if (!has_start) return field_error(ErrorCode::missing_key, path + ".startFrame", "is required");
  if (!has_end || entry.endFrame < entry.startFrame)
    return field_error(ErrorCode::bad_value, path + ".endFrame",
                       "must be an integer frame >= startFrame");
  return {};
}

Error parse_segments(od::value value, std::vector<ManifestEntry>& out) {
  od::array array;
  if (auto code = value.get_array().get(array)) return read_error(code, "segments", "must be an array");
  for (auto element : array) {
    od::value item;
    const std::string path = "segments[" + std::to_string(out.size()) + "]";
    if (auto code = element.get(item)) return read_error(code, path, "bad entry");
    out.emplace_back();
    if (Error e = parse_entry(item, path, out.back()); e.code != ErrorCode::ok) return e;
  }
  return {};
}

Error parse_number(od::value value, const char* path, double low, double high, double& out) {
  if (auto code = value.get_double().get(out)) return read_error(code, path, "must be a number");
  if (!(out > low && out <= high)) return field_error(ErrorCode::bad_value, path, "is out of range");
  return {};
}

// One top-level field (unknown ones are skipped); the flags record which were given.
Error parse_root_field(std::string_view key, od::value value, Manifest& m, bool& has_version,
                       bool& has_segments, bool& has_end_list) {
  if (key == "version") {
    int64_t version = 0;
    has_version = true;
    if (value.get_int64().get(version) || version != 1)
      return field_error(ErrorCode::bad_value, "version", "unsupported manifest version (expected 1)");
  } else if (key == "type") {
    std::string_view type;
    if (auto code = value.get_string().get(type)) return read_error(code, "type", "must be a string");
    if (type != "recorded" && type != "live")
      return field_error(ErrorCode::bad_value, "type", "must be \"recorded\" or \"live\"");
    m.type.assign(type);
  } else if (key == "fps") {
    m.has_fps = true;
    return parse_number(value, "fps", 0, 1000, m.fps);
  } else if (key == "targetLatency") {
    return parse_number(value, "targetLatency", 0, 1e9, m.targetLatency);
  } else if (key == "endList") {
    has_end_list = true;
    if (auto code = value.get_bool().get(m.endList))
      return read_error(code, "endList", "must be true or false");
  } else if (key == "push") {
    std::string_view push;
    if (auto code = value.get_string().get(push)) return read_error(code, "push", "must be a string");
    m.push.assign(push);
  } else if (key == "stream") {
    std::string_view stream;
    if (auto code = value.get_string().get(stream)) return read_error(code, "stream", "must be a string");
    if (stream.empty() || stream.size() > kMaxStreamId)
      return field_error(ErrorCode::bad_value, "stream", "must be a non-empty string of at most 256 bytes");
    m.stream.assign(stream);
  } else if (key == "segments") {
    has_segments = true;
    return parse_segments(value, m.segments);
  }
  return {};
}

}  // namespace

std::string manifest_json(const Manifest& m) {
  std::string out = "{\"version\":1,\"type\":";
  append_json_string(out, m.type);
  if (m.has_fps) {
    out += ",\"fps\":";
    append_json_double(out, m.fps);
  }
  out += ",\"segments\":[";
  for (size_t i = 0; i < m.segments.size(); ++i) {
    out += i ? ",\n" : "\n";
    append_entry(out, m.segments[i]);
  }
  out += "],\"endList\":";
  out += m.endList ? "true" : "false";
  if (m.targetLatency > 0) {
    out += ",\"targetLatency\":";
    append_json_double(out, m.targetLatency);
  }
  if (!m.push.empty()) {
    out += ",\"push\":";
    append_json_string(out, m.push);
  }
  if (!m.stream.empty()) {
    out += ",\"stream\":";
    append_json_string(out, m.stream);
  }
  return out + "}\n";
}

std::string new_stream_id() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  std::random_device entropy;
  const uint64_t bits = (uint64_t{entropy()} << 32) ^ entropy();
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(bits));
  return std::string(stamp) + "-" + hex;
}

Result<Manifest> parse_manifest(const std::string& text) {
  const simdjson::padded_string padded(text);
  od::parser parser;
  od::document doc;
  if (auto code = parser.iterate(padded).get(doc))
    return field_error(ErrorCode::json_syntax, "", simdjson::error_message(code));
  od::object root;
  if (auto code = doc.get_object().get(root))
    return read_error(code, "", "a manifest must be a JSON object");
  Manifest m;
  m.has_fps = false;
  bool has_version = false, has_segments = false, has_end_list = false;
  for (auto result : root) {
    od::field field;
    std::string_view key;
    if (auto code = std::move(result).get(field)) return read_error(code, "", "bad member");
    if (auto code = field.unescaped_key().get(key)) return read_error(code, "", "bad key");
    Error e = parse_root_field(key, field.value(), m, has_version, has_segments, has_end_list);
    if (e.code != ErrorCode::ok) return e;
  }
  if (!has_version) return field_error(ErrorCode::missing_key, "version", "is required (1)");
  if (!has_segments) return field_error(ErrorCode::missing_key, "segments", "is required");
  if (!has_end_list) m.endList = m.type == "recorded";
  return m;
}

std::string uri_for_file_name(const std::string& name) {
  static const char kKept[] = "-._~!$&'()*+,;=@";
  std::string out;
  for (unsigned char c : name) {
    const bool alnum = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    if (alnum || (c != '\0' && std::strchr(kKept, c) != nullptr)) {
      out += static_cast<char>(c);
    } else {
      char escaped[4];
      std::snprintf(escaped, sizeof escaped, "%%%02X", c);
      out += escaped;
    }
  }
  return out;
}

bool write_file_atomic(const std::string& path, const std::string& content, std::string& error) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    error = "cannot write '" + tmp + "': " + std::strerror(errno);
    return false;
  }
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed || std::rename(tmp.c_str(), path.c_str()) != 0) {
    error = "cannot write '" + path + "': " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace tools
}  // namespace rigstream
