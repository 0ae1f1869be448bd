#!/usr/bin/env bash
# `npm test`: installs what is missing, builds, and runs every test suite.
#   1. native Catch2 suite (ctest), Release build in build/
#   2. the same suite under AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/
#   3. the zfp and base64 kernels built for AArch64, their NEON code run under qemu-user (tools/cross-check.sh)
#   4. node --test suites (npm package through WASM), when present
#   5. browser tests (playwright-core + Debian chromium), when present
#   6. every libFuzzer target for FUZZ_SECONDS (default 30) seconds under ASan + UBSan
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash tools/setup.sh
jobs="$(nproc 2>/dev/null || echo 2)"

echo "== native build and tests (build/)"
bash tools/native-build.sh build
ctest --test-dir build --output-on-failure -j "$jobs"

echo "== sanitizer build and tests (build-asan/)"
bash tools/native-build.sh build-asan -DRIGSTREAM_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs"

echo "== the SIMD kernels on AArch64 under qemu-user: zfp (NEON, scalar) against libzfp's bits, base64 NEON against scalar"
bash tools/cross-check.sh

if [ -f tools/test-js.sh ]; then
  echo "== JavaScript tests"
  bash tools/test-js.sh
fi

if [ -f tools/fuzz.sh ]; then
  echo "== fuzzing: every libFuzzer target for a bounded time (ASan + UBSan)"
  FUZZ_SECONDS="${FUZZ_SECONDS:-30}" bash tools/fuzz.sh
fi
