#!/usr/bin/env bash
# Builds the WebAssembly decoder in both variants (build-wasm-simd/, build-wasm-scalar/) and
# assembles the npm package's dist/ (git-ignored): the JS wrapper and types from wasm/, the
# Emscripten glue and .wasm of each variant.
# Usage: tools/build-wasm.sh [--if-stale]   (--if-stale: do nothing when dist/ is newer than every input)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
dist="$root/dist"
stamp="$dist/.build-stamp"
inputs=(src include cmake CMakeLists.txt wasm tools/build-wasm.sh third_party/simdjson)

if [ "${1:-}" = --if-stale ] && [ -f "$stamp" ] &&
   [ -z "$(find "${inputs[@]}" -newer "$stamp" -print -quit 2>/dev/null)" ]; then
  echo "build-wasm: dist/ is up to date" >&2
  exit 0
fi

# Debian's emscripten optimizer needs Debian's acorn.
export NODE_PATH="/usr/share/nodejs${NODE_PATH:+:$NODE_PATH}"
jobs="${RIGSTREAM_JOBS:-$(nproc 2>/dev/null || echo 2)}"
glm_header="$(ls /usr/include/glm/glm.hpp 2>/dev/null || true)"
[ -n "$glm_header" ] || { echo "build-wasm: GLM not found (run tools/setup.sh)" >&2; exit 1; }

build_variant() {  # $1 = simd|scalar, $2 = ON|OFF
  local dir="$root/build-wasm-$1"
  # Emscripten's toolchain only searches its sysroot; expose GLM (header-only) and nothing else
  # of /usr/include through a directory holding just a link to it.
  mkdir -p "$dir/glm-include"
  ln -sfn "$(dirname "$glm_header")" "$dir/glm-include/glm"
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    emcmake cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DRIGSTREAM_WASM_SIMD="$2" \
      -DGLM_INCLUDE_DIR="$dir/glm-include" >/dev/null
  fi
  cmake --build "$dir" -j "$jobs" --target rigstream_wasm
}

build_variant simd ON
build_variant scalar OFF

# Assemble next to dist/ and swap it in, so a failed build never leaves a half-written package.
staging="$root/build-wasm-dist.tmp"  # git-ignored like every build*/ directory
rm -rf "$staging"
mkdir -p "$staging"
cp wasm/*.js wasm/*.d.ts "$staging/"
for variant in simd scalar; do
  cp "build-wasm-$variant/rigstream-$variant.mjs" "build-wasm-$variant/rigstream-$variant.wasm" "$staging/"
done
touch "$staging/.build-stamp"
rm -rf "$dist"
mv "$staging" "$dist"
echo "build-wasm: dist/ ready ($(cd "$dist" && ls | tr '\n' ' '))" >&2
