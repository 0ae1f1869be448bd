// The zfp corpus file: streams libzfp wrote and the values libzfp decoded from them, so that a
// decoder built for another architecture (where libzfp is not at hand, e.g. AArch64 under
// qemu-user) can be held to libzfp's bits. docs/zfp-decoder.md, "Kernels on other machines".
//
// Layout (little-endian, the byte order of every target rigstream builds for):
//   "RSZFPC1\n"                       8 bytes
//   u32 case count
//   per case: u8 scalar type (0 float32, 1 float64), u32 stream size, the stream (full header),
//             u64 value count, the values as libzfp gave them (4 or 8 bytes each)
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace zfpcorpus {

constexpr char kMagic[8] = {'R', 'S', 'Z', 'F', 'P', 'C', '1', '\n'};
// Bounds that keep a damaged file from asking for absurd allocations.
constexpr uint32_t kMaxStreamBytes = 64u << 20;
constexpr uint64_t kMaxValues = uint64_t{16} << 20;

struct Case {
  bool is_float = true;
  std::vector<uint8_t> stream;
  std::vector<uint8_t> values;  // value count x (4 or 8) bytes

  uint64_t value_count() const { return values.size() / (is_float ? 4 : 8); }
};

template <class T>
void put(std::vector<uint8_t>& out, T v) {
  uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  out.insert(out.end(), bytes, bytes + sizeof(T));
}

inline std::vector<uint8_t> serialize(const std::vector<Case>& cases) {
  std::vector<uint8_t> out(kMagic, kMagic + sizeof kMagic);
  put<uint32_t>(out, static_cast<uint32_t>(cases.size()));
  for (const Case& c : cases) {
    put<uint8_t>(out, c.is_float ? 0 : 1);
    put<uint32_t>(out, static_cast<uint32_t>(c.stream.size()));
    out.insert(out.end(), c.stream.begin(), c.stream.end());
    put<uint64_t>(out, c.value_count());
    out.insert(out.end(), c.values.begin(), c.values.end());
  }
  return out;
}

// Reads a corpus; on a malformed file returns false with `error` saying where.
class Reader {
 public:
  explicit Reader(const std::vector<uint8_t>& bytes) : bytes_(bytes) {}

  bool parse(std::vector<Case>& cases, std::string& error) {
    if (bytes_.size() < sizeof kMagic || std::memcmp(bytes_.data(), kMagic, sizeof kMagic) != 0)
      return fail(error, "not a zfp corpus (magic RSZFPC1 missing)");
    pos_ = sizeof kMagic;
    uint32_t count = 0;
    if (!get(count)) return fail(error, "truncated case count");
    for (uint32_t i = 0; i < count; ++i) {
      Case c;
      uint8_t type = 0;
      uint32_t stream_size = 0;
      uint64_t value_count = 0;
      const std::string where = "case " + std::to_string(i) + ": ";
      if (!get(type) || type > 1) return fail(error, where + "bad scalar type");
      c.is_float = type == 0;
      if (!get(stream_size) || stream_size > kMaxStreamBytes || !take(c.stream, stream_size))
        return fail(error, where + "truncated or oversized stream");
      if (!get(value_count) || value_count > kMaxValues ||
          !take(c.values, value_count * (c.is_float ? 4 : 8)))
        return fail(error, where + "truncated or oversized values");
      cases.push_back(std::move(c));
    }
    if (pos_ != bytes_.size()) return fail(error, "bytes after the last case");
    return true;
  }

 private:
  template <class T>
  bool get(T& v) {
    if (bytes_.size() - pos_ < sizeof(T)) return false;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool take(std::vector<uint8_t>& out, uint64_t n) {
    if (bytes_.size() - pos_ < n) return false;
    out.assign(bytes_.begin() + static_cast<std::ptrdiff_t>(pos_),
               bytes_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
    pos_ += n;
    return true;
  }
  static bool fail(std::string& error, const std::string& what) {
    error = what;
    return false;
  }

  const std::vector<uint8_t>& bytes_;
  size_t pos_ = 0;
};

inline bool read_file(const char* path, std::vector<uint8_t>& out) {
  std::FILE* f = std::fopen(path, "rb");
  if (!f) return false;
  uint8_t buffer[1 << 16];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) out.insert(out.end(), buffer, buffer + n);
  const bool ok = !std::ferror(f);
  std::fclose(f);
  return ok;
}

}  // namespace zfpcorpus
