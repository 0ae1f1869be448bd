// simdjson's kernels this machine can run, and running code under a chosen one: the WebAssembly
// modules run the portable "fallback" kernel, native builds the best one the CPU has, and the two
// split malformed text into tokens differently, so checks that must hold in both builds (the
// payload cut, docs/format.md "How a segment is parsed") run under each. Used by
// native_tests/test_payload_cut.cpp and the segment fuzz targets.
#pragma once

#include <vector>

#include "simdjson.h"

namespace rigstream_test {

// The kernel simdjson picked for this CPU and, when that is another, the fallback kernel.
inline std::vector<const simdjson::implementation*> json_kernels() {
  std::vector<const simdjson::implementation*> kernels{
      simdjson::get_available_implementations().detect_best_supported()};
  const simdjson::implementation* fallback = simdjson::get_available_implementations()["fallback"];
  if (fallback != nullptr && fallback->supported_by_runtime_system() && fallback != kernels[0])
    kernels.push_back(fallback);
  return kernels;
}

// Runs fn() with `kernel` active: parsers allocated meanwhile (every decode_segment makes its own)
// use it. The previous kernel is active again afterwards.
template <class Fn>
void with_json_kernel(const simdjson::implementation* kernel, Fn&& fn) {
  const simdjson::implementation* previous = simdjson::get_active_implementation().operator->();
  simdjson::get_active_implementation() = kernel;
  fn();
  simdjson::get_active_implementation() = previous;
}

}  // namespace rigstream_test
