// fuzz/replay_main.cpp — runs a fuzz target on files without libFuzzer, so every native build
// compiles the targets and ctest replays the checked-in corpus (fuzz/corpus/<target>/).
//
// Usage: <target> PATH...   Each PATH is a file, or a directory whose regular files are run in
// name order. A broken invariant aborts (the test fails); an unreadable path exits 2.
#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

bool read_whole(const std::string& path, std::vector<uint8_t>& out) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  out.clear();
  uint8_t buffer[65536];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) out.insert(out.end(), buffer, buffer + n);
  const bool ok = !std::ferror(f);
  std::fclose(f);
  return ok;
}

bool is_directory(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (const dirent* entry = readdir(d)) {
      const std::string path = dir + "/" + entry->d_name;
      struct stat st {};
      if (entry->d_name[0] != '.' && stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode))
        names.push_back(path);
    }
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

int main(int argc, char** argv) {
  size_t runs = 0;
  std::vector<uint8_t> bytes;
  for (int i = 1; i < argc; ++i) {
    const std::vector<std::string> paths =
        is_directory(argv[i]) ? files_in(argv[i]) : std::vector<std::string>{argv[i]};
    for (const std::string& path : paths) {
      if (!read_whole(path, bytes)) {
        std::fprintf(stderr, "replay: cannot read %s\n", path.c_str());
        return 2;
      }
      // An empty vector's data() may be null; libFuzzer always passes a valid pointer.
      const uint8_t empty = 0;
      LLVMFuzzerTestOneInput(bytes.empty() ? &empty : bytes.data(), bytes.size());
      ++runs;
    }
  }
  std::printf("replay: %zu inputs ran without a finding\n", runs);
  return 0;
}
