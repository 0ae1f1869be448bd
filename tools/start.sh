#!/usr/bin/env bash
# `npm start`: installs what is missing, builds what is missing, then serves the viewer on
# http://127.0.0.1:${PORT:-8080}/ (recorded example) and /live (a simulated live game).
#   1. tools/setup.sh (Debian packages, simdjson source, npm install)
#   2. the native CLI in build/ (encoder, simulator, BVH converter; not the test suites)
#   3. the npm package's dist/ (WASM decoder) when older than its sources
#   4. example data (tools/make-examples.sh: recorded match, BVH clips)
#   5. web/server/main.mjs (static + live server; starts and stops the live simulator)
# Extra arguments go to the server (e.g. --no-live, --log). RIGSTREAM_BUILD_DIR (default build)
# names the native build folder.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
build_dir="${RIGSTREAM_BUILD_DIR:-build}"
bash tools/setup.sh

# Only the CLI (encoder, simulator, BVH converter) is needed to serve: not the test suites.
echo "start: native CLI ($build_dir/rigstream)" >&2
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$root/$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$root/$build_dir" -j "$(nproc 2>/dev/null || echo 2)" --target rigstream >&2

echo "start: WASM package (dist/)" >&2
if [ -f tools/build-wasm.sh ]; then bash tools/build-wasm.sh --if-stale >&2
else npm run --silent build >&2
fi

if [ -f tools/make-examples.sh ]; then
  echo "start: example data (examples/data/)" >&2
  RIGSTREAM_BIN="$root/$build_dir/rigstream" bash tools/make-examples.sh >&2
else
  echo "start: tools/make-examples.sh missing: no example data" >&2
fi

exec node web/server/main.mjs --cli "$root/$build_dir/rigstream" "$@"
