#!/usr/bin/env bash
# The SIMD kernels on another architecture: builds the zfp and base64 kernels alone for AArch64
# (Debian's cross compiler, cmake/aarch64-linux-gnu.cmake, -DRIGSTREAM_KERNELS_ONLY=ON) into
# build-aarch64/ and runs them under qemu-user:
#   - zfp: a corpus of random streams with libzfp's own decoded values, written on this machine
#     (rigstream_zfp_corpus_write, native build in build/): the NEON and the scalar kernel must
#     give libzfp's bits for every value, and a corpus with one bit changed must be refused;
#   - base64: the Catch2 base64 tests, whose SIMD cases compare the NEON loop with the scalar one.
# docs/zfp-decoder.md, "Kernels on other machines". Run by tools/test.sh; tools/setup.sh installs
# the cross compiler and qemu-user.
# Usage: tools/cross-check.sh [float cases] [double cases]   (default 3000 2000)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
float_cases="${1:-3000}"
double_cases="${2:-2000}"
jobs="$(nproc 2>/dev/null || echo 2)"

for tool in aarch64-linux-gnu-g++ qemu-aarch64; do
  command -v "$tool" >/dev/null || { echo "cross-check: $tool not found: run tools/setup.sh" >&2; exit 1; }
done

cmake --build build -j "$jobs" --target rigstream_zfp_corpus_write
if [ ! -f build-aarch64/CMakeCache.txt ]; then
  cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE="$root/cmake/aarch64-linux-gnu.cmake" \
    -DRIGSTREAM_KERNELS_ONLY=ON -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build build-aarch64 -j "$jobs"

corpus=build-aarch64/zfp-corpus.bin
build/rigstream_zfp_corpus_write "$corpus" --float "$float_cases" --double "$double_cases"
out="$(qemu-aarch64 build-aarch64/rigstream_zfp_corpus_check "$corpus")" || { echo "$out"; exit 1; }
echo "AArch64 (qemu-user): $out"
case "$out" in
  *"kernels scalar, neon "*) ;;
  *) echo "cross-check: the AArch64 build did not run the NEON zfp kernel" >&2; exit 1 ;;
esac

build/rigstream_zfp_corpus_write "$corpus.tampered" --float 20 --double 0 --flip-last-value >/dev/null
if qemu-aarch64 build-aarch64/rigstream_zfp_corpus_check "$corpus.tampered" >/dev/null; then
  echo "cross-check: the AArch64 checker accepted a corpus with a changed value" >&2
  exit 1
fi
echo "AArch64 (qemu-user): a corpus with one changed bit is refused, as it must be"

# The SIMD cases WARN (and pass trivially) when the build has no SIMD loop: that must not pass here.
tests="$(qemu-aarch64 build-aarch64/rigstream_kernel_tests 2>&1)" || { echo "$tests"; exit 1; }
if grep -q "no SIMD base64 kernel" <<<"$tests"; then
  echo "cross-check: the AArch64 build has no NEON base64 loop" >&2
  exit 1
fi
echo "AArch64 (qemu-user): base64 tests, NEON loop against the scalar one: $(tail -1 <<<"$tests")"
