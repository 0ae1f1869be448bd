// rigstream/zfp_decoder.h — a decoder of the zfp 1.0 compressed format (codec version 5), written
// from zfp's published algorithm. It produces bit-identical values to libzfp's zfp_decompress for
// every stream libzfp writes: float32 and float64 fields in 1 to 4 dimensions, in fixed-rate,
// fixed-precision, fixed-accuracy, reversible and expert modes.
//
// Safe for untrusted input: it never reads outside [data, data + size), checks every header field,
// and reports truncated streams and bytes after the final 64-bit stream word as errors. The caller
// allocates the output after read_header() has told it (and its limits have accepted) the shape.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "rigstream/error.h"

namespace rigstream {
namespace zfp {

enum class ScalarType : uint8_t { float32, float64 };

// How a stream chose its bit budget; `expert` is any parameter set the short forms do not name.
enum class Mode : uint8_t { fixed_rate, fixed_precision, fixed_accuracy, reversible, expert };

const char* mode_name(Mode mode) noexcept;

struct Params {
  uint32_t minbits = 1;      // fewest bits a block may use (padding)
  uint32_t maxbits = 16658;  // most bits a block may use
  uint32_t maxprec = 64;     // most bit planes coded
  int32_t minexp = -1074;    // smallest bit plane exponent coded; minexp < -1074 means reversible
};

struct Header {
  ScalarType type = ScalarType::float32;
  uint32_t dims = 1;               // 1..4
  uint64_t size[4] = {0, 0, 0, 0}; // nx, ny, nz, nw (x fastest); unused dimensions are 0
  Params params;
  Mode mode = Mode::expert;
  uint32_t header_bits = 0;        // bits the header occupies before the first block (0: header-less)

  uint64_t value_count() const;    // product of the used sizes (read_header guarantees no overflow)
};

// Parses a full zfp header (magic, field metadata, compression mode) at the start of `data`.
// Errors: zfp_bad_magic (no "zfp" + codec 5), zfp_truncated, zfp_bad_header (integer scalar types,
// parameters outside zfp's ranges, a value count above `max_values`).
Result<Header> read_header(const uint8_t* data, size_t size, uint64_t max_values);

// A header for a stream without one (docs/format.md, "Header-less streams"): a 1D field of `count`
// values with the given parameters, decoded from bit 0.
Header headerless(ScalarType type, uint64_t count, const Params& params);

// Fewest bits a stream with this header can occupy: every block takes at least one bit (and at
// least minbits). Lets a caller reject a stream too short for its declared shape before it
// allocates the output (a few bytes may otherwise claim millions of values).
uint64_t minimum_stream_bits(const Header& header);
// zfp_truncated (with a message) when `size` bytes cannot hold such a stream, else ok.
Error check_stream_size(const Header& header, size_t size);

// The block kernel a decode uses. `automatic` is the build's default: the 128-bit SIMD kernel
// (SSE2, NEON or WASM SIMD) where the target has one and the build does not force the scalar one
// (CMake option RIGSTREAM_ZFP_SCALAR). Native builds hold both kernels so that tests and fuzz
// targets can compare them; each WebAssembly module holds only its default. All kernels give
// the same bits.
enum class Kernel : uint8_t { automatic, simd, scalar };
bool kernel_available(Kernel kernel) noexcept;
const char* kernel_name(Kernel kernel) noexcept;  // "sse2", "neon", "wasm-simd128", "scalar"

// Decodes the blocks that follow the header into `out` (`out_count` must equal value_count()).
// Float64 fields are rounded to float32 by decode_to_float. Errors: zfp_truncated,
// zfp_trailing_data, invalid_argument (wrong out_count, or a kernel this build does not hold).
Error decode_to_float(const uint8_t* data, size_t size, const Header& header, float* out,
                      uint64_t out_count, Kernel kernel = Kernel::automatic);
// The same into doubles: exact for both scalar types (tests compare float64 fields bit for bit).
Error decode_to_double(const uint8_t* data, size_t size, const Header& header, double* out,
                       uint64_t out_count, Kernel kernel = Kernel::automatic);

// Parameters of the short mode forms, as libzfp's zfp_stream_set_* functions choose them.
Params rate_params(uint32_t maxbits);
Params precision_params(uint32_t maxprec);
Params accuracy_params(int32_t minexp);
Params reversible_params();
// What zfp_stream_set_accuracy / zfp_stream_set_rate (unaligned) compute from user values.
int32_t minexp_for_tolerance(double tolerance);  // tolerance <= 0 gives -1074 (lossless planes)
uint32_t maxbits_for_rate(double rate, uint32_t dims, ScalarType type);

}  // namespace zfp
}  // namespace rigstream
