// rigstream_zfp_corpus_check CORPUS
// Decodes every case of a corpus written by rigstream_zfp_corpus_write (zfp_corpus.h) with every
// zfp kernel this build holds and compares each value's bits with libzfp's: float32 fields with
// decode_to_float and decode_to_double, float64 fields with decode_to_double (and decode_to_float
// must be its rounding). Needs nothing but the decoder, so it runs where libzfp is not: built for
// AArch64 it checks the NEON kernel under qemu-user (tools/cross-check.sh). Exit 0: every kernel
// gave libzfp's bits for every case; 1: a mismatch or a decode error (the first one printed).
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cross/zfp_corpus.h"
#include "rigstream/zfp_decoder.h"

namespace {

using namespace rigstream;

template <class T>
T value_at(const std::vector<uint8_t>& bytes, uint64_t i) {
  T v;
  std::memcpy(&v, bytes.data() + i * sizeof(T), sizeof(T));
  return v;
}

template <class T>
bool same_bits(T a, T b) { return std::memcmp(&a, &b, sizeof(T)) == 0; }

// "" when the kernel reproduces libzfp's bits for this case, else what differs.
std::string check_case(const zfpcorpus::Case& c, zfp::Kernel kernel) {
  const auto header = zfp::read_header(c.stream.data(), c.stream.size(), zfpcorpus::kMaxValues);
  if (!header) return "read_header: " + header.error().message;
  const uint64_t n = header.value().value_count();
  if (n != c.value_count()) return "header holds " + std::to_string(n) + " values, the corpus " +
                                   std::to_string(c.value_count());
  if ((header.value().type == zfp::ScalarType::float32) != c.is_float) return "scalar type differs";
  std::vector<double> as_double(n);
  std::vector<float> as_float(n);
  Error e = zfp::decode_to_double(c.stream.data(), c.stream.size(), header.value(), as_double.data(), n, kernel);
  if (e.code != ErrorCode::ok) return "decode_to_double: " + e.message;
  e = zfp::decode_to_float(c.stream.data(), c.stream.size(), header.value(), as_float.data(), n, kernel);
  if (e.code != ErrorCode::ok) return "decode_to_float: " + e.message;
  for (uint64_t i = 0; i < n; ++i) {
    const bool exact = c.is_float
        ? same_bits(as_float[i], value_at<float>(c.values, i)) &&
              same_bits(as_double[i], static_cast<double>(value_at<float>(c.values, i)))
        : same_bits(as_double[i], value_at<double>(c.values, i)) &&
              same_bits(as_float[i], static_cast<float>(value_at<double>(c.values, i)));
    if (!exact) return "value " + std::to_string(i) + " differs from libzfp's";
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS\n", argv[0]);
    return 2;
  }
  std::vector<uint8_t> bytes;
  if (!zfpcorpus::read_file(argv[1], bytes)) {
    std::fprintf(stderr, "rigstream_zfp_corpus_check: cannot read %s\n", argv[1]);
    return 2;
  }
  std::vector<zfpcorpus::Case> cases;
  std::string error;
  if (!zfpcorpus::Reader(bytes).parse(cases, error)) {
    std::fprintf(stderr, "rigstream_zfp_corpus_check: %s: %s\n", argv[1], error.c_str());
    return 2;
  }
  if (cases.empty()) {
    std::fprintf(stderr, "rigstream_zfp_corpus_check: %s holds no cases\n", argv[1]);
    return 2;
  }
  std::string kernels;
  for (const zfp::Kernel kernel : {zfp::Kernel::scalar, zfp::Kernel::simd}) {
    if (!zfp::kernel_available(kernel)) continue;
    kernels += (kernels.empty() ? "" : ", ") + std::string(zfp::kernel_name(kernel));
    for (size_t i = 0; i < cases.size(); ++i) {
      const std::string failure = check_case(cases[i], kernel);
      if (!failure.empty()) {
        std::printf("FAIL: %s kernel, case %zu (%s): %s\n", zfp::kernel_name(kernel), i,
                    cases[i].is_float ? "float32" : "float64", failure.c_str());
        return 1;
      }
    }
  }
  std::printf("ok: %zu cases, kernels %s (default %s): every value has libzfp's bits\n", cases.size(),
              kernels.c_str(), zfp::kernel_name(zfp::Kernel::automatic));
  return 0;
}
