// Segment streams: file names and output folders (tools/lib/simulate.h).
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "simulate.h"

namespace rigstream {
namespace tools {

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

}  // namespace tools
}  // namespace rigstream
