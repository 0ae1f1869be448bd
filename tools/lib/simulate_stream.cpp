// Segment streams: manifest JSON and atomic file writes (tools/lib/simulate.h).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>

#include "simulate.h"

namespace rigstream {
namespace tools {
namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') { out += '\\'; out += c; }
    else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else out += c;
  }
  return out + "\"";
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string manifest_json(const Manifest& m) {
  std::string out = "{\"version\":1,\"type\":" + json_string(m.type) + ",\"fps\":" + number(m.fps) +
                    ",\"segments\":[";
  for (size_t i = 0; i < m.segments.size(); ++i) {
    const ManifestEntry& e = m.segments[i];
    out += (i ? ",\n" : "\n") + std::string("{\"uri\":") + json_string(e.uri) +
           ",\"startFrame\":" + std::to_string(e.startFrame) + ",\"endFrame\":" + std::to_string(e.endFrame) + "}";
  }
  out += "],\"endList\":" + std::string(m.endList ? "true" : "false") + "}\n";
  return out;
}

std::string segment_uri(uint64_t index) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "seg-%05llu.json", static_cast<unsigned long long>(index));
  return buf;
}

bool make_directories(const std::string& dir, std::string& error) {
  if (dir.empty()) return true;
  std::string path;
  size_t start = 0;
  while (start <= dir.size()) {
    size_t slash = dir.find('/', start);
    if (slash == std::string::npos) slash = dir.size();
    path = dir.substr(0, slash);
    if (!path.empty() && mkdir(path.c_str(), 0755) != 0 && errno != EEXIST) {
      error = "cannot create directory '" + path + "': " + std::strerror(errno);
      return false;
    }
    start = slash + 1;
  }
  struct stat st;
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    error = "'" + dir + "' is not a directory";
    return false;
  }
  return true;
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
