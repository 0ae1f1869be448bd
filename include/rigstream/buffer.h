// rigstream/buffer.h — vectors whose resize() leaves new elements uninitialised.
//
// The decoder overwrites every element of its output and scratch buffers before reading them,
// so zero-filling them first (what std::vector<T>::resize does) is pure cost: for a 2.5 MB
// arena it was about a sixth of a native decode (perf, bench/README-wasm.md).
#pragma once

#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace rigstream {

// std::allocator, except that value-initialisation (resize(n), vector(n)) default-initialises:
// trivial types such as float and uint8_t are left as they were.
template <class T>
class DefaultInitAllocator : public std::allocator<T> {
 public:
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible<U>::value) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// Decoded floats and decoded bytes: the contents are only meaningful once written.
using FloatBuffer = std::vector<float, DefaultInitAllocator<float>>;
using ByteBuffer = std::vector<uint8_t, DefaultInitAllocator<uint8_t>>;

}  // namespace rigstream
