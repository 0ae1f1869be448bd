// Random zfp test cases: fields of every shape (1-4 dimensions, awkward sizes), kind of values
// (smooth, noisy, specials, denormals, huge) and compression mode libzfp offers. Shared by the
// differential tests and the corpus writer of the cross-architecture check (native_tests/cross/).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "rigstream/zfp_decoder.h"
#include "zfp_oracle.h"

namespace zfpcases {

using oracle::ZfpConfig;

enum class DataKind { smooth, noisy, constant, zeros, special, tiny, huge, mixed };

template <class T>
inline std::vector<T> make_values(std::mt19937_64& rng, size_t count, DataKind kind) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<T> v(count);
  const double phase = unit(rng) * 3, freq = 0.05 + std::abs(unit(rng)) * 0.5;
  for (size_t i = 0; i < count; ++i) {
    double x = 0;
    switch (kind) {
      case DataKind::smooth: x = std::sin(phase + freq * double(i)) * 2.5 + 0.1 * double(i % 7); break;
      case DataKind::noisy: x = unit(rng) * std::pow(10.0, unit(rng) * 3); break;
      case DataKind::constant: x = 0.7071067811865476; break;
      case DataKind::zeros: x = (i % 5 == 0) ? -0.0 : 0.0; break;
      case DataKind::tiny: x = unit(rng) * double(std::numeric_limits<T>::denorm_min()) * 1000; break;
      case DataKind::huge: x = unit(rng) * double(std::numeric_limits<T>::max()) * 0.5; break;
      case DataKind::mixed: x = unit(rng) * std::ldexp(1.0, int(unit(rng) * 60)); break;
      case DataKind::special: {
        const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                                   std::numeric_limits<double>::infinity(),
                                   -std::numeric_limits<double>::infinity(),
                                   double(std::numeric_limits<T>::denorm_min()),
                                   double(std::numeric_limits<T>::min()),
                                   -double(std::numeric_limits<T>::max()), -0.0, 1.0};
        x = (i % 3 == 0) ? specials[rng() % 8] : unit(rng);
        break;
      }
    }
    v[i] = static_cast<T>(x);
  }
  return v;
}

inline ZfpConfig random_config(std::mt19937_64& rng, bool is_float) {
  ZfpConfig c;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  switch (rng() % 5) {
    case 0: c.kind = ZfpConfig::Kind::rate; c.rate = (rng() % 3 == 0) ? double(1 + rng() % 64) : 0.5 + unit(rng) * 40; break;
    case 1: c.kind = ZfpConfig::Kind::precision; c.precision = 1 + uint32_t(rng() % 64); break;
    case 2: c.kind = ZfpConfig::Kind::accuracy; c.tolerance = std::pow(10.0, -12 + unit(rng) * 14); break;
    case 3: c.kind = ZfpConfig::Kind::reversible; break;
    default:
      c.kind = ZfpConfig::Kind::expert;
      c.minbits = (rng() % 8 == 0) ? 1 : 1 + uint32_t(rng() % 600);
      c.maxbits = (rng() % 8 == 0) ? c.minbits + uint32_t(rng() % 12) : c.minbits + uint32_t(rng() % 3000);
      c.maxprec = 1 + uint32_t(rng() % 64);
      c.minexp = (rng() % 8 == 0) ? -1075 : int32_t(rng() % 80) - (is_float ? 60 : 70);
      break;
  }
  return c;
}

inline std::vector<size_t> random_shape(std::mt19937_64& rng) {
  const size_t dims = 1 + rng() % 4;
  const size_t limit[] = {0, 300, 40, 13, 7};
  std::vector<size_t> shape(dims);
  for (auto& n : shape) n = 1 + rng() % limit[dims];
  return shape;
}

inline std::string shape_text(const std::vector<size_t>& s) {
  std::string t;
  for (size_t n : s) t += (t.empty() ? "" : "x") + std::to_string(n);
  return t;
}

// Expert budgets on which libzfp's own encoder and decoder disagree (reversible blocks with
// minbits > 1, maxbits below a block's exponent header): libzfp is no oracle there.
inline bool libzfp_is_oracle(const rigstream::zfp::Params& p, bool is_float) {
  const uint32_t exponent_header = 1 + (is_float ? 8 : 11);
  return !((p.minexp < -1074 && p.minbits > 1) || p.maxbits < exponent_header);
}

}  // namespace zfpcases
